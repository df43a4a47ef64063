//! The validator's atom store for evaluating derived predicates: ground atoms as numbers (a
//! predicate id and name ids), numbered in the order they were added, indexed by predicate and by
//! (predicate, argument position, name). Because atoms are only ever added, "the atoms added in a
//! round" is a range of numbers, which the semi-naive fixpoint (`derive`) reads as its delta.
//! Knows nothing of formulas or of the planner's grounding.

use rustc_hash::FxHashMap as HashMap;
use std::ops::Range;

/// Atom numbers, ascending.
pub(super) type Ids = [u32];

#[derive(Default)]
pub(super) struct Store {
    /// Every atom: its predicate and its arguments, by atom number.
    atoms: Vec<(u32, Box<[u32]>)>,
    /// By predicate: argument tuple to atom number.
    by_args: Vec<HashMap<Box<[u32]>, u32>>,
    /// By predicate: its atoms' numbers, ascending.
    by_pred: Vec<Vec<u32>>,
    /// By (predicate, argument position, name): the numbers of the atoms with that name there.
    by_arg: HashMap<(u32, u32, u32), Vec<u32>>,
}

impl Store {
    pub(super) fn new(predicates: usize) -> Store {
        Store {
            atoms: Vec::new(),
            by_args: (0..predicates).map(|_| HashMap::default()).collect(),
            by_pred: vec![Vec::new(); predicates],
            by_arg: HashMap::default(),
        }
    }

    /// How many atoms were added; the next atom gets this number.
    pub(super) fn len(&self) -> u32 {
        u32::try_from(self.atoms.len()).unwrap_or(u32::MAX)
    }

    /// Adds the atom; `false` when it was there already (or the predicate is unknown).
    pub(super) fn insert(&mut self, pred: u32, args: &[u32]) -> bool {
        let id = self.len();
        let Some(map) = self.by_args.get_mut(pred as usize) else {
            return false;
        };
        if id == u32::MAX || map.contains_key(args) {
            return false;
        }
        map.insert(args.into(), id);
        self.by_pred[pred as usize].push(id);
        for (pos, &name) in (0u32..).zip(args) {
            self.by_arg.entry((pred, pos, name)).or_default().push(id);
        }
        self.atoms.push((pred, args.into()));
        true
    }

    /// The atom's number, if it is in the store.
    pub(super) fn find(&self, pred: u32, args: &[u32]) -> Option<u32> {
        self.by_args.get(pred as usize)?.get(args).copied()
    }

    pub(super) fn atom(&self, id: u32) -> (u32, &[u32]) {
        let (p, a) = &self.atoms[id as usize];
        (*p, a)
    }

    /// The atoms numbered in `range`.
    pub(super) fn atoms(&self, range: Range<u32>) -> impl Iterator<Item = (u32, &[u32])> + '_ {
        let lo = (range.start as usize).min(self.atoms.len());
        let hi = (range.end as usize).clamp(lo, self.atoms.len());
        self.atoms[lo..hi].iter().map(|(p, a)| (*p, &a[..]))
    }

    /// The numbers of the predicate's atoms (with `name` at `pos`, when given) within `range`: the
    /// smallest list a lookup can start from.
    pub(super) fn candidates(&self, pred: u32, at: Option<(u32, u32)>, range: &Range<u32>) -> &Ids {
        let list: &[u32] = match at {
            Some((pos, name)) => self
                .by_arg
                .get(&(pred, pos, name))
                .map_or(&[], |v| v.as_slice()),
            None => self
                .by_pred
                .get(pred as usize)
                .map_or(&[], |v| v.as_slice()),
        };
        let lo = list.partition_point(|&i| i < range.start);
        let hi = list.partition_point(|&i| i < range.end);
        &list[lo..hi.max(lo)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atoms_are_numbered_in_order_and_indexed_by_argument() {
        let mut s = Store::new(2);
        assert!(s.insert(0, &[1, 2]));
        assert!(s.insert(0, &[1, 3]));
        assert!(!s.insert(0, &[1, 2]), "a duplicate is not added");
        assert!(s.insert(1, &[]));
        assert!(!s.insert(7, &[1]), "an unknown predicate is refused");
        assert_eq!(s.len(), 3);
        assert_eq!(s.find(0, &[1, 3]), Some(1));
        assert_eq!(s.find(1, &[]), Some(2));
        assert_eq!(s.find(0, &[3, 1]), None);
        let all = 0..s.len();
        assert_eq!(s.candidates(0, None, &all), &[0, 1]);
        assert_eq!(s.candidates(0, Some((1, 3)), &all), &[1]);
        assert_eq!(s.candidates(0, Some((0, 1)), &(1..3)), &[1]);
        assert_eq!(s.candidates(0, Some((0, 2)), &all), &[] as &[u32]);
        assert_eq!(s.atom(1), (0, &[1u32, 3][..]));
        assert_eq!(s.atoms(1..9).count(), 2);
    }
}
