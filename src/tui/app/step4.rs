//! Step 4 from the TUI: asking the engine for it (one job at a time: the engine cancels a running
//! one), following its plans as it improves them, cancelling it (once it has a plan, the cancel
//! stops the improvement and keeps the best plan), and stepping through the current model's plan
//! (its states are asked of a worker off the UI thread and arrive as a message).

use super::{App, Pane};
use crate::pipeline::Command;
use crate::plan::Trace;
use crate::tui::msg::Effect;
use crate::tui::plan_trace::PlanTrace;
use crate::tui::step4_rows::Step4;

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
        if self.run.step4_running.is_none() && self.run.in_flight.is_some() {
            // Esc in this pane while the LLM, not a planner, works: the call is what runs.
            return self.cancel_call();
        }
        if self.run.step4_running.is_none() || !self.session.engine_open() {
            self.warn("step 4 is not running");
            return Vec::new();
        }
        if self.step4_plans.is_empty() {
            self.info("step 4 cancelled");
        } else {
            self.info("improvement stopped: the best plan so far is kept and analysed");
        }
        vec![Effect::Command(Command::CancelStep4)]
    }

    /// A plan the running step 4 found and validated (each cheaper one as it improves): kept for
    /// the pane while that job runs; one from a job that is no longer running is dropped.
    pub(super) fn on_step4_plan(&mut self, job: u64, plan: crate::plan::ImprovedPlan) {
        if self.run.step4_running.as_ref().map(|r| r.job) == Some(job) {
            self.step4_plans.push(plan);
        }
    }

    /// `→`: the next plan step. The first step asks for the plan's states (the answer selects
    /// the step again, so it and its state are followed into view when they are known).
    pub(super) fn step_plan(&mut self) -> Vec<Effect> {
        let Some(summary) = self.step4_summary().filter(|s| !s.plan.is_empty()) else {
            self.follow_plan_step();
            return Vec::new();
        };
        let n = summary.plan.len();
        let mut fx = Vec::new();
        if self.trace == PlanTrace::NotAsked {
            if let Some(c) = self.current() {
                let (model, plan) = (Box::new(c.model.clone()), summary.plan.clone());
                self.trace_requests += 1;
                let id = self.trace_requests;
                self.trace = PlanTrace::Asked(id);
                fx.push(Effect::TracePlan { id, model, plan });
            }
        }
        self.plan_step = (self.plan_step + 1).min(n);
        if !matches!(self.trace, PlanTrace::Asked(_)) {
            self.follow_plan_step();
        }
        fx
    }

    /// The states of the plan asked for: kept when they answer the latest request (a new plan or
    /// model since then makes them stale), and the selected step followed into view.
    pub(super) fn on_plan_traced(&mut self, id: u64, trace: Option<Box<Trace>>) {
        if self.trace != PlanTrace::Asked(id) {
            return;
        }
        self.trace = trace.map_or(PlanTrace::NotAsked, PlanTrace::Ready);
        self.follow_plan_step();
    }

    /// What the step-4 pane's rows are made of.
    pub fn step4_pane(&self) -> Step4<'_> {
        let summary = self.step4_summary();
        Step4 {
            summary,
            model: self.current().map(|c| &c.model),
            trace: &self.trace,
            plan_step: self.plan_step,
        }
    }

    /// The plan's states, once they are known.
    pub fn trace(&self) -> Option<&Trace> {
        match &self.trace {
            PlanTrace::Ready(t) => Some(t),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::msg::Msg;

    #[test]
    fn only_the_answer_to_the_latest_trace_request_is_kept() {
        let mut a = App::new(Default::default(), Default::default());
        let trace = || Some(Box::new(Trace::default()));
        a.trace = PlanTrace::Asked(2);
        assert!(a
            .update(Msg::PlanTraced {
                id: 1,
                trace: trace()
            })
            .is_empty());
        assert_eq!(a.trace, PlanTrace::Asked(2), "a stale answer is dropped");
        a.update(Msg::PlanTraced {
            id: 2,
            trace: trace(),
        });
        assert_eq!(a.trace(), Some(&Trace::default()));
        // A plan that does not parse has no states: the next step asks again.
        a.trace = PlanTrace::Asked(3);
        a.update(Msg::PlanTraced { id: 3, trace: None });
        assert_eq!(a.trace, PlanTrace::NotAsked);
        // An answer nobody waits for any more (a new plan came) changes nothing.
        a.update(Msg::PlanTraced {
            id: 3,
            trace: trace(),
        });
        assert_eq!(a.trace, PlanTrace::NotAsked);
    }
}
