//! The behaviour commands of a human (the TUI's behaviour stage): failing behaviour chosen as
//! feedback for the next correction, and the run's suite and reference chosen or cleared. Each is
//! journaled once it can be done, or refused with why; a new suite or reference runs step 4's
//! behaviour part again on the current model.

use super::{Command, Engine, EngineError, Progress};
use crate::digest::Fingerprint;
use crate::pipeline::behaviour_feedback::{describe, refusal, ChosenItem};
use crate::pipeline::event::{Actor, Event};
use std::path::{Path, PathBuf};

impl Engine {
    /// A behaviour command that came while an LLM call runs: refused at once, saying why.
    pub(super) fn refuse_during_call(&self, c: &Command) {
        let busy = "an LLM call is running";
        match c {
            Command::SendFeedback { .. } => self.notice(format!(
                "{busy}: send feedback once it has answered (Esc cancels it); nothing sent"
            )),
            Command::ChooseAlignment { .. } => self.send(Progress::BehaviourChosen(Err(format!(
                "{busy}: confirm the alignment once it has answered (Esc cancels it)"
            )))),
            _ => self.send(Progress::BehaviourChosen(Err(format!(
                "{busy}: choose the suite or the reference once it has answered (Esc cancels it)"
            )))),
        }
    }

    /// The chosen items journaled as the next behaviour round, once they are failing behaviour
    /// of the current model's step-4 result and nothing else waits.
    pub(super) fn send_feedback(
        &mut self,
        fingerprint: Fingerprint,
        items: Vec<ChosenItem>,
    ) -> Result<(), EngineError> {
        if self.state.in_flight.is_some() {
            self.refuse_during_call(&Command::SendFeedback { fingerprint, items });
            return Ok(());
        }
        if self.state.pending.is_some() {
            self.notice("a proposal waits for your review: decide it first, then send feedback");
            return Ok(());
        }
        let Some(cur) = &self.state.current else {
            self.notice("no model to send feedback about");
            return Ok(());
        };
        if cur.fingerprint != fingerprint {
            self.notice(format!(
                "that verdict is for model {}, and the current model is iteration {} · {}: nothing sent",
                fingerprint.short(),
                cur.at,
                cur.fingerprint.short()
            ));
            return Ok(());
        }
        if self.job_runs_for_current() {
            self.notice("step 4 runs on this model again: send feedback once it finished");
            return Ok(());
        }
        let Some(plan) = self.state.plan_for_current() else {
            self.notice("no behaviour result on the current model: step 4 (p) checks it first");
            return Ok(());
        };
        if let Some(why) = refusal(plan, &items) {
            self.notice(format!("{why}; nothing sent"));
            return Ok(());
        }
        let what: Vec<String> = items.iter().map(|i| describe(plan, i)).collect();
        self.send(Progress::Working {
            what: format!("sending {} as feedback", what.join(", ")),
        });
        self.record(Event::FeedbackChosen {
            fingerprint,
            items,
            by: Actor::Human,
        })
    }

    /// The run's suite, once the manifest reads (with its cases' files, on the current model).
    pub(super) fn choose_suite(&mut self, path: Option<PathBuf>) -> Result<(), EngineError> {
        if self.state.in_flight.is_some() {
            self.refuse_during_call(&Command::ChooseSuite(path));
            return Ok(());
        }
        let tests = match path.as_deref().map(|p| self.readable_suite(p)).transpose() {
            Ok(t) => t,
            Err(why) => {
                self.send(Progress::BehaviourChosen(Err(why)));
                return Ok(());
            }
        };
        let shown = tests.as_ref().map(|p| p.display().to_string());
        self.record(Event::SuiteChosen {
            tests: shown.clone(),
            by: Actor::Human,
        })?;
        self.opts.config.tests = tests;
        let what = match shown {
            Some(s) => format!("the suite is {s}"),
            None => "no suite any more".to_string(),
        };
        self.behaviour_changed(what)
    }

    /// The run's reference, once its domain (and problem) read and import.
    pub(super) fn choose_reference(&mut self, files: Vec<PathBuf>) -> Result<(), EngineError> {
        if self.state.in_flight.is_some() {
            self.refuse_during_call(&Command::ChooseReference(files));
            return Ok(());
        }
        let files = match readable_reference(&files) {
            Ok(f) => f,
            Err(why) => {
                self.send(Progress::BehaviourChosen(Err(why)));
                return Ok(());
            }
        };
        let shown: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
        self.record(Event::ReferenceChosen {
            reference: shown.clone(),
            by: Actor::Human,
        })?;
        self.opts.config.reference = files;
        let what = if shown.is_empty() {
            "no reference any more".to_string()
        } else {
            format!("the reference is {}", shown.join(" "))
        };
        self.behaviour_changed(what)
    }

