//! Stepping through a witness for the TUI's behaviour stage: both sides' states computed again
//! from the journaled witness (the reference read from its files), and the side that rejects
//! the steps stops where the witness says the sides part — in both directions.
#![allow(clippy::unwrap_used)]

use pddl_forge::pipeline::behaviour_check::compare_reference;
use pddl_forge::pipeline::behaviour_steps::{stage_states, StageRequest};
use std::time::Duration;

use crate::util::behaviour::{drops_anything, GRIPPER as CLEAN};

/// Compares `candidate` with `reference` (as PDDL files), then steps through every witness:
/// the accepting side applies every step, the other stops at `diverges_at`. Returns how many
/// witnesses each side accepted.
fn step_every_witness(candidate: &str, reference: &str) -> (usize, usize) {
    assert_ne!(candidate, reference);
    let t = tempfile::tempdir().unwrap();
    let (d, p) = crate::util::behaviour::write_pddl(t.path(), "", reference);
    let model = pddl_forge::model::read_model(candidate).model.unwrap();
    let limits = pddl_forge::plan::Limits::with_timeout(Duration::from_secs(30));
    let r = compare_reference(&model, &d, Some(&p), &limits);
    assert!(r.differs(), "{r:?}");
    let mut accepted = (0, 0);
    for w in &r.witnesses {
        let req = StageRequest::Witness {
            domain: r.domain.clone(),
            problem: r.problem.clone(),
            alignment: r.alignment.clone(),
            plan: w.candidate_plan.clone(),
        };
        let s = stage_states(&model, &req).unwrap();
        let refs = s.reference.as_ref().unwrap();
        assert_eq!(s.len(), w.candidate_plan.len());
        let (mine, theirs) = match w.accepted_by.as_str() {
            "candidate" => {
                accepted.0 += 1;
                (&s.candidate, refs)
            }
            "reference" => {
                accepted.1 += 1;
                (refs, &s.candidate)
            }
            _ => continue,
        };
        assert_eq!(mine.failure, None, "{w:?}");
        if w.diverges_at <= w.candidate_plan.len() {
            let (step, literal) = theirs.failure.clone().unwrap();
            assert_eq!(step, w.diverges_at, "{w:?}");
            assert_eq!(literal, w.literal, "{w:?}");
            // The stage shows the state before the step the other side rejects.
            assert_eq!(theirs.state(step), None);
            assert!(theirs.state(step - 1).is_some());
        }
    }
    accepted
}

#[test]
fn a_witness_the_model_accepts_stops_on_the_reference_where_they_part() {
    let (model, reference) = step_every_witness(&drops_anything(), CLEAN);
    assert!(model > 0 && reference == 0, "{model} {reference}");
}

#[test]
fn a_witness_the_reference_accepts_stops_on_the_model_where_they_part() {
    let (model, reference) = step_every_witness(CLEAN, &drops_anything());
    assert!(reference > 0, "{model} {reference}");
}

/// `json` with one more action before the problem.
fn with_action(json: &str, action: &str) -> String {
    let at = json.find("\n  ],\n  \"problem\"").unwrap();
    format!("{},\n    {action}{}", &json[..at], &json[at..])
}

#[test]
fn a_witness_steps_through_the_alignment_the_comparison_used_with_its_argument_orders() {
    // The reference takes carry's arguments the other way round, and has `beam(room, ball)` where
    // the model has `teleport(ball, room)`: names alone cannot pair those, the align file does.
    let model_json = with_action(
        CLEAN,
        r#"{"signature": "teleport(ball: BALL, room: ROOM)", "preconditions": [], "effects": ["at(ball, room)"]}"#,
    );
    let reference_json = with_action(
        &CLEAN
            .replace(
                "carry(ball: BALL, gripper: GRIPPER)",
                "carry(gripper: GRIPPER, ball: BALL)",
            )
            .replace("carry(ball, gripper)", "carry(gripper, ball)"),
        r#"{"signature": "beam(room: ROOM, ball: BALL)", "preconditions": ["at(ball, room)"], "effects": ["not at(ball, room)"]}"#,
    );
    let t = tempfile::tempdir().unwrap();
    let (d, p) = crate::util::behaviour::write_pddl(t.path(), "", &reference_json);
    let align = t.path().join("align.json");
    std::fs::write(
        &align,
        r#"{"actions": {"teleport": "beam"}, "parameters": {"actions": {"teleport": [1, 0]}}}"#,
    )
    .unwrap();
    let model = pddl_forge::model::read_model(&model_json).model.unwrap();
    let limits = pddl_forge::plan::Limits::with_timeout(Duration::from_secs(30));
    let r = pddl_forge::pipeline::behaviour_check::compare_reference_aligned(
        &model,
        &d,
        Some(&p),
        Some(&align),
        &limits,
    );
    assert!(r.differs(), "{r:?}");
    let used = r.alignment.clone().unwrap();
    assert_eq!(used.parameters.predicates.get("carry"), Some(&vec![1, 0]));
    assert_eq!(used.parameters.actions.get("teleport"), Some(&vec![1, 0]));
    let plan = vec![
        "(pick ball1 rooma left)".to_string(),
        "(teleport ball2 roomb)".to_string(),
    ];
    let request = |alignment| StageRequest::Witness {
        domain: r.domain.clone(),
        problem: r.problem.clone(),
        alignment,
        plan: plan.clone(),
    };
    let s = stage_states(&model, &request(Some(used.clone()))).unwrap();
    // After the pick both sides hold the same atoms, the reference's carry(left, ball1) shown as
    // the model's carry(ball1, left).
    for i in [0, 1] {
        let (rows, _) = s.rows(i);
        assert!(
            rows.iter().all(|row| row.candidate && row.reference),
            "step {i}: {rows:?}"
        );
        assert!(i == 0 || rows.iter().any(|row| row.atom == "carry(ball1, left)"));
    }
    // teleport(ball2, roomb) is beam(roomb, ball2) there, which needs ball2 in roomb.
    assert_eq!(s.candidate.failure, None);
    let refs = s.reference.as_ref().unwrap();
    assert_eq!(
        refs.failure,
        Some((2, Some("at(ball2, roomb)".to_string()))),
        "{refs:?}"
    );
    // Without the comparison's alignment the names do not pair.
    let e = stage_states(&model, &request(None)).unwrap_err();
    assert!(e.contains("do not align"), "{e}");
}
