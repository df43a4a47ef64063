//! The declared names nearest a written one, by edit distance (ignoring case), for "did you mean".

/// Levenshtein distance of the two names, ignoring case.
pub(crate) fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.to_lowercase().chars().collect();
    let b: Vec<char> = b.to_lowercase().chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == cb {
                prev
            } else {
                1 + prev.min(row[j]).min(cur)
            };
            prev = cur;
        }
    }
    row[b.len()]
}

/// Close enough to be a misspelling: one edit, or up to a third of the longer name.
fn close(d: usize, a: &str, b: &str) -> bool {
    d <= 1 || d * 3 <= a.chars().count().max(b.chars().count())
}

/// The candidates close to `written`, nearest first (ties in the candidates' order), without
/// `written` itself; at most `limit`.
pub(crate) fn nearest<'a>(
    written: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    limit: usize,
) -> Vec<&'a str> {
    let mut v: Vec<(usize, usize, &str)> = Vec::new();
    for (k, c) in candidates.into_iter().enumerate() {
        if c == written || v.iter().any(|(_, _, x)| *x == c) {
            continue;
        }
        let d = distance(written, c);
        if close(d, written, c) {
            v.push((d, k, c));
        }
    }
    v.sort();
    v.into_iter().take(limit).map(|(_, _, c)| c).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_ignores_case_and_counts_edits() {
        assert_eq!(distance("at-robby", "AT_robby"), 1);
        assert_eq!(distance("kitten", "sitting"), 3);
        assert_eq!(distance("", "ab"), 2);
    }

    #[test]
    fn nearest_keeps_close_names_nearest_first() {
        let c = ["holding", "hold", "free", "handempty"];
        assert_eq!(nearest("holdng", c, 3), vec!["holding", "hold"]);
        assert!(nearest("zzz", c, 3).is_empty());
    }
}
