//! `f` in the behaviour stage: the selected failing case or witness sent to the engine as the next
//! behaviour round, or refused on the message line with why (a pass, an unknown, a running LLM
//! call, a proposal waiting, no result for the current model). The engine checks it again.

use super::App;
use crate::pipeline::behaviour_feedback::{describe, refusal, ChosenItem};
use crate::pipeline::Command;
use crate::tui::msg::Effect;
use crate::tui::stage_state::Entry;

impl App {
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
        let Some(entry) = self.selected_entry(s) else {
            self.warn("nothing to send: the suite and the reference found no case or witness");
            return Vec::new();
        };
        let item = match entry {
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
        };
        let items = vec![item];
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
        self.info(format!(
            "sending {} to the LLM as feedback (its answer is reviewed)…",
            describe(s, &items[0])
        ));
        vec![Effect::Command(Command::SendFeedback {
            fingerprint,
            items,
        })]
    }
}
