//! Static mutexes: pairs of facts never true together in a reachable state, from the h^2-style
//! fixpoint over reachable fact pairs. Every approximation adds pairs, so every reported mutex is
//! a real one: negative preconditions and conditions are ignored, a conditional delete is taken
//! as not happening, and a derived atom (recomputed per state) is paired with everything. A
//! conditional effect adds its facts where the action's and its condition's facts can hold
//! together, beside whatever else the action may add. Used to derive reasonable landmark
//! orderings and to pack stored states.

use super::op_tables::{fixpoint, Csr};

/// The pair table is n x n bits: give up above this many words (32 MiB).
const MAX_WORDS: usize = 1 << 22;

/// Conditional effects as the fixpoint reads them: per operator its effect ids (`of`), per effect
/// its positive condition (`pre`) and its adds (`add`).
pub(crate) struct CondTables<'a> {
    pub(crate) of: &'a Csr,
    pub(crate) pre: &'a Csr,
    pub(crate) add: &'a Csr,
}

pub(crate) struct Mutexes {
    n: usize,
    words: usize,
    /// Row `p`, bit `q`: the pair {p, q} is reachable (bit `p` of row `p`: `p` is reachable).
    reach: Vec<u64>,
}

#[inline]
fn bit(s: &[u64], i: usize) -> bool {
    s[i / 64] >> (i % 64) & 1 == 1
}

/// Sets in `out` the adds of the operator (`own`) and of its conditional effects that may fire.
fn add_all(out: &mut [u64], own: &[u32], cond: Option<&CondTables>, fired: &[u32]) {
    for &a in own {
        out[a as usize / 64] |= 1 << (a % 64);
    }
    if let Some(c) = cond {
        for &e in fired {
            for &a in c.add.row(e as usize) {
                out[a as usize / 64] |= 1 << (a % 64);
            }
        }
    }
}

/// `out &= row`, word by word.
fn and_into(out: &mut [u64], row: &[u64]) {
    for (t, s) in out.iter_mut().zip(row) {
        *t &= s;
    }
}

impl Mutexes {
    /// Computes the reachable pairs of a STRIPS task; `None` when the task is too large or
    /// `stop()` asks to give up.
    #[cfg(test)]
    pub(crate) fn compute(
        n: usize,
        pre: &Csr,
        add: &Csr,
        del: &Csr,
        n_ops: usize,
        init: &[u32],
        stop: impl FnMut() -> bool,
    ) -> Option<Mutexes> {
        Self::compute_with(n, pre, add, del, n_ops, None, &[], init, stop)
    }

