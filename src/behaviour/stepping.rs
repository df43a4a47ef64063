//! Stepping through a witness or a case's plan: the states each side passes through, computed once
//! (off any UI thread) by the plan validator on each side, the reference's atoms put into the
//! candidate's names so the two states can be set side by side and their difference shown. A
//! state's derived atoms are among its atoms, so a derived literal that holds on one side only
//! shows as any other.

use super::align::{propose, Alignment, Side};
use super::derived_sides::settle_initial_state;
use super::order::{placed, Orders};
use super::settle::settle;
use super::translate::{sides, Sides};
use super::witness::both;
use crate::model::Model;
use crate::plan::{parse_plan, validate_limited, Limits, Plan, Trace, Validation};
use std::collections::{BTreeSet, HashMap};

/// One side's walk through the steps: its states (0: the initial state) as far as its steps
/// applied, and the step that does not apply, with the false precondition when there is one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Column {
    pub steps: Vec<String>,
    pub trace: Trace,
    pub failure: Option<(usize, Option<String>)>,
    /// The goal holds after the last step (every step applied).
    pub goal_holds: bool,
}

impl Column {
    /// The state after step `i` on this side, its derived atoms among the others (`None` past
    /// the step that does not apply).
    pub fn state(&self, i: usize) -> Option<Vec<String>> {
        let mut s = self.trace.state(i)?;
        if let Some(d) = self.trace.derived(i).filter(|d| !d.is_empty()) {
            s.extend(d.iter().cloned());
            s.sort();
        }
        Some(s)
    }

    /// The last state this side reached.
    fn last(&self) -> Option<Vec<String>> {
        self.trace.len().checked_sub(1).and_then(|i| self.state(i))
    }
}

/// Both sides of a witness (or one side, for a case): the steps in the candidate's names, each
/// side's walk, and the atoms of predicates no action changes on the candidate (the same in every
/// state, set apart).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SideBySide {
    pub candidate: Column,
    /// The reference's walk, its atoms in the candidate's names (`None` for a case).
    pub reference: Option<Column>,
    /// Predicates no action of the candidate changes.
    pub fixed: BTreeSet<String>,
}

/// One row of a state shown side by side: the atom, whether it holds on the candidate and on the
/// reference.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AtomRow {
    pub atom: String,
    pub candidate: bool,
    pub reference: bool,
}

