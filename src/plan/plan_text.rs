//! Plans and their text form: Fast Downward's `sas_plan` format, one `(action arg ...)` per line,
//! then the cost line `; cost = N (unit cost)` or `; cost = N (general cost)`; other `;` comments are
//! ignored when parsing, the cost line is read ([`parse_plan_file`]).

use serde::{Deserialize, Serialize};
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

/// Which cost a plan's cost counts, as Fast Downward labels it: `unit` (one per step: the task has no
/// `(:metric minimize (total-cost))`, or every action costs 1) or `general` (the action costs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CostKind {
    Unit,
    General,
}

/// A plan's cost with its kind; `Display` gives `7 (general cost)`, as in `sas_plan`'s last line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanCost {
    pub value: u64,
    pub kind: CostKind,
}

impl PlanCost {
    /// One per step.
    pub fn unit(steps: usize) -> PlanCost {
        PlanCost {
            value: steps as u64,
            kind: CostKind::Unit,
        }
    }
}

impl fmt::Display for PlanCost {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            CostKind::Unit => "unit cost",
            CostKind::General => "general cost",
        };
        write!(f, "{} ({kind})", self.value)
    }
}

/// The `sas_plan` text of these steps: one per line, then `; cost = ...` (always the last line).
pub fn plan_text<S: fmt::Display>(steps: &[S], cost: PlanCost) -> String {
    let mut text = String::new();
    for s in steps {
        text.push_str(&format!("{s}\n"));
    }
    text.push_str(&format!("; cost = {cost}\n"));
    text
}

/// `sas_plan` text with the unit cost: one step per line, then `; cost = N (unit cost)` (a plan of a
/// model with action costs is written with [`plan_text`] and its real cost).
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

/// The cost a plan file states: `; cost = 7 (general cost)` (the kind may be missing).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct StatedCost {
    pub value: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<CostKind>,
    /// 1-based line of the cost comment.
    pub line: usize,
}

/// A parsed plan file: the steps and the cost it states, if any.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PlanFile {
    pub plan: Plan,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stated_cost: Option<StatedCost>,
}

/// Why a cost line of a plan file cannot be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
enum CostLineError {
    #[error("the cost must be a whole number at least 0, not {0:?}")]
    NotANumber(String),
    #[error("the cost kind must be (unit cost) or (general cost), not ({0})")]
    UnknownKind(String),
}

/// Reads a `; cost = ...` comment (`comment` without the `;`): `None` when the comment is about
/// something else, `Err` when it is a cost line that cannot be read.
fn cost_comment(comment: &str) -> Option<Result<(u64, Option<CostKind>), CostLineError>> {
    let rest = comment.trim().strip_prefix("cost")?.trim_start();
    let rest = rest.strip_prefix('=')?.trim();
    let (num, kind) = match rest.split_once('(') {
        Some((n, k)) => (n.trim(), Some(k.trim())),
        None => (rest, None),
    };
    let Ok(value) = num.parse::<u64>() else {
        return Some(Err(CostLineError::NotANumber(num.to_string())));
    };
    let kind = match kind.map(|k| k.trim_end_matches(')').trim()) {
        None => None,
        Some("unit cost") => Some(CostKind::Unit),
        Some("general cost") => Some(CostKind::General),
        Some(k) => return Some(Err(CostLineError::UnknownKind(k.to_string()))),
    };
    Some(Ok((value, kind)))
}

/// Parses `sas_plan` text, steps only (see [`parse_plan_file`]).
pub fn parse_plan(text: &str) -> Result<Plan, PlanParseError> {
    parse_plan_file(text).map(|f| f.plan)
}

/// Parses `sas_plan` text: blank lines and `;` comments are skipped, except the cost line
/// `; cost = N (unit cost|general cost)` (at most one), which is read; each other line must be
/// `(name arg ...)`. Names are kept as written (matching against the model is case-insensitive).
/// Also accepts an optional `N:` step-number prefix and a trailing `[cost]`, as other planners print.
pub fn parse_plan_file(text: &str) -> Result<PlanFile, PlanParseError> {
    let mut steps = Vec::new();
    let mut stated_cost: Option<StatedCost> = None;
    for (i, raw) in text.lines().enumerate() {
        let (line, comment) = raw.split_once(';').unwrap_or((raw, ""));
        let line = line.trim();
        if let Some(read) = cost_comment(comment) {
            let err = |message: String| PlanParseError {
                line: i + 1,
                message,
            };
            let (value, kind) = read.map_err(|e| err(e.to_string()))?;
            if let Some(first) = stated_cost {
                return Err(err(format!(
                    "a second cost line (the first is line {})",
                    first.line
                )));
            }
            stated_cost = Some(StatedCost {
                value,
                kind,
                line: i + 1,
            });
        }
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
    Ok(PlanFile {
        plan: Plan { steps },
        stated_cost,
    })
}

/// A plan's length in words: `1 step`, `9 steps`.
pub fn steps(n: usize) -> String {
    if n == 1 {
        "1 step".into()
    } else {
        format!("{n} steps")
    }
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

    #[test]
    fn reads_the_cost_line() {
        let f = parse_plan_file("(a b)\n; found it\n; cost = 12 (general cost)\n").unwrap();
        assert_eq!(f.plan.steps.len(), 1);
        let c = f.stated_cost.unwrap();
        assert_eq!((c.value, c.kind, c.line), (12, Some(CostKind::General), 3));
        let c = parse_plan_file("(a)\n;cost=3")
            .unwrap()
            .stated_cost
            .unwrap();
        assert_eq!((c.value, c.kind), (3, None));
        assert_eq!(parse_plan_file("(a)\n; costly").unwrap().stated_cost, None);
        assert_eq!(parse_plan_file("(a)").unwrap().stated_cost, None);
        for bad in [
            "(a)\n; cost = -1 (unit cost)",
            "(a)\n; cost = x",
            "(a)\n; cost = 1 (free)",
            "(a)\n; cost = 1\n; cost = 1",
        ] {
            let line = bad.lines().count();
            assert_eq!(parse_plan_file(bad).unwrap_err().line, line, "{bad}");
        }
    }

    #[test]
    fn an_unreadable_cost_line_is_said_in_the_plan_files_terms() {
        let message = |text: &str| parse_plan_file(text).unwrap_err().to_string();
        assert_eq!(
            message("(a)\n; cost = x"),
            "plan line 2: the cost must be a whole number at least 0, not \"x\""
        );
        assert_eq!(
            message("(a)\n; cost = 1 (free)"),
            "plan line 2: the cost kind must be (unit cost) or (general cost), not (free)"
        );
    }

    #[test]
    fn writes_the_cost_line_as_fast_downward() {
        let general = PlanCost {
            value: 42,
            kind: CostKind::General,
        };
        assert_eq!(
            plan_text(&["(up e1 f0 f1)", "(down e1 f1 f0)"], general),
            "(up e1 f0 f1)\n(down e1 f1 f0)\n; cost = 42 (general cost)\n"
        );
        assert_eq!(
            plan_text::<&str>(&[], PlanCost::unit(0)),
            "; cost = 0 (unit cost)\n"
        );
        let f = parse_plan_file(&plan_text(&["(a x)"], general)).unwrap();
        assert_eq!(f.stated_cost.map(|c| c.value), Some(42));
    }
}
