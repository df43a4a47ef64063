//! JSON syntax colouring by line. (Finding the line of a JSON pointer is `crate::tui::json_lines`.)

use crate::tui::theme::{JsonRole, Theme};
use ratatui::style::Style;
use ratatui::text::{Line, Span};

/// Colours one line of (pretty-printed) JSON.
pub fn highlight<'a>(line: &'a str, theme: &Theme) -> Line<'a> {
    let mut spans = Vec::new();
    let b = line.as_bytes();
    let mut i = 0;
    let mut start = 0;
    let push = |spans: &mut Vec<Span<'a>>, from: usize, to: usize, style: Style| {
        if to > from {
            spans.push(Span::styled(&line[from..to], style));
        }
    };
    while i < b.len() {
        match b[i] {
            b'"' => {
                push(&mut spans, start, i, theme.json(JsonRole::Punctuation));
                let s = i;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i = (i + 1).min(b.len());
                let rest = line[i..].trim_start();
                let role = if rest.starts_with(':') {
                    JsonRole::Key
                } else {
                    JsonRole::String
                };
                push(&mut spans, s, i, theme.json(role));
                start = i;
            }
            b'0'..=b'9' | b'-' => {
                push(&mut spans, start, i, theme.json(JsonRole::Punctuation));
                let s = i;
                while i < b.len() && matches!(b[i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E')
                {
                    i += 1;
                }
                push(&mut spans, s, i, theme.json(JsonRole::Number));
                start = i;
            }
            b't' | b'f' | b'n'
                if ["true", "false", "null"]
                    .iter()
                    .any(|w| line[i..].starts_with(w)) =>
            {
                push(&mut spans, start, i, theme.json(JsonRole::Punctuation));
                let w = ["true", "false", "null"]
                    .into_iter()
                    .find(|w| line[i..].starts_with(w))
                    .unwrap_or("");
                push(&mut spans, i, i + w.len(), theme.json(JsonRole::Literal));
                i += w.len();
                start = i;
            }
            _ => i += 1,
        }
    }
    push(
        &mut spans,
        start,
        b.len(),
        theme.json(JsonRole::Punctuation),
    );
    Line::from(spans)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn highlight_keeps_the_text() {
        let t = Theme::default();
        for line in [
            "  \"domain\": \"gripper\",",
            "  [1, -2.5e3, true, null]",
            "\"a\\\"b\": {",
        ] {
            let l = highlight(line, &t);
            let s: String = l.spans.iter().map(|s| s.content.as_ref()).collect();
            assert_eq!(s, line);
        }
    }
}
