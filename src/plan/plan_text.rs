//! Plans and their text form: Fast Downward's `sas_plan` format, one `(action arg ...)` per line,
//! `;` comment lines (e.g. `; cost = 3 (unit cost)`) ignored when parsing.

use serde::Serialize;
use std::fmt;

/// One plan step: an action name and its object arguments.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct PlanStep {
    pub action: String,
    pub args: Vec<String>,
}

/// A sequential plan.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Plan {
    pub steps: Vec<PlanStep>,
}

impl fmt::Display for PlanStep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}", self.action)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

/// `sas_plan` text: one step per line, then `; cost = N (unit cost)`.
impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for s in &self.steps {
            writeln!(f, "{s}")?;
        }
        writeln!(f, "; cost = {} (unit cost)", self.steps.len())
    }
}

impl Plan {
    /// Distinct action names used, in first-use order.
    pub fn actions_used(&self) -> Vec<String> {
        let mut seen: Vec<String> = Vec::new();
        for s in &self.steps {
            if !seen.iter().any(|a| a.eq_ignore_ascii_case(&s.action)) {
                seen.push(s.action.clone());
            }
        }
        seen
    }
}

/// A line of plan text that is not a step.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error, Serialize)]
#[error("plan line {line}: {message}")]
pub struct PlanParseError {
    /// 1-based line number.
    pub line: usize,
    pub message: String,
}

/// Parses `sas_plan` text: blank lines and `;` comments are skipped; each other line must be
/// `(name arg ...)`. Names are kept as written (matching against the model is case-insensitive).
/// Also accepts an optional `N:` step-number prefix and a trailing `[cost]`, as other planners print.
pub fn parse_plan(text: &str) -> Result<Plan, PlanParseError> {
    let mut steps = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split(';').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let err = |m: &str| PlanParseError {
            line: i + 1,
            message: format!("{m}: {:?}", raw.trim()),
        };
        let mut body = line;
        if let Some((num, rest)) = body.split_once(':') {
            if num.trim().chars().all(|c| c.is_ascii_digit() || c == '.') && !num.trim().is_empty()
            {
                body = rest.trim();
            }
        }
        if let Some(pos) = body.rfind(')') {
            let tail = body[pos + 1..].trim();
            let bracketed = tail.starts_with('[') && tail.ends_with(']');
            if !tail.is_empty() && !bracketed {
                return Err(err("unexpected text after the closing parenthesis"));
            }
            body = &body[..=pos];
        }
        let Some(inner) = body.strip_prefix('(').and_then(|b| b.strip_suffix(')')) else {
            return Err(err("expected a step such as (pick ball1 rooma left)"));
        };
        if inner.contains('(') || inner.contains(')') {
            return Err(err("nested parentheses are not allowed in a plan step"));
        }
        let mut words = inner.split_whitespace();
        let Some(action) = words.next() else {
            return Err(err("empty step: expected an action name"));
        };
        steps.push(PlanStep {
            action: action.to_string(),
            args: words.map(str::to_string).collect(),
        });
    }
    Ok(Plan { steps })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_sas_plan() {
        let text = "(pick ball1 rooma left)\n(move rooma roomb)\n; cost = 2 (unit cost)\n";
        let p = parse_plan(text).unwrap();
        assert_eq!(p.steps.len(), 2);
        assert_eq!(p.steps[0].args, vec!["ball1", "rooma", "left"]);
        assert_eq!(p.to_string(), text);
        assert_eq!(parse_plan(&p.to_string()).unwrap(), p);
    }

    #[test]
    fn reports_bad_lines_with_numbers() {
        let e = parse_plan("(a b)\n\npick ball1\n").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(parse_plan("(a (b))").is_err());
        assert!(parse_plan("()").is_err());
        assert!(parse_plan("(a b) junk").is_err());
        let p = parse_plan("0: (MOVE A B) [1]\n1.0: (drop x)").unwrap();
        assert_eq!(p.steps[0].action, "MOVE");
        assert_eq!(p.steps[1].args, vec!["x"]);
    }
}
