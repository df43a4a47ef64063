//! The alignment a human gives (the TUI's alignment editor): checked against both models with the
//! `--align` reader (a name that does not exist, another model's alignment, no reference: refused,
//! nothing journaled), journaled as `alignment_chosen` with the whole alignment and the model's
//! fingerprint, the behaviour checks run again with it on the plan kept, kept by a resume, and
//! dropped with its reference.
#![allow(clippy::unwrap_used)]

use crate::behaviour_commands::{backend, Session};
use crate::util;
use pddl_forge::behaviour::{Alignment, Verdict};
use pddl_forge::pipeline::{Command, Engine, EngineOptions, Event, Planner};
use std::path::PathBuf;

const LAMP: &str = include_str!("../fixtures/models/lamp.json");

fn lamp_reference() -> Vec<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pddl/lamp");
    vec![d.join("domain.pddl"), d.join("problem.pddl")]
}

fn given(pairs: &[(&str, Option<&str>)]) -> Box<Alignment> {
    let mut a = Alignment::default();
    for (c, r) in pairs {
        a.predicates.insert(c.to_string(), r.map(str::to_string));
    }
    Box::new(a)
}

fn chosen_alignments(dir: &std::path::Path) -> Vec<Event> {
    util::journal_events(dir)
        .into_iter()
        .filter(|e| matches!(e, Event::AlignmentChosen { .. }))
        .collect()
}

#[tokio::test]
async fn an_alignment_given_is_checked_journaled_run_again_resumed_and_dropped_with_its_reference()
{
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("session");
    let mut s = Session::open(&dir, LAMP, None, vec![]);
    let fp = s.state.current.as_ref().unwrap().fingerprint.clone();

    // No reference yet: refused.
    s.send(Command::ChooseAlignment {
        fingerprint: fp.clone(),
        alignment: Some(given(&[("red", Some("crimson"))])),
    });
    let e = s.chosen().await.unwrap_err();
    assert!(e.contains("no reference"), "{e}");

    s.send(Command::ChooseReference(lamp_reference()));
    s.chosen().await.unwrap();
    let first = s.planned().await;
    let r = first.reference.as_ref().unwrap();
    assert_eq!(r.verdict, Verdict::CannotCompare, "{r:?}");
    assert!(
        r.message.contains("unaligned predicate red"),
        "{}",
        r.message
    );

    // A name neither side has, and another model's alignment: refused, nothing journaled.
    s.send(Command::ChooseAlignment {
        fingerprint: fp.clone(),
        alignment: Some(given(&[("red", Some("scarlet"))])),
    });
    let e = s.chosen().await.unwrap_err();
    assert!(
        e.contains("the reference has no predicate named scarlet"),
        "{e}"
    );
    s.send(Command::ChooseAlignment {
        fingerprint: pddl_forge::digest::Fingerprint::of("another model"),
        alignment: Some(given(&[("red", Some("crimson"))])),
    });
    let e = s.chosen().await.unwrap_err();
    assert!(e.contains("that alignment was made for model"), "{e}");
    assert!(chosen_alignments(&dir).is_empty());

    // Given: journaled with the model's fingerprint, and the comparison runs again on the plan
    // kept, now comparing (no difference: the names were all that differed).
    let a = given(&[("RED", Some("crimson")), ("big", Some("LARGE"))]);
    s.send(Command::ChooseAlignment {
        fingerprint: fp.clone(),
        alignment: Some(a),
    });
    let said = s.chosen().await.unwrap();
    assert!(said.contains("the alignment you gave"), "{said}");
    let again = s.planned().await;
    assert_eq!(again.plan, first.plan);
    let r = again.reference.as_ref().unwrap();
    assert_eq!(r.verdict, Verdict::NoDifferenceFound, "{r:?}");
    let used = r.alignment.as_ref().unwrap();
    assert_eq!(used.predicates["red"].as_deref(), Some("crimson"));
    assert_eq!(used.predicates["big"].as_deref(), Some("large"));
    let journaled = chosen_alignments(&dir);
    let [Event::AlignmentChosen {
        fingerprint,
        alignment: Some(a),
        ..
    }] = &journaled[..]
    else {
        panic!("one alignment_chosen: {journaled:?}")
    };
    assert_eq!(*fingerprint, fp);
    // As the models spell the names (the reader resolved them).
    assert_eq!(a.predicates["red"].as_deref(), Some("crimson"));
    let (dir, state) = s.close().await;
    assert_eq!(Engine::recorded(&dir).unwrap(), state);
    assert_eq!(state.given_alignment.as_ref().unwrap().fingerprint, fp);

    // A resume keeps it, and compares with it.
    let e = Engine::resume(&dir, backend(vec![]), EngineOptions::default()).unwrap();
    assert_eq!(e.state().given_alignment, state.given_alignment);
    let mut s = Session::spawn(e);
    s.send(Command::Plan(Planner::Builtin));
    let resumed = s.planned().await;
    assert_eq!(
        resumed.reference.as_ref().unwrap().verdict,
        Verdict::NoDifferenceFound
    );

    // Cleared: back to the proposal, which cannot compare.
    s.send(Command::ChooseAlignment {
        fingerprint: fp.clone(),
        alignment: None,
    });
    assert!(s.chosen().await.unwrap().contains("no alignment of yours"));
    let cleared = s.planned().await;
    assert_eq!(
        cleared.reference.as_ref().unwrap().verdict,
        Verdict::CannotCompare
    );

    // Given again, then another reference: the alignment goes with the old one.
    s.send(Command::ChooseAlignment {
        fingerprint: fp.clone(),
        alignment: Some(given(&[("red", Some("crimson")), ("big", Some("large"))])),
    });
    s.chosen().await.unwrap();
    s.planned().await;
    assert!(s.state.given_alignment.is_some());
    s.send(Command::ChooseReference(lamp_reference()[..1].to_vec()));
    s.chosen().await.unwrap();
    s.planned().await;
    assert!(s.state.given_alignment.is_none());
    let (dir, state) = s.close().await;
    assert_eq!(Engine::recorded(&dir).unwrap(), state);
}

/// The journal line reads and writes back as the same event, the alignment as its JSON (compared
/// as events, not bytes: the alignment may gain optional fields).
#[test]
fn the_alignment_chosen_line_round_trips() {
    for line in [
        r#"{"event":"alignment_chosen","fingerprint":"ab12","alignment":{"types":{"THING":"thing"},"predicates":{"big":"large","red":null},"actions":{},"objects":{}},"by":"human"}"#,
        r#"{"event":"alignment_chosen","fingerprint":"ab12","alignment":null,"by":"human"}"#,
    ] {
        let e: Event = serde_json::from_str(line).unwrap();
        let written = serde_json::to_string(&e).unwrap();
        assert!(written.starts_with(r#"{"event":"alignment_chosen","fingerprint":"ab12","#));
        assert_eq!(serde_json::from_str::<Event>(&written).unwrap(), e);
    }
    let e: Event = serde_json::from_str(
        r#"{"event":"alignment_chosen","fingerprint":"ab12","alignment":{"predicates":{"big":"large"}},"by":"human"}"#,
    )
    .unwrap();
    let Event::AlignmentChosen {
        alignment: Some(a), ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!(a.predicates["big"].as_deref(), Some("large"));
}
