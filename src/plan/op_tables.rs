//! Flat tables over ground operators: compressed rows ([`Csr`]) and the operator tables the
//! landmarks, their orderings and the search read ([`OpTables`], [`RelaxedTables`]).

use super::grounded::GroundOp;

/// Compressed rows: row `i` is `items[start[i]..start[i + 1]]`.
pub(crate) struct Csr {
    pub(super) start: Vec<u32>,
    pub(super) items: Vec<u32>,
}

impl Csr {
    pub(crate) fn from_rows(rows: impl Iterator<Item = impl IntoIterator<Item = u32>>) -> Csr {
        let mut start = vec![0u32];
        let mut items = Vec::new();
        for r in rows {
            items.extend(r);
            start.push(items.len() as u32);
        }
        Csr { start, items }
    }
    #[inline]
    pub(crate) fn row(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// The operator tables the landmark computation reads.
#[derive(Clone, Copy)]
pub(crate) struct OpTables<'a> {
    pub(crate) pre: &'a Csr,
    pub(crate) add: &'a Csr,
    pub(crate) del: &'a Csr,
    pub(crate) n_ops: usize,
}

/// The tables over a task's relaxed operators (`complement::relaxed_ops`): each action, one
/// operator per conditional effect whose preconditions are the action's and the condition's and
/// whose adds are the effect's (as Fast Downward's `lm_rhw` reads them), one per derived rule, and
/// negative literals as complement facts. An effect conditional on `c` so achieves its adds only
/// where `c` holds, and a fact is a landmark only if every achiever, conditional ones with their
/// conditions, needs it: the fixpoint stays sound. The deletes of a conditional operator are what
/// firing the effect deletes, which only the orderings read.
pub(crate) struct RelaxedTables {
    pre: Csr,
    add: Csr,
    del: Csr,
    n_ops: usize,
}

impl RelaxedTables {
    pub(crate) fn new(ops: &[GroundOp]) -> RelaxedTables {
        RelaxedTables {
            pre: Csr::from_rows(ops.iter().map(|o| o.pre.iter().copied())),
            add: Csr::from_rows(ops.iter().map(|o| o.add.iter().copied())),
            del: Csr::from_rows(ops.iter().map(|o| o.del.iter().copied())),
            n_ops: ops.len(),
        }
    }
    pub(crate) fn tables(&self) -> OpTables<'_> {
        OpTables {
            pre: &self.pre,
            add: &self.add,
            del: &self.del,
            n_ops: self.n_ops,
        }
    }
}
