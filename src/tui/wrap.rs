//! Word-wrapping lines of styled text into rows of at most a given display width, so a caller knows
//! which row each line starts on. Generic over the style token: the view wraps ratatui styles, the
//! step-4 row model wraps its roles. No drawing here.

use unicode_width::UnicodeWidthChar;

/// One line of text: a style for the whole line and runs of text with their own style.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StyledLine<S> {
    pub style: S,
    pub spans: Vec<(S, String)>,
}

impl<S: Copy> StyledLine<S> {
    /// A line of one run, the run unstyled (`plain`) and the line styled `style`.
    pub fn styled(text: impl Into<String>, style: S, plain: S) -> StyledLine<S> {
        StyledLine {
            style,
            spans: vec![(plain, text.into())],
        }
    }

    /// The line's text without styles.
    pub fn text(&self) -> String {
        self.spans.iter().map(|(_, t)| t.as_str()).collect()
    }
}

/// Wraps `lines` into rows of at most `width` display columns (breaking after the last space of a
/// row when there is one, else mid-word). Returns the rows and the first row of every input line.
pub fn wrap<S: Copy + PartialEq>(
    lines: Vec<StyledLine<S>>,
    width: u16,
) -> (Vec<StyledLine<S>>, Vec<usize>) {
    let width = width.max(1) as usize;
    let to_line = |cells: &[(char, S)], style: S| -> StyledLine<S> {
        let mut spans: Vec<(S, String)> = Vec::new();
        for &(c, st) in cells {
            match spans.last_mut() {
                Some((prev, buf)) if *prev == st => buf.push(c),
                _ => spans.push((st, c.to_string())),
            }
        }
        StyledLine { style, spans }
    };
    let mut rows = Vec::new();
    let mut first_row = Vec::with_capacity(lines.len());
    for line in lines {
        first_row.push(rows.len());
        let style = line.style;
        let cells: Vec<(char, S)> = line
            .spans
            .iter()
            .flat_map(|(st, text)| text.chars().map(move |c| (c, *st)))
            .collect();
        let mut row: Vec<(char, S)> = Vec::new();
        let mut used = 0;
        for cell in cells {
            let w = cell.0.width().unwrap_or(0);
            if used + w > width && used > 0 {
                let cut = row
                    .iter()
                    .rposition(|(c, _)| *c == ' ')
                    .filter(|&i| i > 0)
                    .map(|i| i + 1)
                    .unwrap_or(row.len());
                let rest: Vec<(char, S)> = row.split_off(cut);
                rows.push(to_line(&row, style));
                row = rest;
                used = row.iter().map(|(c, _)| c.width().unwrap_or(0)).sum();
            }
            row.push(cell);
            used += w;
        }
        rows.push(to_line(&row, style));
    }
    (rows, first_row)
}

/// The mark that starts a row continuing a wrapped line of the model pane.
pub const CONTINUED: &str = "↪ ";

/// A line of the model pane as rows of at most `width` columns: one row when it fits, else
/// wrapped at `width - 2` with every continuation row starting with `CONTINUED`.
pub fn continued<S: Copy + PartialEq>(
    line: StyledLine<S>,
    width: u16,
    mark: S,
) -> Vec<StyledLine<S>> {
    let fits = line
        .spans
        .iter()
        .flat_map(|(_, t)| t.chars())
        .map(|c| c.width().unwrap_or(0))
        .sum::<usize>()
        <= width as usize;
    if fits || width < 4 {
        return wrap(vec![line], width).0;
    }
    let (mut rows, _) = wrap(vec![line], width - 2);
    for r in rows.iter_mut().skip(1) {
        r.spans.insert(0, (mark, CONTINUED.to_string()));
    }
    rows
}

/// How many rows `continued` makes of a line of plain text.
pub fn continued_rows(text: &str, width: u16) -> usize {
    continued(StyledLine::styled(text, (), ()), width, ()).len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_line_continues_on_marked_rows() {
        let rows = continued(StyledLine::styled("aaaa bbbb cccc", 0u8, 0), 8, 9);
        let text: Vec<String> = rows.iter().map(StyledLine::text).collect();
        assert_eq!(text, vec!["aaaa ", "↪ bbbb ", "↪ cccc"]);
        assert!(text.iter().all(|t| t.chars().count() <= 8));
        assert_eq!(continued_rows("aaaa bbbb cccc", 8), 3);
        assert_eq!(continued_rows("short", 8), 1);
    }

    #[test]
    fn wraps_after_spaces_and_keeps_styles() {
        let line = StyledLine {
            style: 0u8,
            spans: vec![(1, "abc ".to_string()), (2, "defgh".to_string())],
        };
        let (rows, first) = wrap(vec![line.clone(), line], 6);
        assert_eq!(first, vec![0, 2]);
        assert_eq!(rows[0].spans, vec![(1, "abc ".to_string())]);
        assert_eq!(rows[1].spans, vec![(2, "defgh".to_string())]);
        // An empty line is one empty row.
        let (rows, _) = wrap(
            vec![StyledLine::<u8> {
                style: 0,
                spans: vec![],
            }],
            4,
        );
        assert_eq!(rows.len(), 1);
    }
}
