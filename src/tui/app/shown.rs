//! What the views show: the model and diagnostics of the viewed iteration, the current model, the
//! filtered diagnostics, the step-4 summary and the textual plan. Read-only.

use super::{App, Filter};
use crate::diagnostic::{Diagnostic, Severity};
use crate::pipeline::state::Current;
use crate::pipeline::{Pending, PlanSummary, Step};

impl App {
    // ---------- what the views show ----------

    /// The model shown: the viewed iteration, else the run's current model, else the last
    /// proposal (an unreadable one shows its raw text).
    pub fn shown_json(&self) -> Option<&str> {
        if let Some(i) = self.view_iter {
            return self
                .run
                .timeline
                .get(i)
                .and_then(|it| it.json.as_deref().or(it.raw.as_deref()));
        }
        if let Some(c) = &self.run.current {
            return Some(&c.json);
        }
        self.run
            .timeline
            .last()
            .and_then(|it| it.json.as_deref().or(it.raw.as_deref()))
    }

    pub fn shown_diagnostics(&self) -> &[Diagnostic] {
        if let Some(i) = self.view_iter {
            return self
                .run
                .timeline
                .get(i)
                .map(|it| it.diagnostics.as_slice())
                .unwrap_or(&[]);
        }
        if let Some(c) = &self.run.current {
            return &c.diagnostics;
        }
        self.run
            .timeline
            .last()
            .map(|it| it.diagnostics.as_slice())
            .unwrap_or(&[])
    }

    /// The current (latest accepted) model, for planning, editing and export.
    pub fn current(&self) -> Option<&Current> {
        self.run.current.as_ref()
    }

    /// The diagnostics the pane lists, grouped by Table I kind (stable within a kind), as shown:
    /// the kinds with an error first, so an error is on screen before any warning.
    /// Step 4's findings on the current model, listed after the checker's: empty while another
    /// iteration is viewed (a verdict is never shown beside another model).
    pub fn shown_step4_findings(&self) -> &[Diagnostic] {
        match self.step4_summary() {
            Some(_) => &self.step4_findings,
            None => &[],
        }
    }

    pub fn filtered_diagnostics(&self) -> Vec<&Diagnostic> {
        let mut v: Vec<&Diagnostic> = self
            .shown_diagnostics()
            .iter()
            .chain(self.shown_step4_findings())
            .filter(|d| match self.filter {
                Filter::All => true,
                Filter::Errors => d.severity == Severity::Error,
                Filter::Warnings => d.severity != Severity::Error,
            })
            .collect();
        let with_error: std::collections::HashSet<&str> = v
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.kind())
            .collect();
        v.sort_by_key(|d| (!with_error.contains(d.kind()), d.kind()));
        v
    }

    /// The step-4 result of the current model — never one computed for another model (then
    /// [`RunState::step4_staleness`](crate::pipeline::RunState::step4_staleness) says why), and
    /// not while an older iteration is viewed: a verdict is never shown beside another model.
    pub fn step4_summary(&self) -> Option<&PlanSummary> {
        if self.viewing_other_iteration().is_some() {
            return None;
        }
        self.run.plan_for_current()
    }

    /// The iteration viewed with `[`/`]` when it is not the current model (`None` otherwise).
    pub fn viewing_other_iteration(&self) -> Option<usize> {
        self.view_iter
            .filter(|&i| self.run.current.as_ref().map(|c| c.at) != Some(i))
    }

    pub fn plan_text(&self) -> String {
        if let Some(t) = &self.run.plan_text {
            return t.clone();
        }
        if let Some(Pending::PlanText(t)) = &self.run.pending {
            return t.clone();
        }
        if self.stream_step == Some(Step::Plan) {
            return self.stream.clone();
        }
        String::new()
    }
}
