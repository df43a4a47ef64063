//! Line diff between two model texts, and which diagnostics a proposal fixed or introduced — what a
//! reviewer reads before accepting an LLM correction.

use crate::diagnostic::Diagnostic;

/// One line of a diff.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DiffLine {
    Same(String),
    Added(String),
    Removed(String),
}

/// Above this many cells the middle part is shown as removed-then-added instead of aligned.
const MAX_CELLS: usize = 4_000_000;

/// A line diff (longest common subsequence after trimming the common prefix and suffix).
pub fn diff_lines(old: &str, new: &str) -> Vec<DiffLine> {
    let a: Vec<&str> = old.lines().collect();
    let b: Vec<&str> = new.lines().collect();
    let prefix = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let suffix = a[prefix..]
        .iter()
        .rev()
        .zip(b[prefix..].iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    let (am, bm) = (&a[prefix..a.len() - suffix], &b[prefix..b.len() - suffix]);
    let mut out: Vec<DiffLine> = a[..prefix]
        .iter()
        .map(|l| DiffLine::Same(l.to_string()))
        .collect();
    if am.len().saturating_mul(bm.len()) > MAX_CELLS {
        out.extend(am.iter().map(|l| DiffLine::Removed(l.to_string())));
        out.extend(bm.iter().map(|l| DiffLine::Added(l.to_string())));
    } else {
        // lcs[i][j] = LCS length of am[i..] and bm[j..]
        let (n, m) = (am.len(), bm.len());
        let mut lcs = vec![0u32; (n + 1) * (m + 1)];
        let at = |i: usize, j: usize| i * (m + 1) + j;
        for i in (0..n).rev() {
            for j in (0..m).rev() {
                lcs[at(i, j)] = if am[i] == bm[j] {
                    lcs[at(i + 1, j + 1)] + 1
                } else {
                    lcs[at(i + 1, j)].max(lcs[at(i, j + 1)])
                };
            }
        }
        let (mut i, mut j) = (0, 0);
        while i < n || j < m {
            if i < n && j < m && am[i] == bm[j] {
                out.push(DiffLine::Same(am[i].to_string()));
                i += 1;
                j += 1;
            } else if i < n && (j == m || lcs[at(i + 1, j)] >= lcs[at(i, j + 1)]) {
                out.push(DiffLine::Removed(am[i].to_string()));
                i += 1;
            } else {
                out.push(DiffLine::Added(bm[j].to_string()));
                j += 1;
            }
        }
    }
    out.extend(
        a[a.len() - suffix..]
            .iter()
            .map(|l| DiffLine::Same(l.to_string())),
    );
    out
}

/// Lines added and removed.
pub fn diff_stats(d: &[DiffLine]) -> (usize, usize) {
    d.iter().fold((0, 0), |(a, r), l| match l {
        DiffLine::Added(_) => (a + 1, r),
        DiffLine::Removed(_) => (a, r + 1),
        DiffLine::Same(_) => (a, r),
    })
}

fn key(d: &Diagnostic) -> (&str, &str) {
    (d.code.as_str(), d.message.as_str())
}

/// Diagnostics of `old` that `new` no longer has (fixed) and those `new` brings (introduced),
/// compared by code and message (paths move when entries are added or removed).
pub fn diagnostic_changes<'a>(
    old: &'a [Diagnostic],
    new: &'a [Diagnostic],
) -> (Vec<&'a Diagnostic>, Vec<&'a Diagnostic>) {
    use std::collections::HashMap;
    let count = |ds: &'a [Diagnostic]| {
        let mut m: HashMap<(&str, &str), usize> = HashMap::new();
        for d in ds {
            *m.entry(key(d)).or_default() += 1;
        }
        m
    };
    let (mut co, mut cn) = (count(old), count(new));
    let fixed = old
        .iter()
        .filter(|d| {
            let k = key(d);
            let in_new = cn
                .get_mut(&k)
                .filter(|n| **n > 0)
                .map(|n| *n -= 1)
                .is_some();
            !in_new
        })
        .collect();
    let introduced = new
        .iter()
        .filter(|d| {
            let k = key(d);
            let in_old = co
                .get_mut(&k)
                .filter(|n| **n > 0)
                .map(|n| *n -= 1)
                .is_some();
            !in_old
        })
        .collect();
    (fixed, introduced)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::Code;

    #[test]
    fn diffs_lines() {
        let d = diff_lines("a\nb\nc\nd", "a\nc\nx\nd");
        assert_eq!(
            d,
            vec![
                DiffLine::Same("a".into()),
                DiffLine::Removed("b".into()),
                DiffLine::Same("c".into()),
                DiffLine::Added("x".into()),
                DiffLine::Same("d".into())
            ]
        );
        assert_eq!(diff_stats(&d), (1, 1));
        assert_eq!(diff_lines("", "").len(), 0);
        assert_eq!(diff_stats(&diff_lines("a", "")), (0, 1));
    }

    #[test]
    fn fixed_and_introduced() {
        let d = |c: Code, m: &str| Diagnostic::new(c, "/x", m, "s");
        let old = vec![d(Code::WrongTypeForm, "A"), d(Code::MissingPredicate, "B")];
        let new = vec![
            d(Code::MissingPredicate, "B"),
            d(Code::UndefinedObject, "C"),
        ];
        let (f, i) = diagnostic_changes(&old, &new);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].code, Code::WrongTypeForm);
        assert_eq!(i[0].code, Code::UndefinedObject);
    }
}
