//! The commands a human sends the engine (the TUI): each is journaled when it changes the session,
//! or refused with a notice saying why — so the screen, a resume and the exported files all follow
//! from the journal.

use super::{Command, Decision, Engine, EngineError, Progress};
use crate::pipeline::event::{Actor, Event};
use crate::pipeline::outputs;
use crate::pipeline::state::Pending;

impl Engine {
    pub(super) fn command(&mut self, c: Command) -> Result<(), EngineError> {
        match c {
            Command::Decide(d) => self.decide(d, Actor::Human),
            Command::RollBack { to } => self.roll_back(to),
            Command::Edit(text) => self.edit(text),
            Command::Repair => {
                if self.state.pending.is_some() {
                    self.notice("decide the pending proposal first");
                    return Ok(());
                }
                if self.state.current.is_none() {
                    self.notice("no model to repair");
                    return Ok(());
                }
                let before = self.events;
                self.repair()?;
                if self.state.pending.is_none() && self.events > before {
                    self.notice("no deterministic repair applies");
                }
                Ok(())
            }
            Command::ApplyFix {
                fingerprint,
                code,
                path,
                fix,
            } => self.apply_fix(&fingerprint, code, path, &fix),
            Command::Plan(planner) => self.start_step4(planner),
            Command::CancelStep4 => {
                if self.stop_improving() {
                    return Ok(());
                }
                if !self.cancel_step4("cancelled by the user")? {
                    self.notice("no step 4 is running");
                }
                Ok(())
            }
            Command::Continue => {
                if self.state.finished.is_none() {
                    self.notice("the run is still going");
                    return Ok(());
                }
                let max_iterations = self.state.iterations + self.opts.config.max_iterations;
                self.record(Event::Continued {
                    max_iterations,
                    by: Actor::Human,
                })
            }
            Command::CancelCall => {
                self.notice("no LLM call is running");
                Ok(())
            }
            Command::SendFeedback { fingerprint, items } => self.send_feedback(fingerprint, items),
            Command::ChooseSuite(path) => self.choose_suite(path),
            Command::ChooseReference(files) => self.choose_reference(files),
            Command::ChooseAlignment {
                fingerprint,
                alignment,
            } => self.choose_alignment(fingerprint, alignment.map(|a| *a)),
            Command::Export { dir, overwrite } => {
                let files = outputs::files(&self.state);
                let shown = dir.display().to_string();
                let in_the_way = outputs::existing(&dir, &files);
                if !overwrite && !in_the_way.is_empty() {
                    let refused = Err(outputs::ExportError::Exists(in_the_way));
                    self.send(Progress::Exported(refused));
                    return Ok(());
                }
                let fingerprint = self.state.current.as_ref().map(|c| c.fingerprint.clone());
                self.record(Event::ExportStarted {
                    dir: shown.clone(),
                    files: outputs::fingerprints(&files),
                    fingerprint: fingerprint.clone(),
                })?;
                let result = outputs::write(&dir, &files, overwrite);
                if let Ok(written) = &result {
                    self.record(Event::Exported {
                        dir: shown.clone(),
                        files: written.clone(),
                        fingerprint,
                    })?;
                }
                self.send(Progress::Exported(result.map(|_| shown)));
                Ok(())
            }
        }
    }

    fn roll_back(&mut self, to: usize) -> Result<(), EngineError> {
        let readable = self
            .state
            .timeline
            .get(to)
            .is_some_and(|it| it.json.is_some());
        if !readable {
            self.notice(format!("iteration {to} has no readable model"));
            return Ok(());
        }
        // A roll back never decides a waiting proposal for the human (it used to reject it and
        // go on asking the LLM): the human decides it first.
        if let Some(p) = &self.state.pending {
            let what = match p {
                Pending::Model { current, .. } => format!("iteration {}", current.at),
                Pending::PlanText(_) => "the textual plan".to_string(),
            };
            self.notice(format!(
                "{what} waits for your review: accept or reject it first (v shows it), then roll back"
            ));
            return Ok(());
        }
        self.record(Event::RolledBack {
            to,
            by: Actor::Human,
        })
    }

    /// A finding's fix applied to a draft of the current model: the draft is read and checked like
    /// any edit and proposed for review (journaled with the fix's title as its edit), never
    /// accepted here. Refused, with a notice, when a proposal waits, when the fix was computed for
    /// another model, or when its patch does not apply.
    fn apply_fix(
        &mut self,
        fingerprint: &crate::digest::Fingerprint,
        code: crate::diagnostic::Code,
        path: String,
        fix: &crate::diagnostic::Fix,
    ) -> Result<(), EngineError> {
        if self.state.pending.is_some() {
            self.notice("decide the pending proposal first");
            return Ok(());
        }
        let Some(cur) = &self.state.current else {
            self.notice("no model to apply a fix to");
            return Ok(());
        };
        if cur.fingerprint != *fingerprint {
            self.notice("the model changed since that fix was shown: nothing applied");
            return Ok(());
        }
        let draft = serde_json::from_str::<serde_json::Value>(&cur.json)
            .map_err(|e| e.to_string())
            .and_then(|mut doc| {
                crate::patch::apply(&mut doc, &fix.patch).map_err(|e| e.to_string())?;
                serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())
            });
        let text = match draft {
            Ok(t) => t,
            Err(why) => {
                self.notice(format!("the fix \"{}\" does not apply: {why}", fix.title));
                return Ok(());
            }
        };
        let Some((json, diagnostics)) = self.read_edit(&text) else {
            return Ok(());
        };
        let iteration = self.state.iterations;
        self.record(Event::ModelProposed {
            iteration,
            origin: crate::pipeline::event::Origin::Edit,
            model: Some(json),
            raw: None,
            diagnostics,
            edits: vec![crate::check::Edit {
                code,
                path,
                description: fix.title.clone(),
            }],
        })
    }

    /// A human's edit of the current model: while a proposal waits it replaces the proposal;
    /// otherwise it is proposed and accepted at once (the human made it).
    fn edit(&mut self, text: String) -> Result<(), EngineError> {
        match &self.state.pending {
            Some(Pending::Model { .. }) => {
                return self.decide(Decision::Replace(text), Actor::Human)
            }
            Some(Pending::PlanText(_)) => {
                self.notice("decide the textual plan first");
                return Ok(());
            }
            None => {}
        }
        let Some((json, diagnostics)) = self.read_edit(&text) else {
            return Ok(());
        };
        let iteration = self.state.iterations;
        self.accept_edit(iteration, json, diagnostics, Actor::Human)
    }
}
