//! Argument orders: an aligned predicate or action whose reference counterpart takes the same
//! parameters in another order, as a permutation `p` (the candidate's argument `i` is the
//! reference's argument `p[i]`), and its use when arguments go from one vocabulary to the other.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// The argument orders of an alignment, per candidate name: `[1, 0]` for `holding(g, b)` aligned
/// to `carry(b, g)`. A name not listed keeps the order it is written in.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Parameters {
    pub predicates: BTreeMap<String, Vec<usize>>,
    pub actions: BTreeMap<String, Vec<usize>>,
}

impl Parameters {
    pub fn is_empty(&self) -> bool {
        self.predicates.is_empty() && self.actions.is_empty()
    }
}

/// Whether `p` holds each of `0..p.len()` once.
pub fn is_permutation(p: &[usize]) -> bool {
    let mut seen = vec![false; p.len()];
    p.iter()
        .all(|&x| x < p.len() && !std::mem::replace(&mut seen[x], true))
}

/// Whether `p` leaves every argument where it is.
pub fn is_identity(p: &[usize]) -> bool {
    p.iter().enumerate().all(|(i, &x)| i == x)
}

/// The order back: where each argument of the reference's goes among the candidate's.
pub fn inverse(p: &[usize]) -> Vec<usize> {
    let mut out = vec![0; p.len()];
    for (i, &x) in p.iter().enumerate() {
        if let Some(slot) = out.get_mut(x) {
            *slot = i;
        }
    }
    out
}

/// `args` placed by `order` (argument `i` goes to position `order[i]`); as they are without an
/// order, or with one that does not fit them.
pub fn placed<T: Clone>(args: &[T], order: Option<&Vec<usize>>) -> Vec<T> {
    let mut out = args.to_vec();
    if let Some(o) = order.filter(|o| o.len() == args.len() && is_permutation(o)) {
        for (a, &to) in args.iter().zip(o) {
            out[to] = a.clone();
        }
    }
    out
}

/// The orders of one direction: per name of the side the arguments come from, where each goes.
pub type Orders = HashMap<String, Vec<usize>>;

/// The orders from the candidate's names to the reference's (every one not the identity) and
/// back, per the reference's names through `names` (candidate name to reference name).
pub fn both_ways(
    orders: &BTreeMap<String, Vec<usize>>,
    names: &HashMap<String, String>,
) -> (Orders, Orders) {
    let mut to = Orders::new();
    let mut back = Orders::new();
    for (c, p) in orders {
        if is_identity(p) || !is_permutation(p) {
            continue;
        }
        if let Some(r) = names.get(c) {
            to.insert(c.clone(), p.clone());
            back.insert(r.clone(), inverse(p));
        }
    }
    (to, back)
}

/// Every permutation of `0..n` whose position `i` may take `j` when `fits(i, j)`, in
/// lexicographic order (the identity first when it fits), at most `cap` of them.
pub fn permutations(n: usize, fits: &dyn Fn(usize, usize) -> bool, cap: usize) -> Vec<Vec<usize>> {
    fn go(
        n: usize,
        fits: &dyn Fn(usize, usize) -> bool,
        cap: usize,
        cur: &mut Vec<usize>,
        used: &mut [bool],
        out: &mut Vec<Vec<usize>>,
    ) {
        if out.len() >= cap {
            return;
        }
        let i = cur.len();
        if i == n {
            out.push(cur.clone());
            return;
        }
        for j in 0..n {
            if !used[j] && fits(i, j) {
                used[j] = true;
                cur.push(j);
                go(n, fits, cap, cur, used, out);
                cur.pop();
                used[j] = false;
            }
        }
    }
    let mut out = Vec::new();
    go(n, fits, cap, &mut Vec::new(), &mut vec![false; n], &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_order_places_each_argument_and_its_inverse_brings_it_back() {
        let p = vec![2, 0, 1];
        assert!(is_permutation(&p) && !is_identity(&p));
        let args = ["a", "b", "c"];
        let there = placed(&args, Some(&p));
        assert_eq!(there, ["b", "c", "a"]);
        assert_eq!(placed(&there, Some(&inverse(&p))), args);
        assert!(!is_permutation(&[0, 0]));
        assert!(!is_permutation(&[1, 2]));
        // An order that does not fit leaves the arguments as they are.
        assert_eq!(placed(&args, Some(&vec![1, 0])), args);
    }

    #[test]
    fn permutations_respect_what_fits_and_start_with_the_identity() {
        let all = permutations(3, &|_, _| true, 100);
        assert_eq!(all.len(), 6);
        assert_eq!(all[0], vec![0, 1, 2]);
        let swapped = permutations(2, &|i, j| i != j, 100);
        assert_eq!(swapped, vec![vec![1, 0]]);
        assert_eq!(permutations(4, &|_, _| true, 5).len(), 5);
    }
}
