//! Step 4 from the TUI: starting a planner job (one at a time: a new one cancels the previous),
//! cancelling it, taking its result (a stale or cancelled job's result is dropped), and stepping
//! through the plan.

use super::{App, Pane};
use crate::pipeline::PlanSummary;
use crate::tui::msg::Effect;

impl App {
    pub(super) fn run_step4(&mut self, fast_downward: bool) -> Vec<Effect> {
        let Some(cur) = self.current() else {
            self.notice = Some("no model to plan with".into());
            return Vec::new();
        };
        if cur.errors() > 0 {
            self.notice = Some(format!(
                "the model has {} error(s); step 4 needs a consistent model",
                cur.errors()
            ));
            return Vec::new();
        }
        if fast_downward && !self.opts.fast_downward {
            self.notice =
                Some("Fast Downward not found: set FAST_DOWNWARD=/path/to/fast-downward.py".into());
            return Vec::new();
        }
        let json = cur.json.clone();
        // One step-4 job at a time: the previous one is cancelled, its result will be dropped.
        let mut fx = self.cancel_step4_job();
        self.step4_job += 1;
        self.step4_running = true;
        self.focus = Pane::Step4;
        fx.push(Effect::RunStep4 {
            job: self.step4_job,
            json,
            fast_downward,
        });
        fx
    }

    /// The cancel key: stops a running step 4 and says so.
    pub(super) fn cancel_step4(&mut self) -> Vec<Effect> {
        let fx = self.cancel_step4_job();
        self.notice = Some(if fx.is_empty() {
            "step 4 is not running".into()
        } else {
            "step 4 cancelled".into()
        });
        fx
    }

    /// Cancels the running step-4 job, if any: the effect that stops it (none when nothing runs).
    pub(super) fn cancel_step4_job(&mut self) -> Vec<Effect> {
        if !self.step4_running {
            return Vec::new();
        }
        self.step4_running = false;
        vec![Effect::CancelStep4 {
            job: self.step4_job,
        }]
    }

    /// A step-4 job finished: shown if it is the latest and still wanted, dropped otherwise.
    pub(super) fn on_step4_finished(&mut self, job: u64, summary: PlanSummary) {
        if job != self.step4_job || !self.step4_running {
            return;
        }
        self.step4_running = false;
        self.notice = Some(format!(
            "step 4: {} — {}",
            summary.status, summary.verdict_text
        ));
        self.step4 = Some(summary);
        self.trace = None;
        self.plan_step = 0;
        self.scroll[Pane::Step4.index()] = 0;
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
                .map(|(c, p)| crate::plan::validate(&c.model, &p).trace);
            self.trace = trace;
        }
        self.plan_step = (self.plan_step + 1).min(n);
    }
}