    /// The alignment a human gave (`None`: none any more), once it is for the current model and
    /// its names read against the model and the run's reference.
    pub(super) fn choose_alignment(
        &mut self,
        fingerprint: Fingerprint,
        alignment: Option<crate::behaviour::Alignment>,
    ) -> Result<(), EngineError> {
        if self.state.in_flight.is_some() {
            self.refuse_during_call(&Command::ChooseAlignment {
                fingerprint,
                alignment: alignment.map(Box::new),
            });
            return Ok(());
        }
        let refuse = |e: &Self, why: String| {
            e.send(Progress::BehaviourChosen(Err(why)));
            Ok(())
        };
        let Some(cur) = &self.state.current else {
            return refuse(self, "no model to align with the reference".into());
        };
        if cur.fingerprint != fingerprint {
            let why = format!(
                "that alignment was made for model {}, and the current model is iteration {} · {}: \
                 nothing changed (g opens the editor on it)",
                fingerprint.short(),
                cur.at,
                cur.fingerprint.short()
            );
            return refuse(self, why);
        }
        let Some(domain) = self.opts.config.reference.first() else {
            return refuse(
                self,
                "the run has no reference to align with: d chooses one".into(),
            );
        };
        let alignment = match alignment {
            Some(a) => {
                let problem = self.opts.config.reference.get(1).map(PathBuf::as_path);
                let reference =
                    match crate::pipeline::behaviour_check::read_reference(domain, problem) {
                        Ok(r) => r,
                        Err(why) => return refuse(self, why),
                    };
                match crate::pipeline::given_alignment::check(&a, &cur.model, &reference) {
                    Ok(a) => Some(a),
                    Err(why) => return refuse(self, format!("the alignment: {why}")),
                }
            }
            None => None,
        };
        let what = match &alignment {
            Some(a) => {
                let n = a.types.len() + a.predicates.len() + a.actions.len() + a.objects.len();
                let s = if n == 1 { "" } else { "s" };
                format!("the alignment you gave ({n} name{s}) is used")
            }
            None => "no alignment of yours any more (--align and the proposal)".to_string(),
        };
        self.record(Event::AlignmentChosen {
            fingerprint,
            alignment,
            by: Actor::Human,
        })?;
        self.behaviour_changed(what)
    }

    /// `path` made absolute once it reads as a suite: every case resolved on the current model
    /// (only the manifest without one).
    fn readable_suite(&self, path: &Path) -> Result<PathBuf, String> {
        let abs = std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let read = match &self.state.current {
            Some(c) => {
                let under = crate::behaviour::UnderTest::Model(Box::new(c.model.clone()));
                crate::behaviour::read_suite(&abs, Some(&under)).map(|_| ())
            }
            None => crate::behaviour::check_manifest(&abs).map(|_| ()),
        };
        read.map_err(|e| crate::text::sanitize_line(&e.to_string()).into_owned())?;
        Ok(abs)
    }

    /// Step 4's behaviour part runs again on the current model with the run's new suite and
    /// reference: on its finished step-4 result (the plan kept), as a restart of the step 4 that
    /// runs on it, or as its first step 4; a model with errors gets them with its step 4 once it
    /// has none. Answers the dialog with `what`.
    fn behaviour_changed(&mut self, what: String) -> Result<(), EngineError> {
        let consistent = self.state.current.as_ref().is_some_and(|c| c.errors() == 0);
        let base = self
            .state
            .plan_for_current()
            .filter(|p| !p.interrupted && p.status != crate::plan::Status::Cancelled)
            .cloned();
        let then = if self.job_runs_for_current() {
            let planner = self.job.as_ref().map(|j| j.runs.clone());
            self.start_step4(planner.unwrap_or_else(|| self.opts.planner.clone()))?;
            "step 4 starts again on the current model"
        } else if let Some(base) = base.filter(|_| consistent) {
            self.rerun_behaviour(base)?;
            "the behaviour checks run again on the current model"
        } else if consistent {
            self.start_step4(self.opts.planner.clone())?;
            "step 4 runs on the current model with them"
        } else if self.state.current.is_some() {
            "they run with step 4 once the model has no errors"
        } else {
            "they run with step 4 once there is a model"
        };
        self.send(Progress::BehaviourChosen(Ok(format!("{what}; {then}"))));
        Ok(())
    }
}

/// The reference's files made absolute once they read and import as a domain (and problem):
/// none (no reference), or one or two.
fn readable_reference(files: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    if files.len() > 2 {
        return Err(format!(
            "{} files: a reference is a domain and, if you like, its problem",
            files.len()
        ));
    }
    let abs = files
        .iter()
        .map(|p| std::path::absolute(p).map_err(|e| format!("{}: {e}", p.display())))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(domain) = abs.first() {
        crate::pipeline::behaviour_check::read_reference(domain, abs.get(1).map(PathBuf::as_path))?;
    }
    Ok(abs)
}