impl SideBySide {
    /// How many steps there are.
    pub fn len(&self) -> usize {
        self.candidate.steps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The atoms of state `i` on each side, sorted with those on one side only first, and how
    /// many atoms of unchanging predicates hold on both (left out). A side whose steps stopped
    /// before `i` shows the last state it reached.
    pub fn rows(&self, i: usize) -> (Vec<AtomRow>, usize) {
        let last = |c: &Column| c.state(i).or_else(|| c.last()).unwrap_or_default();
        let cand: BTreeSet<String> = last(&self.candidate).into_iter().collect();
        let refs: Option<BTreeSet<String>> = self
            .reference
            .as_ref()
            .map(|r| last(r).into_iter().collect());
        let all: BTreeSet<&String> = cand.iter().chain(refs.iter().flatten()).collect();
        let mut rows = Vec::new();
        let mut fixed = 0;
        for a in all {
            let (c, r) = (
                cand.contains(a),
                refs.as_ref().is_none_or(|s| s.contains(a)),
            );
            let pred = a.split('(').next().unwrap_or(a);
            if c && r && self.fixed.contains(pred) {
                fixed += 1;
                continue;
            }
            rows.push(AtomRow {
                atom: a.clone(),
                candidate: c,
                reference: refs.as_ref().is_some_and(|s| s.contains(a)),
            });
        }
        let one_side = |r: &AtomRow| refs.is_none() || r.candidate == r.reference;
        rows.sort_by_key(one_side);
        (rows, fixed)
    }
}

/// The predicates no action of `model` changes (derived ones are not among them: axioms change
/// them).
fn fixed_predicates(model: &Model) -> BTreeSet<String> {
    let changed = model.changed_predicates();
    let derived: BTreeSet<&str> = model.derived.iter().map(|d| d.name.as_str()).collect();
    model
        .predicates
        .iter()
        .map(|p| p.name.as_str())
        .filter(|p| !changed.contains(p) && !derived.contains(p))
        .map(str::to_string)
        .collect()
}

fn column(model: &Model, plan: &Plan, limits: &Limits) -> Result<Column, String> {
    let v: Validation = validate_limited(model, plan, limits);
    if let Some(e) = &v.model_error {
        return Err(e.clone());
    }
    if v.stopped.is_some() {
        return Err(format!("replaying the steps stopped: {}", v.stop_message));
    }
    Ok(Column {
        steps: plan.steps.iter().map(ToString::to_string).collect(),
        failure: v.failure.as_ref().map(|f| (f.step, f.literal.clone())),
        goal_holds: v.valid,
        trace: v.trace,
    })
}

fn parse(steps: &[String]) -> Result<Plan, String> {
    parse_plan(&steps.join("\n")).map_err(|e| format!("the steps do not parse: {e}"))
}

/// `plan` (one step per entry) stepped through on `model` alone: a case's evidence.
pub fn one_side(model: &Model, plan: &[String], limits: &Limits) -> Result<SideBySide, String> {
    let c = column(model, &parse(plan)?, limits)?;
    Ok(SideBySide {
        candidate: c,
        reference: None,
        fixed: fixed_predicates(model),
    })
}

/// A predicate's candidate name, and where its arguments go among the candidate's.
type Back<'a> = (&'a HashMap<String, String>, &'a Orders);

/// An atom `pred(a, b)` of the reference put into the candidate's names and argument order.
fn to_candidate(atom: &str, (preds, orders): Back, objs: &HashMap<&str, &str>) -> String {
    let (name, rest) = atom.split_once('(').unwrap_or((atom, ")"));
    let args = rest.trim_end_matches(')');
    let args: Vec<&str> = args
        .split(", ")
        .filter(|a| !a.is_empty())
        .map(|a| objs.get(a).copied().unwrap_or(a))
        .collect();
    let args = placed(&args, orders.get(name));
    let name = preds.get(name).map_or(name, String::as_str);
    format!("{name}({})", args.join(", "))
}

fn renamed(t: &Trace, preds: Back, objs: &HashMap<&str, &str>) -> Trace {
    let map = |v: &[String]| {
        v.iter()
            .map(|a| to_candidate(a, preds, objs))
            .collect::<Vec<_>>()
    };
    let mut out = Trace::start(map(&t.initial));
    for c in &t.steps {
        out.push(map(&c.added), map(&c.removed));
    }
    out.derived = t.derived.iter().map(|d| map(d)).collect();
    out
}

/// A witness's steps (in the candidate's names) stepped through on both sides, as the comparison
/// ran them: with the alignment it used (`alignment`, proposed again around it, so the same), or
/// proposed again from the names (as `compare` does with no `--align`) when that is not known;
/// both on the reference's problem when `reference_problem`, else on the candidate's.
pub fn both_sides(
    candidate: &Model,
    reference: &Model,
    reference_problem: bool,
    alignment: Option<&Alignment>,
    candidate_plan: &[String],
    limits: &Limits,
) -> Result<SideBySide, String> {
    let fixed = alignment.cloned().unwrap_or_default();
    let mut alignment = propose(candidate, reference, &fixed);
    let (bad, _) = settle(candidate, reference, &mut alignment);
    if let Some(b) = bad.first() {
        return Err(format!(
            "the names do not align: {} {}: {}",
            b.kind, b.name, b.why
        ));
    }
    let mut s: Sides =
        sides(candidate, reference, reference_problem, &alignment).map_err(|bad| {
            let names: Vec<&str> = bad.iter().map(|b| b.name.as_str()).collect();
            format!("the names do not align: {}", names.join(", "))
        })?;
    settle_initial_state(&mut s, limits).map_err(|e| e.to_string())?;
    let steps = parse(candidate_plan)?;
    let (cp, rp) = both(&steps.steps, Side::Candidate, &s);
    let c = column(&s.candidate, &Plan { steps: cp }, limits)?;
    let mut r = column(&s.reference, &Plan { steps: rp }, limits)?;
    let objs: HashMap<&str, &str> = s
        .objects
        .iter()
        .map(|(c, r)| (r.as_str(), c.as_str()))
        .collect();
    let back = s.predicates_from(Side::Reference);
    r.trace = renamed(&r.trace, back, &objs);
    if let Some((_, Some(l))) = &mut r.failure {
        *l = to_candidate(l, back, &objs);
    }
    Ok(SideBySide {
        fixed: fixed_predicates(&s.candidate),
        candidate: c,
        reference: Some(r),
    })
}
