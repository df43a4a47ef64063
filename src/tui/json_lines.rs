//! Finding the line of pretty-printed JSON where a JSON pointer's value starts (to jump from a
//! diagnostic to its place in the model). Plain text in, a line number out; no drawing here.

/// The 0-based line where the value at `pointer` (RFC 6901, e.g. `/actions/1/effects/0`) starts, or
/// the nearest enclosing value that exists. `None` for text that is not JSON.
pub fn pointer_line(json: &str, pointer: &str) -> Option<usize> {
    let target: Vec<String> = pointer
        .split('/')
        .skip(1)
        .map(|p| p.replace("~1", "/").replace("~0", "~"))
        .collect();
    // Stack of (is_array, current key or index).
    let mut stack: Vec<(bool, String, usize)> = Vec::new();
    let mut best: Option<(usize, usize)> = None; // (depth matched, line)
    let mut line = 0usize;
    let mut pending_key: Option<String> = None;
    let b = json.as_bytes();
    let mut i = 0;
    let path_of = |stack: &[(bool, String, usize)]| -> Vec<String> {
        stack
            .iter()
            .map(|(arr, k, n)| if *arr { n.to_string() } else { k.clone() })
            .collect()
    };
    let value_start =
        |stack: &[(bool, String, usize)], line: usize, best: &mut Option<(usize, usize)>| {
            let p = path_of(stack);
            let matched = p.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if matched == p.len() && matched > best.map_or(0, |b| b.0) {
                *best = Some((matched, line));
            }
        };
    if target.is_empty() {
        return Some(0);
    }
    while i < b.len() {
        match b[i] {
            b'\n' => line += 1,
            b'"' => {
                let s = i + 1;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                let text = json.get(s..i.min(json.len())).unwrap_or("").to_string();
                let is_key = json
                    .get(i + 1..)
                    .map(|r| r.trim_start().starts_with(':'))
                    .unwrap_or(false);
                if is_key {
                    pending_key = Some(text);
                } else {
                    enter_value(&mut stack, &mut pending_key);
                    value_start(&stack, line, &mut best);
                    leave_value(&mut stack);
                }
            }
            b'{' | b'[' => {
                enter_value(&mut stack, &mut pending_key);
                value_start(&stack, line, &mut best);
                stack.push((b[i] == b'[', String::new(), usize::MAX));
            }
            b'}' | b']' => {
                stack.pop();
                leave_value(&mut stack);
            }
            c if c.is_ascii_alphanumeric() || c == b'-' => {
                enter_value(&mut stack, &mut pending_key);
                value_start(&stack, line, &mut best);
                while i + 1 < b.len()
                    && (b[i + 1].is_ascii_alphanumeric() || matches!(b[i + 1], b'.' | b'+' | b'-'))
                {
                    i += 1;
                }
                leave_value(&mut stack);
            }
            _ => {}
        }
        i += 1;
    }
    best.map(|b| b.1)
}

/// A value begins inside the top container: set its key or advance its index.
fn enter_value(stack: &mut [(bool, String, usize)], key: &mut Option<String>) {
    if let Some(top) = stack.last_mut() {
        if top.0 {
            top.2 = top.2.wrapping_add(1);
        } else if let Some(k) = key.take() {
            top.1 = k;
        }
    }
}

fn leave_value(_stack: &mut [(bool, String, usize)]) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_pointer_lines() {
        let m = crate::model::read_model(include_str!("../../tests/fixtures/models/gripper.json"))
            .model
            .unwrap();
        let json = crate::model::to_json_string(&m);
        let lines: Vec<&str> = json.lines().collect();
        let l = pointer_line(&json, "/actions/1/preconditions/0").unwrap();
        assert!(lines[l].contains("at(ball, room)"), "{}", lines[l]);
        let l = pointer_line(&json, "/actions/2/signature").unwrap();
        assert!(lines[l].contains("drop("), "{}", lines[l]);
        let l = pointer_line(&json, "/problem/goal/2").unwrap();
        assert!(lines[l].contains("ball3, roomb"), "{}", lines[l]);
        let l = pointer_line(&json, "/types/0").unwrap();
        assert!(lines[l].contains("ROOM"));
        // A pointer past the end falls back to the enclosing list.
        let l = pointer_line(&json, "/problem/goal/9").unwrap();
        assert!(lines[l].contains("\"goal\""), "{}", lines[l]);
        assert_eq!(pointer_line("not json", "/a"), None);
    }
}
