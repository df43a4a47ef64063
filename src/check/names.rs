//! What a PDDL name may be: the syntax of names and the keywords they must not be.

use super::messages;
use crate::diagnostic::Diagnostic;

/// PDDL keywords that break a PDDL file when used as the name of a type, predicate, action, object
/// or constant (compared ignoring case; PDDL is case-insensitive). `object` is only reserved for
/// things other than types: the type `OBJECT` is the root. Temporal words (`at`, `start`, `end`,
/// `over`) are left out: `at` is a classic predicate name, and we compile only classical PDDL.
const RESERVED: &[&str] = &[
    "define",
    "domain",
    "problem",
    "and",
    "or",
    "not",
    "imply",
    "either",
    "exists",
    "forall",
    "when",
    "object",
    "assign",
    "increase",
    "decrease",
    "scale-up",
    "scale-down",
];

/// Whether `name` is a PDDL name: an ASCII letter, then ASCII letters, digits, `-` or `_`.
pub fn is_valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Type names the readers reserve besides [`RESERVED`]: Fast Downward's translator takes a type
/// `number` for the type of numeric fluents and refuses the domain.
const RESERVED_TYPES: &[&str] = &["number"];

/// Whether `name` is a PDDL keyword (ignoring case); for a type, `OBJECT` is allowed and `NUMBER`
/// is not.
pub fn is_reserved(name: &str, is_type: bool) -> bool {
    RESERVED
        .iter()
        .any(|k| name.eq_ignore_ascii_case(k) && !(is_type && *k == "object"))
        || (is_type && RESERVED_TYPES.iter().any(|k| name.eq_ignore_ascii_case(k)))
}

/// Pushes invalid-name and reserved-name findings for a declared name.
pub fn check_name(
    out: &mut Vec<Diagnostic>,
    path: impl Fn() -> String,
    kind: &str,
    name: &str,
    is_type: bool,
) {
    if !is_valid_name(name) {
        out.push(messages::invalid_name(path(), kind, name));
    } else if is_reserved(name, is_type) {
        out.push(messages::reserved_name(path(), kind, name));
    }
}

/// Pushes an invalid-name finding for a parameter name (parameters are written `?name` in PDDL, so
/// keywords are harmless there).
pub fn check_param_name(out: &mut Vec<Diagnostic>, path: impl Fn() -> String, name: &str) {
    if !is_valid_name(name) {
        out.push(messages::invalid_name(path(), "parameter", name));
    }
}

/// Whether a type name is written in upper case (letters upper case; digits, `_` and `-` allowed).
pub fn is_upper_case(name: &str) -> bool {
    !name.chars().any(char::is_lowercase)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        for ok in ["at-robby", "ball1", "a", "CAR-1", "x_y"] {
            assert!(is_valid_name(ok), "{ok}");
        }
        for bad in ["", "1ball", "?x", "a b", "-a", "_a", "a.b", "é"] {
            assert!(!is_valid_name(bad), "{bad}");
        }
        assert!(is_reserved("AND", false));
        assert!(is_reserved("object", false));
        assert!(!is_reserved("OBJECT", true));
        assert!(is_reserved("EITHER", true));
        assert!(is_reserved("NUMBER", true));
        assert!(!is_reserved("number", false));
        assert!(!is_reserved("at", false));
        assert!(is_upper_case("CAR-1_X"));
        assert!(!is_upper_case("Ball"));
    }
}
