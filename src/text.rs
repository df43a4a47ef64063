//! Untrusted text made safe for a terminal: every control character (C0, DEL, C1) becomes a visible
//! stand-in, so model names, LLM replies, provider error bodies and PDDL identifiers can never send an
//! escape sequence (OSC 52 clipboard writes, window titles, screen clears) to the user's terminal.
//!
//! Each replacement is one printable, one-column character, so a sanitized string keeps its width:
//! C0 controls become the Unicode control pictures (ESC → `␛`, BEL → `␇`), DEL becomes `␡`, and the
//! C1 controls (U+0080–U+009F, which some terminals act on like `ESC [`), the bidirectional
//! embeddings, overrides, isolates and marks (U+202A–U+202E, U+2066–U+2069, U+200E, U+200F, U+061C)
//! and the invisible zero-width characters (U+200B, U+2060, U+FEFF) become `�`. The CLI passes
//! every human-readable line through [`sanitize`]; the TUI passes every drawn cell through
//! [`visible`]; JSON output goes through [`escape_json`]; files meant to be read (PDDL comments,
//! `report.md`) go through [`escape_in_file`], which writes each as `\u{XXXX}`.

use std::borrow::Cow;

/// The stand-in for a control character (any C0 including `\n` and `\t`, DEL, C1); `None` for a
/// character that is safe to print as is.
pub fn visible(c: char) -> Option<char> {
    match c {
        '\u{0}'..='\u{1f}' => char::from_u32(0x2400 + c as u32),
        '\u{7f}' => Some('\u{2421}'),
        '\u{80}'..='\u{9f}' => Some('\u{fffd}'),
        // Bidirectional embeddings, overrides and isolates reorder what a terminal shows (text that
        // reads differently from what it is, as in "Trojan source"): shown as `�` too.
        c if is_invisible_format(c) => Some('\u{fffd}'),
        _ => None,
    }
}

/// The bidirectional controls (embeddings, overrides, isolates, marks) and the zero-width characters
/// that make text read differently from what it is ("Trojan source"), or hide a difference between
/// two names that look the same. The zero-width joiners U+200C/U+200D, which scripts and emoji need,
/// are not among them.
fn is_invisible_format(c: char) -> bool {
    matches!(
        c,
        '\u{202a}'..='\u{202e}'
            | '\u{2066}'..='\u{2069}'
            | '\u{200e}'
            | '\u{200f}'
            | '\u{061c}'
            | '\u{200b}'
            | '\u{2060}'
            | '\u{feff}'
    )
}

/// True when `c` is a control character a terminal may act on (what [`visible`] replaces).
pub fn is_control(c: char) -> bool {
    visible(c).is_some()
}

/// `s` with every control character except newline and tab replaced by its visible stand-in;
/// borrowed (no copy) when there is none.
pub fn sanitize(s: &str) -> Cow<'_, str> {
    replace(s, |c| c != '\n' && c != '\t')
}

/// `s` for one line: like [`sanitize`], and newline and tab are replaced too.
pub fn sanitize_line(s: &str) -> Cow<'_, str> {
    replace(s, |_| true)
}

fn replace(s: &str, applies: impl Fn(char) -> bool) -> Cow<'_, str> {
    if !s.chars().any(|c| applies(c) && is_control(c)) {
        return Cow::Borrowed(s);
    }
    Cow::Owned(
        s.chars()
            .map(|c| match visible(c) {
                Some(v) if applies(c) => v,
                _ => c,
            })
            .collect(),
    )
}

/// Serialized JSON made terminal-safe without changing its meaning: serde already writes C0 controls
/// as `\u00XX`; DEL and the C1 controls, which it leaves raw, are escaped the same way. (They can only
/// occur inside strings, where the escape denotes the same character.)
pub fn escape_json(json: &str) -> Cow<'_, str> {
    if !json.chars().any(is_control) {
        return Cow::Borrowed(json);
    }
    let mut out = String::with_capacity(json.len() + 16);
    for c in json.chars() {
        match c {
            '\u{7f}'..='\u{9f}' => out.push_str(&format!("\\u{:04x}", c as u32)),
            c if is_invisible_format(c) => out.push_str(&format!("\\u{:04x}", c as u32)),
            _ => out.push(c),
        }
    }
    Cow::Owned(out)
}

