//! The behaviour stage from the app's side: which case or witness is selected, keeping it in view,
//! stepping through its plan (both sides' states are asked of a worker off the UI thread and
//! arrive as a message), and what the stage's rows are made of (the current model's step-4 result
//! only: a verdict is never shown beside another model's).

use super::{App, Pane};
use crate::behaviour::stepping::SideBySide;
use crate::pipeline::behaviour_steps::StageRequest;
use crate::tui::behaviour_rows::{self, Stage};
use crate::tui::msg::Effect;
pub use crate::tui::stage_state::{Entry, StageTrace, Stepping};

/// The stage's selection and stepping.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageState {
    /// The selected entry (cases, then witnesses), clamped to what there is.
    pub sel: usize,
    pub stepping: Option<Stepping>,
    /// State requests made so far (the id of the latest).
    requests: u64,
    /// The entries marked for `f` (Space), in the order marked; cleared with each new result.
    pub marked: Vec<Entry>,
    /// Alignment-editor reads asked so far (the id of the latest), and the one the editor waits
    /// to open with.
    pub(super) align_requests: u64,
    pub(super) align_asked: Option<u64>,
}

impl App {
    /// What the behaviour stage's rows are made of: the stepping only when it is of the selected
    /// entry of this very result.
    pub fn stage(&self) -> Stage<'_> {
        let summary = self.step4_summary();
        let selected = summary.and_then(|s| self.selected_entry(s));
        let stepping = self.stage.stepping.as_ref().filter(|st| {
            Some(st.entry) == selected && summary.map(|s| &s.fingerprint) == Some(&st.fingerprint)
        });
        Stage {
            summary,
            sel: self.stage.sel,
            stepping,
            marked: &self.stage.marked,
        }
    }

    pub(super) fn selected_entry(&self, s: &crate::pipeline::PlanSummary) -> Option<Entry> {
        let list = behaviour_rows::entries(s);
        list.get(self.stage.sel.min(list.len().saturating_sub(1)))
            .copied()
    }

    /// What the stage says when it has no result to show.
    pub fn stage_placeholder(&self) -> String {
        let has = self.run.tests.is_some() || !self.run.reference.is_empty();
        let (why, _) = crate::tui::step4_rows::placeholder(
            &self.run,
            self.viewing_other_iteration(),
            self.step4_elapsed(),
        );
        behaviour_rows::placeholder(has, &why)
    }

    /// ↑ ↓ in the stage: the previous or next case or witness, kept in view (stepping stops).
    pub(super) fn select_stage_entry(&mut self, delta: i32) {
        let n = self
            .step4_summary()
            .map_or(0, |s| behaviour_rows::entries(s).len());
        let sel = self.stage.sel.min(n.saturating_sub(1)) as i64 + delta as i64;
        let sel = sel.clamp(0, n.saturating_sub(1) as i64) as usize;
        if sel != self.stage.sel {
            self.stage.stepping = None;
        }
        self.stage.sel = sel;
        self.follow_stage_entry();
    }

    /// `←` `→` in the stage: the previous or next state of the selected entry's plan. The first
    /// `→` asks for both sides' states (the answer shows step 1).
    pub(super) fn step_stage(&mut self, delta: i64) -> Vec<Effect> {
        if self.stage().stepping.is_none() {
            if delta < 0 {
                return Vec::new();
            }
            return self.start_stepping();
        }
        if let Some(st) = &mut self.stage.stepping {
            let n = match &st.states {
                StageTrace::Ready(s) => s.len(),
                _ => 0,
            };
            st.step = (st.step as i64 + delta).clamp(0, n as i64) as usize;
        }
        self.follow_stage_entry();
        Vec::new()
    }

    /// `Esc` in the stage: back to the list; with nothing stepped through, it cancels the running
    /// LLM call as everywhere.
    pub(super) fn stop_stepping(&mut self) -> Vec<Effect> {
        if self.stage.stepping.take().is_none() {
            return self.cancel_call();
        }
        self.follow_stage_entry();
        Vec::new()
    }

    fn start_stepping(&mut self) -> Vec<Effect> {
        let (Some(s), Some(cur)) = (self.step4_summary(), self.current()) else {
            self.warn("no behaviour result on this model to step through");
            return Vec::new();
        };
        let Some(entry) = self.selected_entry(s) else {
            self.warn(
                "nothing to step through: the suite and the reference found no case or witness",
            );
            return Vec::new();
        };
        let request = match entry {
            Entry::Case(i) => {
                let b = s.behaviour.as_ref();
                let Some((b, c)) = b.and_then(|b| Some((b, b.cases.get(i)?))) else {
                    return Vec::new();
                };
                if c.evidence.plan.is_none() && c.evidence.plan_file.is_none() {
                    self.warn(format!(
                        "{}: this case has no plan to step through",
                        c.label
                    ));
                    return Vec::new();
                }
                StageRequest::Case {
                    suite: b.suite.clone(),
                    index: i,
                    plan: c.evidence.plan.clone(),
                }
            }
            Entry::Witness(i) => {
                let Some(r) = s.reference.as_ref() else {
                    return Vec::new();
                };
                let Some(w) = r.witnesses.get(i) else {
                    return Vec::new();
                };
                StageRequest::Witness {
                    domain: r.domain.clone(),
                    problem: r.problem.clone(),
                    alignment: r.alignment.clone(),
                    plan: w.candidate_plan.clone(),
                }
            }
            Entry::Change(i) => {
                let Some(p) = s.previous.as_ref() else {
                    return Vec::new();
                };
                let Some(w) = p.check.witnesses.get(i) else {
                    return Vec::new();
                };
                // The earlier model as the timeline holds it (the fingerprint says it is the one).
                let it = self.run.timeline.get(p.at);
                let earlier = it
                    .and_then(|it| it.json.as_deref())
                    .filter(|j| crate::digest::Fingerprint::of(j) == p.fingerprint)
                    .and_then(|j| crate::model::read_model(j).model);
                let Some(earlier) = earlier else {
                    self.warn(format!(
                        "iteration {} is not in this session any more",
                        p.at
                    ));
                    return Vec::new();
                };
                StageRequest::Against {
                    earlier: Box::new(earlier),
                    alignment: p.check.alignment.clone(),
                    plan: w.candidate_plan.clone(),
                }
            }
        };
        let (model, fingerprint) = (Box::new(cur.model.clone()), s.fingerprint.clone());
        self.stage.requests += 1;
        let id = self.stage.requests;
        self.stage.stepping = Some(Stepping {
            entry,
            fingerprint,
            step: 1,
            states: StageTrace::Asked(id),
        });
        self.follow_stage_entry();
        vec![Effect::TraceStage {
            id,
            model,
            request: Box::new(request),
        }]
    }

    /// The states asked for: kept when they answer the latest request, the step clamped to them.
    pub(super) fn on_stage_traced(&mut self, id: u64, states: Result<Box<SideBySide>, String>) {
        let Some(st) = &mut self.stage.stepping else {
            return;
        };
        if st.states != StageTrace::Asked(id) {
            return;
        }
        st.states = match states {
            Ok(s) => {
                st.step = st.step.min(s.len());
                StageTrace::Ready(s)
            }
            Err(e) => StageTrace::Failed(e),
        };
        self.follow_stage_entry();
    }

    /// Keeps the selected entry on screen (the view derives the same offset when it draws).
    pub(super) fn follow_stage_entry(&mut self) {
        let (w, h) = self.pane_inner(Pane::Behaviour);
        if h == 0 {
            return;
        }
        let i = Pane::Behaviour.index();
        self.scroll[i] = behaviour_rows::offset(&self.stage(), self.scroll[i], w, h);
    }
}
