//! The states a validated plan passes through, kept compactly: the initial state's atoms and what
//! each step changed (a long plan over a large state is then as small as its changes: visitall
//! p06's 2,582 steps over about 5,000 atoms were 2 GB as full snapshots). A state is rebuilt on
//! demand, for a UI stepping through the plan.

use serde::Serialize;
use std::collections::BTreeSet;

/// What one step changed: the atoms it made true and those it made false (each sorted; an atom
/// deleted and added again by the same step is in neither).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Change {
    pub added: Vec<String>,
    pub removed: Vec<String>,
}

/// The initial state (sorted ground atoms) and each applied step's change; empty when no trace
/// was kept.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Trace {
    pub initial: Vec<String>,
    pub steps: Vec<Change>,
    /// The derived atoms (axioms' consequences, sorted) holding in each state, for a model with
    /// derived predicates: `derived[i]` in state `i`. Empty otherwise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub derived: Vec<Vec<String>>,
    /// Whether a trace was kept (an empty initial state is a state too).
    #[serde(skip)]
    kept: bool,
}

impl Trace {
    /// A trace starting in the state of `atoms`.
    pub(crate) fn start(atoms: impl IntoIterator<Item = String>) -> Trace {
        let initial: BTreeSet<String> = atoms.into_iter().collect();
        Trace {
            initial: initial.into_iter().collect(),
            steps: Vec::new(),
            derived: Vec::new(),
            kept: true,
        }
    }

    /// Records a step that added and removed these atoms (as the simulation applied them: an atom
    /// both deleted and added again is no change).
    pub(crate) fn push(&mut self, added: Vec<String>, removed: Vec<String>) -> usize {
        let gone: BTreeSet<String> = removed.into_iter().collect();
        let new: BTreeSet<String> = added.into_iter().collect();
        let change = Change {
            added: new.difference(&gone).cloned().collect(),
            removed: gone.difference(&new).cloned().collect(),
        };
        let bytes = change
            .added
            .iter()
            .chain(&change.removed)
            .map(|a| a.len() + 24)
            .sum::<usize>()
            + 48;
        self.steps.push(change);
        bytes
    }

    /// Records the derived atoms of the next state (the initial one first, then one per step);
    /// returns the bytes they take, for the memory guard.
    pub(crate) fn push_derived(&mut self, atoms: impl IntoIterator<Item = String>) -> usize {
        let atoms: BTreeSet<String> = atoms.into_iter().collect();
        let bytes = atoms.iter().map(|a| a.len() + 24).sum::<usize>() + 24;
        self.derived.push(atoms.into_iter().collect());
        bytes
    }

    /// The derived atoms holding in state `i`, when the model has derived predicates.
    pub fn derived(&self, i: usize) -> Option<&[String]> {
        self.derived.get(i).map(Vec::as_slice)
    }

    /// What step `i` (from 1) changed.
    pub fn change(&self, i: usize) -> Option<&Change> {
        i.checked_sub(1).and_then(|k| self.steps.get(k))
    }

    /// Bytes the initial state takes (a bound for the memory guard).
    pub(crate) fn initial_bytes(&self) -> usize {
        self.initial.iter().map(|a| a.len() + 24).sum::<usize>() + 24
    }

    /// The number of states: the initial one and one per applied step (0 without a trace).
    pub fn len(&self) -> usize {
        if self.kept {
            self.steps.len() + 1
        } else {
            0
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// State `i` (0: the initial state; `i`: after step `i`), its atoms sorted.
    pub fn state(&self, i: usize) -> Option<Vec<String>> {
        if i >= self.len() {
            return None;
        }
        let mut s: BTreeSet<&str> = self.initial.iter().map(String::as_str).collect();
        for c in &self.steps[..i] {
            for r in &c.removed {
                s.remove(r.as_str());
            }
            s.extend(c.added.iter().map(String::as_str));
        }
        Some(s.into_iter().map(str::to_string).collect())
    }

    /// The last state.
    pub fn last(&self) -> Option<Vec<String>> {
        self.len().checked_sub(1).and_then(|i| self.state(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn states_are_rebuilt_from_the_changes() {
        let mut t = Trace::start(v(&["b", "a"]));
        assert_eq!(t.len(), 1);
        t.push(v(&["c"]), v(&["a"]));
        // `b` deleted and added again: no change.
        t.push(v(&["b", "d"]), v(&["b", "c"]));
        assert_eq!(t.len(), 3);
        assert_eq!(t.state(0).unwrap(), v(&["a", "b"]));
        assert_eq!(t.state(1).unwrap(), v(&["b", "c"]));
        assert_eq!(t.state(2).unwrap(), v(&["b", "d"]));
        assert_eq!(t.last(), t.state(2));
        assert_eq!(t.steps[1].added, v(&["d"]));
        assert_eq!(t.steps[1].removed, v(&["c"]));
        assert!(t.state(3).is_none());
        assert!(Trace::default().is_empty() && Trace::default().last().is_none());
        assert_eq!(Trace::start(Vec::new()).state(0), Some(Vec::new()));
    }
}
