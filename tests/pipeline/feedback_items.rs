//! Several failing items sent as one reviewed behaviour round (the TUI's marks): the prompt carries
//! each, numbered, in the order given; more than one round carries, or an item named twice, is
//! refused before anything is journaled.
#![allow(clippy::unwrap_used)]

use crate::behaviour_commands::{case, drops_anything, prompts, reference, suite, Session};
use pddl_forge::pipeline::behaviour_feedback::{ChosenItem, MAX_ITEMS};
use pddl_forge::pipeline::{Command, Event, Progress, Step};

#[tokio::test]
async fn marked_cases_and_a_witness_go_as_one_round_and_too_many_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let (rd, rp) = reference(t.path());
    let dir = t.path().join("session");
    let mut s = Session::open(&dir, &drops_anything(), Some(tests), vec![]);
    s.send(Command::ChooseReference(vec![rd, rp]));
    s.chosen().await.unwrap();
    let plan = s.planned().await;
    assert!(plan.reference.as_ref().unwrap().differs());
    let fp = s.state.current.as_ref().unwrap().fingerprint.clone();

    let one = case(1, "a ball nobody carries is not dropped");
    let too_many = vec![one.clone(); MAX_ITEMS + 1];
    s.send(Command::SendFeedback {
        fingerprint: fp.clone(),
        items: too_many,
    });
    let n = s.notice().await;
    assert!(
        n.contains(&format!(
            "{} items chosen: one feedback round carries at most {MAX_ITEMS}",
            MAX_ITEMS + 1
        )),
        "{n}"
    );
    s.send(Command::SendFeedback {
        fingerprint: fp.clone(),
        items: vec![one.clone(), one.clone()],
    });
    let n = s.notice().await;
    assert!(n.contains("is chosen twice"), "{n}");
    assert!(prompts(&dir, Step::Behaviour).is_empty());

    let items = vec![
        one,
        case(2, "nothing is dropped in another room"),
        ChosenItem::Witness { index: 0 },
    ];
    s.send(Command::SendFeedback {
        fingerprint: fp.clone(),
        items: items.clone(),
    });
    s.until(|p| *p == Progress::ReviewRequested).await;
    let sent = prompts(&dir, Step::Behaviour);
    assert_eq!(sent.len(), 1);
    let p = &sent[0];
    assert!(p.contains("What fails (3)"), "{p}");
    let first = p.find("1. a ball nobody carries is not dropped").expect(p);
    let second = p.find("2. nothing is dropped in another room").expect(p);
    assert!(first < second, "{p}");
    assert!(p.contains("3. "), "{p}");
    assert!(
        p.contains("your model accepts these steps")
            || p.contains("the reference accepts these steps"),
        "{p}"
    );
    let journaled: Vec<_> = crate::util::journal_events(&dir)
        .into_iter()
        .filter_map(|e| match e {
            Event::FeedbackChosen { items, .. } => Some(items),
            _ => None,
        })
        .collect();
    assert_eq!(journaled, vec![items]);
    s.close().await;
}
