//! Stepping through a witness for the TUI's behaviour stage: both sides' states computed again
//! from the journaled witness (the reference read from its files), and the side that rejects
//! the steps stops where the witness says the sides part — in both directions.
#![allow(clippy::unwrap_used)]

use pddl_forge::pipeline::behaviour_check::compare_reference;
use pddl_forge::pipeline::behaviour_steps::{stage_states, StageRequest};
use std::path::Path;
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
