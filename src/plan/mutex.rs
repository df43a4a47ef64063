//! Static mutexes: pairs of facts never true together in a reachable state, from the h^2-style
//! fixpoint over reachable fact pairs (negative preconditions are ignored, which only adds pairs,
//! so every reported mutex is a real one). Used to derive reasonable landmark orderings.

use super::heuristic::Csr;

/// The pair table is n x n bits: give up above this many words (32 MiB).
const MAX_WORDS: usize = 1 << 22;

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

impl Mutexes {
    /// Computes the reachable pairs; `None` when the task is too large or `stop()` asks to give up.
    pub(crate) fn compute(
        n: usize,
        pre: &Csr,
        add: &Csr,
        del: &Csr,
        n_ops: usize,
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
        let mut q_set = vec![0u64; words];
        let mut dels = vec![0u64; words];
        let mut changed = true;
        while changed {
            if stop() {
                return None;
            }
            changed = false;
            for o in 0..n_ops {
                let p = pre.row(o);
                // Applicable in the pair relaxation: every precondition pair reachable.
                let ok = p
                    .iter()
                    .enumerate()
                    .all(|(i, &a)| p[i..].iter().all(|&b| bit(m.row(a as usize), b as usize)));
                if !ok {
                    continue;
                }
                // Facts that can hold together with all preconditions and survive `o`.
                match p.first() {
                    Some(&a) => q_set.copy_from_slice(m.row(a as usize)),
                    None => {
                        q_set.fill(0);
                        for v in 0..n {
                            if bit(m.row(v), v) {
                                q_set[v / 64] |= 1 << (v % 64);
                            }
                        }
                    }
                }
                for &a in p.iter().skip(1) {
                    for (t, s) in q_set.iter_mut().zip(m.row(a as usize)) {
                        *t &= s;
                    }
                }
                for &d in del.row(o) {
                    dels[d as usize / 64] |= 1 << (d % 64);
                }
                for (t, d) in q_set.iter_mut().zip(dels.iter()) {
                    *t &= !d;
                }
                for &d in del.row(o) {
                    dels[d as usize / 64] = 0;
                }
                for &a in add.row(o) {
                    q_set[a as usize / 64] |= 1 << (a % 64);
                }
                for &a in add.row(o) {
                    let a = a as usize;
                    for (w, &qw) in q_set.iter().enumerate() {
                        let mut new = qw & !m.reach[a * words + w];
                        if new == 0 {
                            continue;
                        }
                        changed = true;
                        m.reach[a * words + w] |= new;
                        while new != 0 {
                            let q = w * 64 + new.trailing_zeros() as usize;
                            new &= new - 1;
                            m.reach[q * words + a / 64] |= 1 << (a % 64);
                        }
                    }
                }
            }
        }
        Some(m)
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
}
