//! A predicate derived on one side and plain on the other (aligned by name or by `--align`): its
//! atoms are compared in every state like any, and the one problem both sides run on is made to
//! say the same about it. Put into the side that derives it, the problem's atoms of it are left
//! out (its rules decide them); put into the side where it is plain, the problem gets the atoms
//! the deriving side's rules make true in its initial state.

use super::align::Side;
use super::order::{placed, Orders};
use super::translate::Sides;
use crate::model::{Literal, Model};
use crate::plan::{Limits, Space, SpaceError};
use std::collections::{BTreeSet, HashMap};

fn derives(m: &Model, pred: &str) -> bool {
    m.derived.iter().any(|d| d.name == pred)
}

/// Settles the initial state of the side the problem was put into (the other side than
/// `sides.problem_of`) for predicates derived on one side only. Nothing is done (nor built) when
/// there are none; else the problem's side is grounded under `limits` to read its initial
/// derived atoms.
pub(super) fn settle_initial_state(sides: &mut Sides, limits: &Limits) -> Result<(), SpaceError> {
    let (from, into, preds, orders, objs): (&Model, &mut Model, _, &Orders, HashMap<&str, &str>) =
        match sides.problem_of {
            Side::Reference => (
                &sides.reference,
                &mut sides.candidate,
                &sides.predicates_back,
                &sides.predicate_orders_back,
                sides
                    .objects
                    .iter()
                    .map(|(c, r)| (r.as_str(), c.as_str()))
                    .collect(),
            ),
            Side::Candidate => (
                &sides.candidate,
                &mut sides.reference,
                &sides.predicates,
                &sides.predicate_orders,
                sides
                    .objects
                    .iter()
                    .map(|(c, r)| (c.as_str(), r.as_str()))
                    .collect(),
            ),
        };
    // The problem's side derives none of its own initial atoms: those put into a derived
    // predicate here were plain atoms there.
    let kept: Vec<Literal> = std::mem::take(&mut into.problem.init)
        .into_iter()
        .filter(|l| !derives(into, &l.predicate))
        .collect();
    into.problem.init = kept;
    let plain_here: BTreeSet<&str> = from
        .derived
        .iter()
        .map(|d| d.name.as_str())
        .filter(|p| preds.get(*p).is_some_and(|q| !derives(into, q)))
        .collect();
    if plain_here.is_empty() {
        return Ok(());
    }
    let space = Space::new(from, limits)?;
    let s = space.initial();
    let mut atoms = Vec::new();
    space.for_true_fluents(&s, |f| {
        let (p, args) = space.fact_name(f);
        if plain_here.contains(p) {
            let args: Vec<&str> = args
                .iter()
                .map(|a| objs.get(a).copied().unwrap_or(a))
                .collect();
            atoms.push(Literal::pos(
                preds[p].as_str(),
                &placed(&args, orders.get(p)),
            ));
        }
    });
    into.problem.init.extend(atoms);
    Ok(())
}
