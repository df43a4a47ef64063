//! Fact landmarks of the delete relaxation (the LM^1 / Zhu–Givan fixpoint: the landmarks of a fact
//! are the fact plus the intersection, over its achievers, of the union of their preconditions'
//! landmarks) with natural orderings, and the LAMA landmark-count heuristic over them: landmarks not
//! yet accepted on the path, plus accepted goal landmarks that are false again.

use super::heuristic::Csr;

const NONE: u32 = u32::MAX;
/// The fixpoint keeps one bitset per fact: give up above this many words (32 MiB).
const MAX_WORDS: usize = 1 << 22;

pub(crate) struct Landmarks {
    /// The landmark facts (state variables).
    facts: Vec<u32>,
    /// State variable -> landmark index, `NONE` when not a landmark.
    index: Vec<u32>,
    /// Per landmark, the landmarks ordered before it.
    parents: Csr,
    is_goal: Vec<bool>,
    /// Words of an accepted set.
    pub(crate) words: usize,
}

#[inline]
fn bit(s: &[u64], i: usize) -> bool {
    s[i / 64] >> (i % 64) & 1 == 1
}

#[inline]
fn set(s: &mut [u64], i: usize) {
    s[i / 64] |= 1 << (i % 64);
}

impl Landmarks {
    /// Computes the landmarks of the goal; `None` when the task is too large for the fixpoint or
    /// `stop()` asks to give up. `ops` are (preconditions, add effects) per operator.
    pub(crate) fn compute(
        n: usize,
        pre: &Csr,
        add: &Csr,
        n_ops: usize,
        init: &[u32],
        goal: &[u32],
        mut stop: impl FnMut() -> bool,
    ) -> Option<Landmarks> {
        let w = n.div_ceil(64).max(1);
        if n.checked_mul(w)? > MAX_WORDS {
            return None;
        }
        let mut lm = vec![0u64; n * w];
        let mut reached = vec![false; n];
        for &f in init {
            reached[f as usize] = true;
            set(&mut lm[f as usize * w..(f as usize + 1) * w], f as usize);
        }
        let mut tmp = vec![0u64; w];
        let mut changed = true;
        while changed {
            if stop() {
                return None;
            }
            changed = false;
            for o in 0..n_ops {
                let p = pre.row(o);
                if !p.iter().all(|&v| reached[v as usize]) {
                    continue;
                }
                tmp.fill(0);
                for &v in p {
                    let src = &lm[v as usize * w..(v as usize + 1) * w];
                    for (t, s) in tmp.iter_mut().zip(src) {
                        *t |= s;
                    }
                }
                for &a in add.row(o) {
                    let a = a as usize;
                    let row = &mut lm[a * w..(a + 1) * w];
                    if !reached[a] {
                        reached[a] = true;
                        row.copy_from_slice(&tmp);
                        set(row, a);
                        changed = true;
                        continue;
                    }
                    for (i, (r, t)) in row.iter_mut().zip(&tmp).enumerate() {
                        let keep = if i == a / 64 { t | 1 << (a % 64) } else { *t };
                        let new = *r & keep;
                        if new != *r {
                            *r = new;
                            changed = true;
                        }
                    }
                }
            }
        }
        let mut index = vec![NONE; n];
        let mut facts = Vec::new();
        for &g in goal {
            if !reached[g as usize] {
                return None;
            }
            let row = &lm[g as usize * w..(g as usize + 1) * w];
            for (v, slot) in index.iter_mut().enumerate() {
                if bit(row, v) && *slot == NONE {
                    *slot = facts.len() as u32;
                    facts.push(v as u32);
                }
            }
        }
        let parents = Csr::from_rows(facts.iter().map(|&f| {
            let row = &lm[f as usize * w..(f as usize + 1) * w];
            let index = &index;
            (0..n)
                .filter(move |&v| v != f as usize && bit(row, v) && index[v] != NONE)
                .map(move |v| index[v])
                .collect::<Vec<u32>>()
        }));
        let mut is_goal = vec![false; facts.len()];
        for &g in goal {
            is_goal[index[g as usize] as usize] = true;
        }
        let words = facts.len().div_ceil(64).max(1);
        Some(Landmarks {
            facts,
            index,
            parents,
            is_goal,
            words,
        })
    }