/// `s` for a text file a person reads (a PDDL comment, `report.md`): every control character but
/// newline and tab is written as the escape `\u{XXXX}`, so what the file shows is what it holds;
/// borrowed when there is none.
pub fn escape_in_file(s: &str) -> Cow<'_, str> {
    let escaped = |c: char| c != '\n' && c != '\t' && is_control(c);
    if !s.chars().any(escaped) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 16);
    for c in s.chars() {
        if escaped(c) {
            out.push_str(&format!("\\u{{{:04x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// The first control character in `s`, with its character offset, for readers that refuse names.
pub fn first_control(s: &str) -> Option<(usize, char)> {
    s.chars().enumerate().find(|(_, c)| is_control(*c))
}

/// A control character named for an error message: `U+001B (ESC)`-style, never the raw character.
pub fn describe_control(c: char) -> String {
    let name = match c {
        '\u{1b}' => " (ESC)",
        '\u{7}' => " (BEL)",
        '\u{9b}' => " (CSI)",
        '\u{9d}' => " (OSC)",
        '\u{7f}' => " (DEL)",
        '\t' => " (tab)",
        '\n' => " (newline)",
        '\r' => " (carriage return)",
        _ => "",
    };
    format!("U+{:04X}{name}", c as u32)
}

/// Hostile terminal sequences every sanitizer's tests feed it: ESC, BEL, OSC 52 (clipboard), OSC 0
/// (title), ESC[2J, C1 CSI.
#[cfg(test)]
pub(crate) const HOSTILE: [&str; 6] = [
    "\u{1b}",
    "\u{7}",
    "\u{1b}]52;c;aGVsbG8=\u{7}",
    "\u{1b}]0;title\u{7}",
    "\u{1b}[2J",
    "\u{9b}31m",
];

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn no_control_character_survives_and_width_is_kept() {
        for h in HOSTILE {
            let s = format!("name{h}end");
            let out = sanitize(&s);
            assert!(!out.chars().any(is_control), "{out:?}");
            assert_eq!(out.chars().count(), s.chars().count(), "{out:?}");
            assert!(out.starts_with("name") && out.ends_with("end"), "{out:?}");
            let line = sanitize_line(&s);
            assert_eq!(line, out);
        }
        assert_eq!(sanitize("a\u{1b}[2Jb"), "a\u{241b}[2Jb");
        assert_eq!(sanitize("bell\u{7}"), "bell\u{2407}");
        assert_eq!(sanitize("csi\u{9b}"), "csi\u{fffd}");
        assert_eq!(sanitize("del\u{7f}"), "del\u{2421}");
        assert_eq!(sanitize("cr\r"), "cr\u{240d}");
    }

    #[test]
    fn newline_and_tab_stay_except_in_a_line() {
        assert!(matches!(sanitize("a\n\tb"), Cow::Borrowed("a\n\tb")));
        assert_eq!(sanitize_line("a\n\tb"), "a\u{240a}\u{2409}b");
        assert!(matches!(sanitize("plain ünïcode ✓"), Cow::Borrowed(_)));
    }

    #[test]
    fn json_escape_keeps_the_value_and_removes_raw_controls() {
        for h in HOSTILE {
            let v = serde_json::json!({ "name": format!("x{h}y\u{7f}") });
            let raw = serde_json::to_string(&v).unwrap();
            let safe = escape_json(&raw);
            assert!(!safe.chars().any(is_control), "{safe}");
            let back: serde_json::Value = serde_json::from_str(&safe).unwrap();
            assert_eq!(back, v);
        }
    }

    #[test]
    fn first_control_finds_the_offset() {
        assert_eq!(first_control("ab\u{1b}c"), Some((2, '\u{1b}')));
        assert_eq!(first_control("abc"), None);
        assert_eq!(describe_control('\u{1b}'), "U+001B (ESC)");
    }

    #[test]
    fn bidirectional_overrides_are_replaced_and_refused() {
        let trojan = "access\u{202e}nimda\u{2066}x\u{2069}";
        let clean = sanitize(trojan);
        assert!(
            !clean.contains('\u{202e}') && !clean.contains('\u{2066}'),
            "{clean}"
        );
        assert_eq!(clean.chars().count(), trojan.chars().count());
        assert_eq!(first_control(trojan), Some((6, '\u{202e}')));
        let json = serde_json::to_string(trojan).unwrap();
        let safe = escape_json(&json);
        assert!(safe.contains("\\u202e"), "{safe}");
        assert_eq!(serde_json::from_str::<String>(&safe).unwrap(), trojan);
    }

    #[test]
    fn marks_and_zero_width_characters_are_controls_too() {
        for c in [
            '\u{200e}', '\u{200f}', '\u{061c}', '\u{200b}', '\u{2060}', '\u{feff}',
        ] {
            assert!(is_control(c), "U+{:04X}", c as u32);
            let s = format!("ball{c}1");
            assert_eq!(sanitize(&s), "ball\u{fffd}1");
            let json = serde_json::to_string(&s).unwrap();
            assert!(!escape_json(&json).contains(c));
        }
        // The joiners scripts and emoji need stay as they are.
        assert!(!is_control('\u{200d}') && !is_control('\u{200c}'));
    }

    #[test]
    fn a_file_shows_each_control_as_its_escape() {
        let s = "move\u{202e}evil\u{200b} x\u{1b}[2J\n\tok";
        assert_eq!(
            escape_in_file(s),
            "move\\u{202e}evil\\u{200b} x\\u{001b}[2J\n\tok"
        );
        assert!(matches!(escape_in_file("plain ✓\n"), Cow::Borrowed(_)));
    }
}
