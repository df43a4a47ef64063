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
    /// The table of these rows (for tests).
    #[cfg(test)]
    pub(crate) fn of(rows: &[&[u32]]) -> Csr {
        Csr::from_rows(rows.iter().map(|r| r.iter().copied()))
    }
    /// The number of rows.
    pub(crate) fn rows(&self) -> usize {
        self.start.len() - 1
    }
    #[inline]
    pub(crate) fn row(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// Passes over operators `0..n_ops` until a whole pass changes nothing: `visit(o, pre.row(o))`
/// says whether operator `o` changed anything. `None` when `stop()` asks to give up (checked
/// before each pass). The loop of the landmark and h² mutex fixpoints.
#[inline]
pub(crate) fn fixpoint(
    n_ops: usize,
    pre: &Csr,
    mut stop: impl FnMut() -> bool,
    mut visit: impl FnMut(usize, &[u32]) -> bool,
) -> Option<()> {
    let mut changed = true;
    while changed {
        if stop() {
            return None;
        }
        changed = false;
        for o in 0..n_ops {
            changed |= visit(o, pre.row(o));
        }
    }
    Some(())
}

/// The operator tables the landmark computation reads.
#[derive(Clone, Copy)]
pub(crate) struct OpTables<'a> {
    pub(crate) pre: &'a Csr,
    pub(crate) add: &'a Csr,
    pub(crate) del: &'a Csr,
    pub(crate) n_ops: usize,
}

impl<'a> OpTables<'a> {
    /// The tables of these rows, one per operator.
    pub(crate) fn of(pre: &'a Csr, add: &'a Csr, del: &'a Csr) -> OpTables<'a> {
        OpTables {
            pre,
            add,
            del,
            n_ops: pre.rows(),
        }
    }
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
}

impl RelaxedTables {
    pub(crate) fn new(ops: &[GroundOp]) -> RelaxedTables {
        RelaxedTables {
            pre: Csr::from_rows(ops.iter().map(|o| o.pre.iter().copied())),
            add: Csr::from_rows(ops.iter().map(|o| o.add.iter().copied())),
            del: Csr::from_rows(ops.iter().map(|o| o.del.iter().copied())),
        }
    }
    pub(crate) fn tables(&self) -> OpTables<'_> {
        OpTables::of(&self.pre, &self.add, &self.del)
    }
}