    fn parents_accepted(&self, l: usize, acc: &[u64]) -> bool {
        self.parents.row(l).iter().all(|&p| bit(acc, p as usize))
    }

    /// The accepted set of `state` reached from a parent with accepted set `parent` (`None` for the
    /// initial state): the parent's, plus the landmarks true in `state` whose parents it accepted.
    pub(crate) fn accept(&self, parent: Option<&[u64]>, state: &[u64], out: &mut [u64]) {
        match parent {
            Some(p) => out.copy_from_slice(p),
            None => out.fill(0),
        }
        for (l, &f) in self.facts.iter().enumerate() {
            if !bit(out, l)
                && bit(state, f as usize)
                && parent.is_none_or(|p| self.parents_accepted(l, p))
            {
                set(out, l);
            }
        }
    }

    /// The landmark count: not accepted, plus accepted goals that are false in `state`.
    pub(crate) fn count(&self, acc: &[u64], state: &[u64]) -> u32 {
        let mut h = 0;
        for (l, &f) in self.facts.iter().enumerate() {
            if !bit(acc, l) || (self.is_goal[l] && !bit(state, f as usize)) {
                h += 1;
            }
        }
        h
    }

    /// Whether adding variable `v` achieves an interesting landmark: not accepted, parents accepted.
    #[inline]
    pub(crate) fn interesting(&self, v: u32, acc: &[u64]) -> bool {
        let l = self.index[v as usize];
        l != NONE && !bit(acc, l as usize) && self.parents_accepted(l as usize, acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csr(rows: &[&[u32]]) -> Csr {
        Csr::from_rows(rows.iter().map(|r| r.iter().copied()))
    }

    #[test]
    fn chain_and_alternatives() {
        // Facts: 0 init; op0: 0 -> 1; op1: 1 -> 3; op2: 0 -> 2; op3: 2 -> 3; op4: 3 -> 4.
        // Goal 4: landmarks are 0, 3, 4 (1 and 2 are alternatives), with 0 and 3 before 4.
        let pre = csr(&[&[0], &[1], &[0], &[2], &[3]]);
        let add = csr(&[&[1], &[3], &[2], &[3], &[4]]);
        let l = Landmarks::compute(5, &pre, &add, 5, &[0], &[4], || false).expect("landmarks");
        let mut facts = l.facts.clone();
        facts.sort_unstable();
        assert_eq!(facts, vec![0, 3, 4]);
        let goal = l.index[4] as usize;
        let mut parents: Vec<u32> = l
            .parents
            .row(goal)
            .iter()
            .map(|&p| l.facts[p as usize])
            .collect();
        parents.sort_unstable();
        assert_eq!(parents, vec![0, 3]);

        // Initial state {0}: only 0 accepted, two landmarks left.
        let s0 = [1u64];
        let mut acc0 = vec![0u64; l.words];
        l.accept(None, &s0, &mut acc0);
        assert_eq!(l.count(&acc0, &s0), 2);
        assert!(l.interesting(3, &acc0));
        assert!(!l.interesting(4, &acc0), "4 needs 3 first");
        // Reaching 4 before 3 does not accept it; reaching 3 then 4 does.
        let s4 = [1u64 | 1 << 4];
        let mut acc = vec![0u64; l.words];
        l.accept(Some(&acc0), &s4, &mut acc);
        assert_eq!(l.count(&acc, &s4), 2);
        let s3 = [1u64 | 1 << 3];
        let mut acc3 = vec![0u64; l.words];
        l.accept(Some(&acc0), &s3, &mut acc3);
        assert_eq!(l.count(&acc3, &s3), 1);
        let mut acc34 = vec![0u64; l.words];
        l.accept(Some(&acc3), &s4, &mut acc34);
        assert_eq!(l.count(&acc34, &s4), 0);
        // An accepted goal that is false again counts.
        l.accept(Some(&acc34), &s0, &mut acc);
        assert_eq!(l.count(&acc, &s0), 1);
    }

    #[test]
    fn unreachable_goal_has_no_landmarks() {
        let pre = csr(&[&[1]]);
        let add = csr(&[&[2]]);
        assert!(Landmarks::compute(3, &pre, &add, 1, &[0], &[2], || false).is_none());
    }
}
