//! Finds the JSON object inside an LLM reply: a Markdown code fence, prose around it, or bare JSON.

/// The part of `text` that most likely holds the JSON model, with its byte offset in `text`.
/// Preference: the first fenced block whose body starts with `{`; else the first balanced `{...}`
/// object (strings and escapes respected); else the trimmed text itself.
pub fn extract_json(text: &str) -> (usize, &str) {
    if let Some(found) = fenced(text) {
        return found;
    }
    if let Some(start) = text.find('{') {
        if let Some(end) = balanced_end(&text[start..]) {
            return (start, &text[start..start + end]);
        }
        // Unbalanced (truncated) object: hand the rest to the JSON reader, which reports where it stops.
        return (start, &text[start..]);
    }
    let trimmed_start = text.len() - text.trim_start().len();
    (trimmed_start, text.trim())
}

fn fenced(text: &str) -> Option<(usize, &str)> {
    let mut search = 0;
    while let Some(rel) = text[search..].find("```") {
        let open = search + rel;
        let after = open + 3;
        let line_end = text[after..].find('\n').map(|i| after + i + 1)?;
        let body_end = text[line_end..]
            .find("```")
            .map(|i| line_end + i)
            .unwrap_or(text.len());
        let body = &text[line_end..body_end];
        let lead = body.len() - body.trim_start().len();
        if body.trim_start().starts_with('{') {
            return Some((line_end + lead, body.trim()));
        }
        if body_end >= text.len() {
            return None;
        }
        search = body_end + 3;
    }
    None
}

/// Byte length of the balanced JSON object at the start of `s` (which starts with `{`).
fn balanced_end(s: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_str = false;
    let mut escaped = false;
    for (i, b) in s.bytes().enumerate() {
        if in_str {
            match (escaped, b) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match b {
            b'"' => in_str = true,
            b'{' | b'[' => depth += 1,
            b'}' | b']' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return Some(i + 1);
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::extract_json;

    #[test]
    fn finds_fenced_and_bare_json() {
        let t = "Here you go:\n```json\n{\"a\": 1}\n```\nHope it helps {not this}";
        assert_eq!(extract_json(t).1, "{\"a\": 1}");
        let t = "Sure! {\"a\": \"}\"} trailing";
        assert_eq!(extract_json(t).1, "{\"a\": \"}\"}");
        assert_eq!(extract_json("  {\"a\": [1, {}]}  ").1, "{\"a\": [1, {}]}");
        assert_eq!(extract_json("```\n{\"x\": 2}\n```").1, "{\"x\": 2}");
        assert_eq!(extract_json("{\"trunc\": [1, 2").1, "{\"trunc\": [1, 2");
        assert_eq!(extract_json("no json").1, "no json");
        assert_eq!(extract_json("```json\n").1, "```json");
    }
}
