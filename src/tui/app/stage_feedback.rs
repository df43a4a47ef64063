//! `f` in the behaviour stage: the marked failing cases and witnesses (Space marks one; none
//! marked: the selected one) sent to the engine as the next behaviour round, or refused on the
//! message line with why (a pass, an unknown, a running LLM call, a proposal waiting, no result
//! for the current model). The engine checks them again.

use super::App;
use crate::pipeline::behaviour_feedback::{describe, refusal, ChosenItem, MAX_ITEMS};
use crate::pipeline::Command;
use crate::pipeline::PlanSummary;
use crate::tui::msg::Effect;
use crate::tui::stage_state::Entry;

/// Entry `entry` of `s` as the journal names it.
fn item_of(s: &PlanSummary, entry: Entry) -> ChosenItem {
    match entry {
        Entry::Case(index) => {
            let label = s
                .behaviour
                .as_ref()
                .and_then(|b| b.cases.get(index))
                .map(|c| c.label.clone())
                .unwrap_or_default();
            ChosenItem::Case { index, label }
        }
        Entry::Witness(index) => ChosenItem::Witness { index },
        Entry::Change(index) => ChosenItem::Change { index },
    }
}

impl App {
    /// Space: the selected entry marked for `f`, or unmarked; a pass or an unknown is refused with
    /// why, and so is a mark beyond [`MAX_ITEMS`].
    pub(super) fn toggle_mark(&mut self) {
        let Some(s) = self.step4_summary() else {
            self.warn("no behaviour result on the current model to mark");
            return;
        };
        let Some(entry) = self.selected_entry(s) else {
            self.warn("nothing to mark: the suite and the reference found no case or witness");
            return;
        };
        if let Some(i) = self.stage.marked.iter().position(|e| *e == entry) {
            self.stage.marked.remove(i);
            let n = self.stage.marked.len();
            self.info(format!("unmarked; {n} marked for f"));
            return;
        }
        let item = item_of(s, entry);
        if let Some(why) = refusal(s, std::slice::from_ref(&item)) {
            self.warn(why);
            return;
        }
        if self.stage.marked.len() >= MAX_ITEMS {
            self.warn(format!(
                "{MAX_ITEMS} are marked, as many as one feedback round carries: unmark one first \
                 (Space on it)"
            ));
            return;
        }
        let what = describe(s, &item);
        self.stage.marked.push(entry);
        let n = self.stage.marked.len();
        self.info(format!(
            "{what} marked; {n} marked: f sends them as one round (Space again unmarks)"
        ));
    }

    pub(super) fn send_stage_feedback(&mut self) -> Vec<Effect> {
        if !self.session.engine_open() {
            self.warn("no session is open: nothing to send feedback to");
            return Vec::new();
        }
        if self.run.in_flight.is_some() {
            self.warn(
                "an LLM call is running: send feedback once it has answered (Esc cancels it)",
            );
            return Vec::new();
        }
        if self.run.pending.is_some() {
            self.warn("a proposal waits for your review: decide it first (v shows it)");
            return Vec::new();
        }
        let Some(s) = self.step4_summary() else {
            let why = match (self.viewing_other_iteration(), self.run.step4_staleness()) {
                (Some(i), _) => format!("iteration {i} is shown: L goes back to the current model"),
                (None, Some(stale)) => format!("{stale} — press p"),
                (None, None) => "step 4 (p) checks it first".into(),
            };
            self.warn(format!(
                "no behaviour result on the current model to send: {why}"
            ));
            return Vec::new();
        };
        let entries = if self.stage.marked.is_empty() {
            let Some(entry) = self.selected_entry(s) else {
                self.warn("nothing to send: the suite and the reference found no case or witness");
                return Vec::new();
            };
            vec![entry]
        } else {
            // In the order the stage lists them.
            let mut m = self.stage.marked.clone();
            let order = crate::tui::behaviour_rows::entries(s);
            m.sort_by_key(|e| order.iter().position(|x| x == e));
            m
        };
        let items: Vec<ChosenItem> = entries.iter().map(|e| item_of(s, *e)).collect();
        if let Some(why) = refusal(s, &items) {
            self.warn(why);
            return Vec::new();
        }
        let (Some(fingerprint), Some(cur)) = (s.fingerprint.clone(), self.current()) else {
            return Vec::new();
        };
        if cur.fingerprint != fingerprint {
            self.warn("that verdict is for another model than the current one: nothing sent");
            return Vec::new();
        }
        let what: Vec<String> = items.iter().map(|i| describe(s, i)).collect();
        let what = match what.len() {
            1 => what[0].clone(),
            n => format!("{n} items ({})", what.join(", ")),
        };
        self.info(format!(
            "sending {what} to the LLM as one feedback round (its answer is reviewed)…"
        ));
        self.stage.marked.clear();
        vec![Effect::Command(Command::SendFeedback {
            fingerprint,
            items,
        })]
    }
}
