//! An LLM reply that could not be read is shown to the human in review mode, as a review marked
//! unreadable (the reply, capped and without control characters, beside why): rejected and asked
//! again with an optional note, or rejected and stopped; a resume shows the same review.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::tui_support::*;
use pddl_forge::pipeline::{Actor, Event, Origin, Step, Verdict};
use pddl_forge::tui::app::Overlay;
use pddl_forge::tui::msg::Effect;

/// The household demo (whose second correction is not JSON) in review mode, every proposal
/// accepted until the unreadable reply waits.
fn at_the_unreadable_reply() -> Live {
    let mut live = Live::reviewing("household");
    for _ in 0..10 {
        if live.app.run.unreadable_review.is_some() {
            return live;
        }
        live.send(key('a'));
        live.until(|p| *p == pddl_forge::pipeline::Progress::ReviewRequested);
    }
    panic!("no unreadable reply reached");
}

fn journal(dir: &std::path::Path) -> Vec<Event> {
    pddl_forge::pipeline::journal::read::<Event>(dir)
        .unwrap()
        .events
}

#[test]
fn an_unreadable_reply_is_reviewed_and_n_asks_again_with_the_note() {
    let mut live = at_the_unreadable_reply();
    assert!(live.app.session.review_waiting());
    assert!(matches!(live.app.overlay, Some(Overlay::Review { .. })));
    let it = live.app.run.unreadable_waiting().unwrap().clone();
    assert_eq!(it.origin, Origin::Llm);
    let raw = it.raw.clone().unwrap();
    let screen = render(&live.app, 80, 24);
    assert!(screen.contains("UNREADABLE"), "{screen}");
    assert!(screen.contains("could not be read"), "{screen}");
    assert!(screen.contains("n reject+ask again"), "{screen}");
    let first = raw.lines().find(|l| !l.trim().is_empty()).unwrap().trim();
    assert!(
        screen.contains(&first[..first.len().min(20)]),
        "{first}\n{screen}"
    );
    // Nothing to accept: `a` says so and sends nothing; the review stays.
    assert!(live.send(key('a')).is_empty());
    assert!(live
        .app
        .notice_text()
        .unwrap()
        .contains("nothing to accept"));
    assert!(matches!(live.app.overlay, Some(Overlay::Review { .. })));
    // `n`, a note, Enter: rejected and asked again, the note and the reason going with it.
    live.send(key('n'));
    type_text(&mut live.app, "answer with the JSON only");
    let fx = live.send(code(crossterm::event::KeyCode::Enter));
    assert!(matches!(fx[..], [Effect::Command(_)]), "{fx:?}");
    live.until(|p| {
        matches!(p, pddl_forge::pipeline::Progress::Event(e) if matches!(**e, Event::PromptSent { .. }))
    });
    let events = journal(&live.dir);
    let proposed = events
        .iter()
        .rposition(|e| matches!(e, Event::ModelProposed { model: None, .. }))
        .unwrap();
    assert_eq!(
        events[proposed + 1],
        Event::Decided {
            iteration: it.iteration,
            verdict: Verdict::Reject {
                note: Some("answer with the JSON only".into()),
                ask_again: true
            },
            by: Actor::Human,
        }
    );
    let Event::PromptSent { step, prompt, .. } = &events[proposed + 2] else {
        panic!("{:?}", events[proposed + 2])
    };
    assert_eq!(*step, Step::Correct);
    assert!(prompt.contains("answer with the JSON only"), "{prompt}");
    assert!(prompt.contains("could not be read"), "{prompt}");
    live.settle();
    let (dir, app) = live.quit();
    assert_eq!(
        pddl_forge::pipeline::Engine::recorded(&dir).unwrap(),
        app.run
    );
}

#[test]
fn r_rejects_the_unreadable_reply_and_stops() {
    let mut live = at_the_unreadable_reply();
    live.send(key('r'));
    live.settle();
    let (dir, app) = live.quit();
    let (completed, reason) = app.run.finished.clone().unwrap();
    assert!(!completed);
    assert!(reason.contains("unreadable reply"), "{reason}");
    let events = journal(&dir);
    assert!(matches!(events.last(), Some(Event::RunFinished { .. })));
    // Nothing was asked of the LLM after it.
    let proposed = events
        .iter()
        .rposition(|e| matches!(e, Event::ModelProposed { model: None, .. }))
        .unwrap();
    assert!(!events[proposed..]
        .iter()
        .any(|e| matches!(e, Event::PromptSent { .. })));
    assert_eq!(
        pddl_forge::pipeline::Engine::recorded(&dir).unwrap(),
        app.run
    );
}

#[test]
fn a_resume_of_a_session_stopped_at_the_unreadable_review_shows_the_same_review() {
    let live = at_the_unreadable_reply();
    let before = render(&live.app, 80, 24);
    let rows = live.app.review_diff.clone().unwrap();
    let (dir, _) = live.quit();
    let live = Live::resumed(&dir, "household");
    assert!(live.app.session.review_waiting());
    assert!(matches!(live.app.overlay, Some(Overlay::Review { .. })));
    assert_eq!(live.app.review_diff.as_ref(), Some(&rows));
    let after = render(&live.app, 80, 24);
    // The review overlay is drawn the same (the status and message lines may differ).
    let overlay = |s: &str| s.lines().take(21).collect::<Vec<_>>().join("\n");
    assert_eq!(overlay(&after), overlay(&before));
    let (dir, app) = live.quit();
    assert_eq!(
        pddl_forge::pipeline::Engine::recorded(&dir).unwrap(),
        app.run
    );
}

#[test]
fn automatic_mode_feeds_an_unreadable_reply_back_as_before() {
    let (dir, app) = Live::finished("household").quit();
    assert!(app.run.finished.is_some());
    let events = journal(&dir);
    let proposed = events
        .iter()
        .position(|e| matches!(e, Event::ModelProposed { model: None, .. }))
        .unwrap();
    assert!(matches!(
        events[proposed + 1],
        Event::Decided {
            verdict: Verdict::Reject {
                ask_again: true,
                note: None
            },
            ..
        }
    ));
    assert!(matches!(
        events[proposed + 2],
        Event::PromptSent {
            step: Step::Correct,
            ..
        }
    ));
}
