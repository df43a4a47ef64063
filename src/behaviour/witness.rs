//! A witness of a behavioural difference: an action sequence in both vocabularies, which side
//! accepts it, and the first step (and literal) where the sides part. Every witness is checked
//! again by the plan validator on both models before it is reported.

use super::align::Side;
use super::order::placed;
use super::translate::Sides;
use crate::model::Model;
use crate::plan::{validate_limited, Limits, Plan, PlanStep, Validation};
use serde::Serialize;
use std::collections::HashMap;

/// What a witness shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A plan one side's planner found that the other side rejects.
    Plan,
    /// After the same steps, an action applies on one side only.
    Step,
    /// After the same steps (every one applies on both), a literal holds on one side only.
    Effects,
    /// After the same steps (every one applies on both), the goal holds on one side only.
    Goal,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Witness {
    pub kind: Kind,
    pub candidate_plan: Vec<String>,
    pub reference_plan: Vec<String>,
    /// `candidate` or `reference`; `both` for an `effects` witness (every step applies on both).
    pub accepted_by: &'static str,
    /// The 1-based step where the sides part: the step the other side rejects; for `effects` the
    /// step after which the literal differs; for a plan or `goal` witness whose steps all apply on
    /// both, one past the last step (the goal test).
    pub diverges_at: usize,
    /// Where the sides part, ground, in the vocabulary of the side it is said of: the
    /// precondition that is false, the literal that holds on one side only, or a goal literal.
    pub literal: Option<String>,
    pub detail: String,
}

/// A witness as a case's evidence keeps it (and a journal reads it back): every field of
/// [`Witness`], owned.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct WitnessRecord {
    /// `plan`, `step`, `effects` or `goal`.
    pub kind: String,
    pub candidate_plan: Vec<String>,
    pub reference_plan: Vec<String>,
    pub accepted_by: String,
    pub diverges_at: usize,
    pub literal: Option<String>,
    pub detail: String,
}

impl Kind {
    pub fn word(self) -> &'static str {
        match self {
            Kind::Plan => "plan",
            Kind::Step => "step",
            Kind::Effects => "effects",
            Kind::Goal => "goal",
        }
    }
}

impl From<&Witness> for WitnessRecord {
    fn from(w: &Witness) -> Self {
        WitnessRecord {
            kind: w.kind.word().to_string(),
            candidate_plan: w.candidate_plan.clone(),
            reference_plan: w.reference_plan.clone(),
            accepted_by: w.accepted_by.to_string(),
            diverges_at: w.diverges_at,
            literal: w.literal.clone(),
            detail: w.detail.clone(),
        }
    }
}

/// A step in one vocabulary put into the other: the aligned action, its arguments in that
/// action's order, every object by its counterpart (a name with no counterpart stays as it is).
pub fn translate_step(step: &PlanStep, to: Side, sides: &Sides) -> PlanStep {
    let objs: HashMap<&str, &str> = match to {
        Side::Reference => sides
            .objects
            .iter()
            .map(|(c, r)| (c.as_str(), r.as_str()))
            .collect(),
        Side::Candidate => sides
            .objects
            .iter()
            .map(|(c, r)| (r.as_str(), c.as_str()))
            .collect(),
    };
    let (acts, orders) = sides.actions_from(to.other());
    let args: Vec<String> = step
        .args
        .iter()
        .map(|a| {
            objs.get(a.as_str())
                .map_or_else(|| a.clone(), |x| x.to_string())
        })
        .collect();
    PlanStep {
        action: acts
            .get(&step.action)
            .cloned()
            .unwrap_or_else(|| step.action.clone()),
        args: placed(&args, orders.get(&step.action)),
    }
}

fn texts(steps: &[PlanStep]) -> Vec<String> {
    steps.iter().map(ToString::to_string).collect()
}

fn model_of(sides: &Sides, side: Side) -> &Model {
    match side {
        Side::Candidate => &sides.candidate,
        Side::Reference => &sides.reference,
    }
}

/// Both vocabularies of `steps`, written in `side`'s: (candidate's, reference's).
pub fn both(steps: &[PlanStep], side: Side, sides: &Sides) -> (Vec<PlanStep>, Vec<PlanStep>) {
    let other: Vec<PlanStep> = steps
        .iter()
        .map(|s| translate_step(s, side.other(), sides))
        .collect();
    match side {
        Side::Candidate => (steps.to_vec(), other),
        Side::Reference => (other, steps.to_vec()),
    }
}

