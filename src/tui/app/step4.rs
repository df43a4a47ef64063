//! Step 4 from the TUI: asking the engine for it (one job at a time: the engine cancels a running
//! one), cancelling it, and stepping through the current model's plan.

use super::{App, Pane};
use crate::pipeline::Command;
use crate::tui::msg::Effect;

impl App {
    pub(super) fn run_step4(&mut self, fast_downward: bool) -> Vec<Effect> {
        let Some(cur) = self.current() else {
            self.warn("no model to plan with");
            return Vec::new();
        };
        if cur.errors() > 0 {
            self.warn(format!(
                "the model has {} error(s); step 4 needs a consistent model",
                cur.errors()
            ));
            return Vec::new();
        }
        if fast_downward && !self.opts.fast_downward {
            self.warn("Fast Downward not found: set FAST_DOWNWARD=/path/to/fast-downward.py");
            return Vec::new();
        }
        if !self.session.engine_open() {
            self.warn("no session is open");
            return Vec::new();
        }
        self.focus = Pane::Step4;
        vec![Effect::RunStep4 { fast_downward }]
    }

    /// The cancel key: stops a running step 4 (the engine journals it as cancelled).
    pub(super) fn cancel_step4(&mut self) -> Vec<Effect> {
        if self.run.step4_running.is_none() || !self.session.engine_open() {
            self.warn("step 4 is not running");
            return Vec::new();
        }
        self.info("step 4 cancelled");
        vec![Effect::Command(Command::CancelStep4)]
    }

    pub(super) fn step_plan(&mut self) {
        let Some(summary) = self.step4_summary() else {
            return;
        };
        if summary.plan.is_empty() {
            return;
        }
        let n = summary.plan.len();
        if self.trace.is_none() {
            let text = summary.plan.join("\n");
            let trace = self
                .current()
                .zip(crate::plan::parse_plan(&text).ok())
                .map(|(c, p)| {
                    // Under the limits of a step 4 run (a plan's one step may add millions of
                    // atoms); a stopped simulation leaves the trace empty.
                    let limits = crate::plan::Limits::standard(std::time::Duration::from_secs(30));
                    crate::plan::validate_limited(&c.model, &p, &limits).trace
                });
            self.trace = trace;
        }
        self.plan_step = (self.plan_step + 1).min(n);
    }
}