    /// Computes the reachable pairs with conditional effects `cond` and the derived atoms marked
    /// in `derived` (empty: none); `None` when the task is too large or `stop()` asks to give up.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn compute_with(
        n: usize,
        pre: &Csr,
        add: &Csr,
        del: &Csr,
        n_ops: usize,
        cond: Option<&CondTables>,
        derived: &[bool],
        init: &[u32],
        mut stop: impl FnMut() -> bool,
    ) -> Option<Mutexes> {
        let words = n.div_ceil(64).max(1);
        if n.checked_mul(words)? > MAX_WORDS {
            return None;
        }
        let mut m = Mutexes {
            n,
            words,
            reach: vec![0u64; n * words],
        };
        for &p in init {
            for &q in init {
                m.set(p as usize, q as usize);
            }
        }
        // A derived atom can hold with anything: its row and column are full, so it never blocks
        // an operator and is never reported mutex.
        for d in (0..n).filter(|&d| derived.get(d).copied().unwrap_or(false)) {
            for q in 0..n {
                m.set(d, q);
            }
        }
        let mut q_set = vec![0u64; words];
        let mut dels = vec![0u64; words];
        // The conditional effects of the operator at hand that may fire.
        let mut fired: Vec<u32> = Vec::new();
        fixpoint(n_ops, pre, &mut stop, |o, p| {
            let mut changed = false;
            // Applicable in the pair relaxation: every precondition pair reachable.
            if !m.together(p, &[]) {
                return false;
            }
            fired.clear();
            if let Some(c) = cond {
                fired.extend(c.of.row(o).iter().copied().filter(|&e| {
                    !c.add.row(e as usize).is_empty() && m.together(p, c.pre.row(e as usize))
                }));
            }
            for &d in del.row(o) {
                dels[d as usize / 64] |= 1 << (d % 64);
            }
            // The action's own adds hold with the facts that can hold with its
            // preconditions and survive it, and with whatever else it may add.
            if !add.row(o).is_empty() {
                m.survivors(p, &[], &dels, &mut q_set);
                add_all(&mut q_set, add.row(o), cond, &fired);
                changed |= m.add_pairs(add.row(o), &q_set);
            }
            // A conditional effect's adds, likewise where its condition holds too.
            if let Some(c) = cond {
                for &e in &fired {
                    m.survivors(p, c.pre.row(e as usize), &dels, &mut q_set);
                    add_all(&mut q_set, add.row(o), cond, &fired);
                    changed |= m.add_pairs(c.add.row(e as usize), &q_set);
                }
            }
            for &d in del.row(o) {
                dels[d as usize / 64] = 0;
            }
            changed
        })?;
        Some(m)
    }

    /// Whether every pair of facts in `a` and `b` together (each fact with itself included) is
    /// reachable. Plain loops over the two slices: this runs for every operator in every round,
    /// and `b` is empty for an action's own preconditions.
    fn together(&self, a: &[u32], b: &[u32]) -> bool {
        for (i, &x) in a.iter().enumerate() {
            let row = self.row(x as usize);
            if !a[i..].iter().chain(b).all(|&y| bit(row, y as usize)) {
                return false;
            }
        }
        for (i, &x) in b.iter().enumerate() {
            let row = self.row(x as usize);
            if !b[i..].iter().all(|&y| bit(row, y as usize)) {
                return false;
            }
        }
        true
    }

    /// Writes into `out` the facts that can hold together with every fact of `a` and `b` (every
    /// reachable fact when both are empty) and are not in `dels`.
    fn survivors(&self, a: &[u32], b: &[u32], dels: &[u64], out: &mut [u64]) {
        match a.first().or(b.first()) {
            Some(&f) => out.copy_from_slice(self.row(f as usize)),
            None => {
                out.fill(0);
                for v in 0..self.n {
                    if bit(self.row(v), v) {
                        out[v / 64] |= 1 << (v % 64);
                    }
                }
            }
        }
        for &f in a.iter().skip(1) {
            and_into(out, self.row(f as usize));
        }
        for &f in b.iter().skip(usize::from(a.is_empty())) {
            and_into(out, self.row(f as usize));
        }
        for (t, d) in out.iter_mut().zip(dels) {
            *t &= !d;
        }
    }

    /// Marks every pair of a fact in `adds` with a fact in `with` reachable; whether any was new.
    fn add_pairs(&mut self, adds: &[u32], with: &[u64]) -> bool {
        let words = self.words;
        let mut changed = false;
        for &a in adds {
            let a = a as usize;
            for (w, &qw) in with.iter().enumerate() {
                let mut new = qw & !self.reach[a * words + w];
                if new == 0 {
                    continue;
                }
                changed = true;
                self.reach[a * words + w] |= new;
                while new != 0 {
                    let q = w * 64 + new.trailing_zeros() as usize;
                    new &= new - 1;
                    self.reach[q * words + a / 64] |= 1 << (a % 64);
                }
            }
        }
        changed
    }

    /// Words of a row.
    pub(crate) fn words(&self) -> usize {
        self.words
    }

    /// Row `p`: bit `q` set when `p` and `q` can hold together (bit `p`: `p` is reachable).
    pub(crate) fn row(&self, p: usize) -> &[u64] {
        &self.reach[p * self.words..(p + 1) * self.words]
    }

    fn set(&mut self, p: usize, q: usize) {
        self.reach[p * self.words + q / 64] |= 1 << (q % 64);
        self.reach[q * self.words + p / 64] |= 1 << (p % 64);
    }

    /// Whether the distinct facts `p` and `q` are never true together in a reachable state.
    pub(crate) fn mutex(&self, p: u32, q: u32) -> bool {
        let (p, q) = (p as usize, q as usize);
        p != q && p < self.n && q < self.n && !bit(self.row(p), q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csr(rows: &[&[u32]]) -> Csr {
        Csr::from_rows(rows.iter().map(|r| r.iter().copied()))
    }

    #[test]
    fn one_token_moving() {
        // A token at 0, 1 or 2 (facts 0..3); fact 3 is a free flag set anywhere.
        // op0: 0 -> 1, op1: 1 -> 2, op2: (none) -> 3.
        let pre = csr(&[&[0], &[1], &[]]);
        let add = csr(&[&[1], &[2], &[3]]);
        let del = csr(&[&[0], &[1], &[]]);
        let m = Mutexes::compute(4, &pre, &add, &del, 3, &[0], || false).expect("mutexes");
        assert!(m.mutex(0, 1));
        assert!(m.mutex(0, 2));
        assert!(m.mutex(1, 2));
        assert!(!m.mutex(0, 3));
        assert!(!m.mutex(2, 3));
        assert!(!m.mutex(1, 1));
    }

    #[test]
    fn pair_needs_both_preconditions_together() {
        // op0: 0 -> 1 (deletes 0); op1: needs 0 and 1 -> 2. 0 and 1 are never together, so op1
        // never applies and 2 is unreachable (mutex with everything).
        let pre = csr(&[&[0], &[0, 1]]);
        let add = csr(&[&[1], &[2]]);
        let del = csr(&[&[0], &[]]);
        let m = Mutexes::compute(3, &pre, &add, &del, 2, &[0], || false).expect("mutexes");
        assert!(m.mutex(0, 1));
        assert!(m.mutex(2, 0));
        assert!(m.mutex(2, 1));
    }

    #[test]
    fn a_conditional_add_holds_with_the_action_adds_and_its_condition() {
        // init {0, 2}; op0: pre 0, del 0, add 1, and when 2 holds add 3. After it: {1, 2, 3}.
        // Read without its conditional effect, 3 would be unreachable and "mutex" with 1.
        let pre = csr(&[&[0]]);
        let add = csr(&[&[1]]);
        let del = csr(&[&[0]]);
        let of = csr(&[&[0]]);
        let (cpre, cadd) = (csr(&[&[2]]), csr(&[&[3]]));
        let cond = CondTables {
            of: &of,
            pre: &cpre,
            add: &cadd,
        };
        let m = Mutexes::compute_with(4, &pre, &add, &del, 1, Some(&cond), &[], &[0, 2], || false)
            .expect("mutexes");
        assert!(!m.mutex(1, 3));
        assert!(!m.mutex(2, 3));
        assert!(m.mutex(0, 3), "3 is added only where 0 is deleted");
        assert!(m.mutex(0, 1));
    }

    #[test]
    fn an_unmet_condition_adds_nothing() {
        // init {0}; op0: pre 0, add 1; op1: pre 1, when 2 holds add 3 (2 never holds): 3 is
        // unreachable, so mutex with everything.
        let pre = csr(&[&[0], &[1]]);
        let add = csr(&[&[1], &[]]);
        let del = csr(&[&[], &[]]);
        let of = csr(&[&[], &[0]]);
        let (cpre, cadd) = (csr(&[&[2]]), csr(&[&[3]]));
        let cond = CondTables {
            of: &of,
            pre: &cpre,
            add: &cadd,
        };
        let m = Mutexes::compute_with(4, &pre, &add, &del, 2, Some(&cond), &[], &[0], || false)
            .expect("mutexes");
        assert!(!m.mutex(0, 1));
        assert!(m.mutex(3, 1) && m.mutex(3, 0));
    }

    #[test]
    fn a_derived_atom_is_never_mutex_and_never_blocks() {
        // Fact 2 is derived (never in init here); op0 needs it and moves the token 0 -> 1.
        let pre = csr(&[&[0, 2]]);
        let add = csr(&[&[1]]);
        let del = csr(&[&[0]]);
        let derived = [false, false, true];
        let m = Mutexes::compute_with(3, &pre, &add, &del, 1, None, &derived, &[0], || false)
            .expect("mutexes");
        assert!(!m.mutex(2, 0) && !m.mutex(2, 1));
        assert!(
            m.mutex(0, 1),
            "op0 applies: 1 is reached, and only where 0 is deleted"
        );
        assert!(!m.mutex(1, 1));
    }
}
