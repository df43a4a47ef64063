//! What step 4 found on the final model, grouped for the final check (`report.md`, `report.json`
//! and the TUI's export dialog): the actions this plan leaves unused though they are reachable, the
//! actions that can never be applied (with why and what to do), and the conditional effects that
//! never fire; all derived from the step-4 summary, so a resumed journal gives the same groups.

use super::event::PlanSummary;
use crate::diagnostic::Code;
use serde::Serialize;

/// The one sentence that scopes every step-4 finding to the problem it was computed on.
pub const SCOPE: &str = "These step-4 findings hold for this problem file only: reachability and \
the plan were computed on its objects, initial state and goal; another problem for the same \
domain may reach or need other actions.";

/// The most characters of one part (a reason, a suggestion, a list of names) of a finding's line in
/// `report.md` and the export dialog.
const PART_MAX: usize = 160;

/// An action that can never be applied in this problem.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UnreachableFinding {
    pub action: String,
    /// Why (the analysis's reasons); `""` when the summary holds none.
    pub reason: String,
    /// What to do, as the analysis suggests it; `""` when it holds none.
    pub suggestion: String,
}

/// A conditional effect that never fires.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeadEffectFinding {
    /// JSON pointer of the effect entry in the model.
    pub path: String,
    pub finding: String,
    pub suggestion: String,
}

/// Step 4's findings on one model, grouped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Step4Findings {
    /// Not used by this plan, though applicable.
    pub reachable_unused: Vec<String>,
    pub unreachable: Vec<UnreachableFinding>,
    pub dead_effects: Vec<DeadEffectFinding>,
}

impl Step4Findings {
    pub fn of(s: &PlanSummary) -> Step4Findings {
        let is_unreachable = |a: &String| {
            s.unreachable_actions
                .iter()
                .any(|u| u.eq_ignore_ascii_case(a))
        };
        let reachable_unused = s
            .unused_actions
            .iter()
            .filter(|a| !is_unreachable(a))
            .cloned()
            .collect();
        let unreachable = s
            .unreachable_actions
            .iter()
            .map(|a| {
                let quoted = format!("'{a}'");
                let d = s
                    .findings
                    .iter()
                    .find(|d| d.code == Code::UnreachableAction && d.message.contains(&quoted));
                UnreachableFinding {
                    action: a.clone(),
                    reason: d.map_or(String::new(), |d| {
                        let m = d
                            .message
                            .split_once(" in this problem: ")
                            .map_or(d.message.as_str(), |(_, r)| r);
                        m.trim_end_matches('.').to_string()
                    }),
                    suggestion: d.map_or(String::new(), |d| d.suggestion.clone()),
                }
            })
            .collect();
        let dead_effects = s
            .findings
            .iter()
            .filter(|d| d.code == Code::DeadConditionalEffect)
            .map(|d| DeadEffectFinding {
                path: d.path.clone(),
                finding: d.message.clone(),
                suggestion: d.suggestion.clone(),
            })
            .collect();
        Step4Findings {
            reachable_unused,
            unreachable,
            dead_effects,
        }
    }

    /// The final check's lines: one per group or finding, each on one line (control characters
    /// made visible), each part at most [`PART_MAX`] characters.
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        if !self.reachable_unused.is_empty() {
            out.push(format!(
                "reachable but not needed by this plan: {}",
                bounded(&self.reachable_unused.join(", "))
            ));
        }
        for u in &self.unreachable {
            let mut l = format!(
                "unreachable (never applicable) action: {}",
                bounded(&u.action)
            );
            if !u.reason.is_empty() {
                l.push_str(&format!(" — why: {}", bounded(&u.reason)));
            }
            if !u.suggestion.is_empty() {
                l.push_str(&format!(" — to do: {}", bounded(&u.suggestion)));
            }
            out.push(l);
        }
        for d in &self.dead_effects {
            out.push(format!(
                "dead conditional effect: {} — to do: {}",
                bounded(&d.finding),
                bounded(&d.suggestion)
            ));
        }
        out
    }
}

/// `s` on one line, at most [`PART_MAX`] characters (cut with `…`).
fn bounded(s: &str) -> String {
    let s = crate::text::sanitize_line(s);
    if s.chars().count() <= PART_MAX {
        return s.into_owned();
    }
    let mut cut: String = s.chars().take(PART_MAX - 1).collect();
    cut.push('…');
    cut
}
