//! Behaviour a human chose to send as feedback (the TUI's `f` in the behaviour stage): which
//! failing cases and witnesses of one model's step-4 result, as journaled; whether a result holds
//! them (a pass, or an item of another model's result, is refused with why); and the words the
//! behaviour-feedback prompt says about exactly those items.

pub use super::chosen_item::{ChosenFeedback, ChosenItem};
use super::event::PlanSummary;
use crate::behaviour::CaseStatus;

/// "case 'a ball nobody carries is not dropped'", "witness 2 of the reference", ...: an item as a
/// notice names it.
pub fn describe(plan: &PlanSummary, item: &ChosenItem) -> String {
    match item {
        ChosenItem::Case { label, .. } => format!("case '{label}'"),
        ChosenItem::Witness { index } => format!("witness {} of the reference", index + 1),
        ChosenItem::Change { index } => match &plan.previous {
            Some(p) => format!("change {} from iteration {}", index + 1, p.at),
            None => format!("change {}", index + 1),
        },
    }
}

/// The most items one feedback round carries (its prompt says each in full).
pub const MAX_ITEMS: usize = 8;

/// Why `items` cannot be sent as feedback about `plan` (`None`: they can): none chosen, more than
/// [`MAX_ITEMS`], one chosen twice, an item the result does not hold, or one that does not fail (a
/// pass, or unknown: a limit is no finding).
pub fn refusal(plan: &PlanSummary, items: &[ChosenItem]) -> Option<String> {
    if items.is_empty() {
        return Some("nothing chosen to send as feedback".into());
    }
    if items.len() > MAX_ITEMS {
        return Some(format!(
            "{} items chosen: one feedback round carries at most {MAX_ITEMS}",
            items.len()
        ));
    }
    let twice = items
        .iter()
        .enumerate()
        .find(|(i, x)| items[..*i].contains(x));
    if let Some((_, item)) = twice {
        return Some(format!("{} is chosen twice", describe(plan, item)));
    }
    for item in items {
        let why = match item {
            ChosenItem::Case { index, label } => {
                let case = plan
                    .behaviour
                    .as_ref()
                    .and_then(|b| b.cases.get(*index))
                    .filter(|c| c.label == *label);
                match case.map(|c| c.status) {
                    None => Some(format!("this result has no case '{label}'")),
                    Some(CaseStatus::Pass) => Some(format!(
                        "case '{label}' passes: only a failing case or a witness is sent as feedback"
                    )),
                    Some(CaseStatus::Unknown) => Some(format!(
                        "case '{label}' is unknown (a limit stopped it, which is no finding): only a \
                         failing case or a witness is sent as feedback"
                    )),
                    Some(CaseStatus::Fail) => None,
                }
            }
            ChosenItem::Witness { index } => {
                let held = plan
                    .reference
                    .as_ref()
                    .is_some_and(|r| *index < r.witnesses.len());
                (!held).then(|| format!("this result has no witness {}", index + 1))
            }
            ChosenItem::Change { index } => {
                let held = plan
                    .previous
                    .as_ref()
                    .is_some_and(|p| *index < p.check.witnesses.len());
                (!held).then(|| format!("this result has no change {}", index + 1))
            }
        };
        if why.is_some() {
            return why;
        }
    }
    None
}

/// What the behaviour-feedback prompt says about the chosen `items` of `plan`: what they were
/// checked against, how many there are, and each one's text (numbered from 1).
pub fn render(plan: &PlanSummary, items: &[ChosenItem]) -> (String, usize, String) {
    let mut against: Vec<String> = Vec::new();
    let mut add = |what: String| {
        if !against.contains(&what) {
            against.push(what);
        }
    };
    let mut list = String::from("A human reviewer chose these to be fixed:\n");
    let mut n = 0;
    for item in items {
        match item {
            ChosenItem::Case { index, .. } => {
                let Some((b, c)) = plan
                    .behaviour
                    .as_ref()
                    .and_then(|b| Some((b, b.cases.get(*index)?)))
                else {
                    continue;
                };
                add(format!("the test suite {}", b.suite));
                n += 1;
                super::behaviour_check::render_case(n, c, &mut list);
            }
            ChosenItem::Witness { index } => {
                let Some((r, w)) = plan
                    .reference
                    .as_ref()
                    .and_then(|r| Some((r, r.witnesses.get(*index)?)))
                else {
                    continue;
                };
                add(format!("the reference domain {}", r.domain));
                n += 1;
                super::behaviour_check::render_witness(n, w, "the reference", &mut list);
            }
            ChosenItem::Change { index } => {
                let Some((p, w)) = plan
                    .previous
                    .as_ref()
                    .and_then(|p| Some((p, p.check.witnesses.get(*index)?)))
                else {
                    continue;
                };
                let then = format!("iteration {}", p.at);
                add(format!(
                    "the previous accepted model ({then}), whose behaviour here is the intended one"
                ));
                n += 1;
                list.push_str(&format!(
                    "(an unwanted change from {then}: behave as {then} did here)\n"
                ));
                super::behaviour_check::render_witness(n, w, &then, &mut list);
            }
        }
    }
    (against.join("; "), n, list)
}