fn check(model: &Model, steps: &[PlanStep], limits: &Limits) -> Option<Validation> {
    let v = validate_limited(
        model,
        &Plan {
            steps: steps.to_vec(),
        },
        limits,
    );
    (v.stopped.is_none() && v.model_error.is_none()).then_some(v)
}

/// A witness where `accepted` accepts every step of `steps` (in its vocabulary) and the other side
/// rejects the last one, or, with `whole_plan`, the steps are a plan of `accepted` the other side
/// rejects at some step or at the goal. `None` when the validator does not confirm it (or a limit
/// stops it): such a sequence is never reported.
pub fn rejected(
    kind: Kind,
    steps: &[PlanStep],
    accepted: Side,
    whole_plan: bool,
    sides: &Sides,
    note: &str,
    limits: &Limits,
) -> Option<Witness> {
    let (cp, rp) = both(steps, accepted, sides);
    let other = accepted.other();
    let (mine, theirs) = match accepted {
        Side::Candidate => (&cp, &rp),
        Side::Reference => (&rp, &cp),
    };
    let va = check(model_of(sides, accepted), mine, limits)?;
    if va.failure.is_some() || (whole_plan && !va.valid) {
        return None;
    }
    let vo = check(model_of(sides, other), theirs, limits)?;
    let (at, literal, why) = match (&vo.failure, whole_plan) {
        (Some(f), _) if whole_plan || f.step == steps.len() => {
            (f.step, f.literal.clone(), f.message.clone())
        }
        (None, true) if !vo.unsatisfied_goals.is_empty() => {
            let g = &vo.unsatisfied_goals[0];
            (
                steps.len() + 1,
                Some(g.literal.clone()),
                format!(
                    "every step applies, but goal {} is false at the end",
                    g.literal
                ),
            )
        }
        _ => return None,
    };
    let step_text = theirs.get(at.wrapping_sub(1)).map(ToString::to_string);
    let detail = format!(
        "{}{}the {} accepts {}, the {} {}.",
        note,
        if note.is_empty() { "" } else { "; " },
        accepted.word(),
        if whole_plan { "the plan" } else { "every step" },
        other.word(),
        match step_text {
            Some(s) if at <= steps.len() => format!("rejects step {at} {s}: {why}"),
            _ => format!("rejects it: {why}"),
        }
    );
    Some(Witness {
        kind,
        candidate_plan: texts(&cp),
        reference_plan: texts(&rp),
        accepted_by: accepted.word(),
        diverges_at: at,
        literal,
        detail: detail.trim_start_matches([':', ' ']).to_string(),
    })
}

/// A witness where every step applies on both sides and then `literal` (said of `holds_on`, in
/// its vocabulary) holds there only: an `effects` witness, or with `goal` the goal holding on
/// `holds_on` only. `None` unless the validator confirms that every step applies on both (and,
/// for the goal, that it holds on `holds_on` only).
pub fn parted(
    steps: &[PlanStep],
    holds_on: Side,
    literal: Option<String>,
    goal: bool,
    sides: &Sides,
    limits: &Limits,
) -> Option<Witness> {
    let (cp, rp) = both(steps, holds_on, sides);
    let vc = check(&sides.candidate, &cp, limits)?;
    let vr = check(&sides.reference, &rp, limits)?;
    if vc.failure.is_some() || vr.failure.is_some() {
        return None;
    }
    let (n, other) = (steps.len(), holds_on.other());
    if goal {
        let (vh, vo) = match holds_on {
            Side::Candidate => (&vc, &vr),
            Side::Reference => (&vr, &vc),
        };
        if !vh.valid || vo.valid {
            return None;
        }
        let g = vo.unsatisfied_goals.first().map(|g| g.literal.clone());
        return Some(Witness {
            kind: Kind::Goal,
            candidate_plan: texts(&cp),
            reference_plan: texts(&rp),
            accepted_by: holds_on.word(),
            diverges_at: n + 1,
            detail: format!(
                "every step applies on both; the goal holds on the {} only{}.",
                holds_on.word(),
                g.as_ref()
                    .map(|g| format!(" ({g} is false on the {})", other.word()))
                    .unwrap_or_default()
            ),
            literal: g,
        });
    }
    let lit = literal?;
    let when = match n {
        0 => "in the initial state".to_string(),
        _ => format!("every step applies on both; after step {n}"),
    };
    Some(Witness {
        kind: Kind::Effects,
        candidate_plan: texts(&cp),
        reference_plan: texts(&rp),
        accepted_by: "both",
        diverges_at: n,
        detail: format!(
            "{when} {lit} holds on the {} and not on the {}.",
            holds_on.word(),
            other.word()
        ),
        literal: Some(lit),
    })
}
