//! Key dispatch: which keymap contexts apply, which overlay a key goes to, the quit question, and
//! what each action of the start and main screens does (handing off to the file that owns it).

use super::{App, Filter, InputPurpose, Overlay, Pane, Screen};
use crate::pipeline::scenario::SCENARIOS;
use crate::pipeline::Command;
use crate::tui::editor::EditTarget;
use crate::tui::geometry::PANES;
use crate::tui::keymap::{lookup, Action, Context};
use crate::tui::list_rows;
use crate::tui::msg::Effect;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// What a session's key says on the start screen.
const NO_SESSION_YET: &str = "no session yet: choose a scenario (↑ ↓, Enter) or type a goal (g); \
     this key works once a session is open";

impl App {
    fn contexts(&self) -> Vec<Context> {
        let mut c = Vec::new();
        match self.screen {
            Screen::Start => c.push(Context::Start),
            Screen::Main => {
                match self.focus {
                    Pane::Diagnostics => c.push(Context::Diagnostics),
                    Pane::Step4 => c.push(Context::Step4),
                    Pane::Behaviour => c.push(Context::Behaviour),
                    _ => {}
                }
                c.push(Context::Global);
            }
        }
        if self.screen == Screen::Start {
            c.push(Context::Global);
        }
        c
    }

    pub(super) fn on_key(&mut self, k: KeyEvent) -> Vec<Effect> {
        // A key clears the message line (the history keeps it).
        self.notice = None;
        let ctrl_c = k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL);
        // Ctrl-C leaves any dialog (but the editor, whose text would be lost) for the quit question.
        if ctrl_c
            && matches!(
                self.overlay,
                Some(
                    Overlay::Review { .. }
                        | Overlay::Export { .. }
                        | Overlay::Input { .. }
                        | Overlay::Choose(_)
                        | Overlay::Align(_)
                )
            )
        {
            self.overlay = None;
            return self.ask_quit();
        }
        match self.overlay.take() {
            Some(Overlay::Editor(ed)) => return self.on_editor_key(ed, k),
            Some(Overlay::Input { purpose, text }) => return self.on_input_key(purpose, text, k),
            Some(Overlay::Choose(d)) => return self.on_choose_key(d, k),
            Some(Overlay::Align(ed)) => return self.on_align_key(ed, k),
            Some(Overlay::Review { scroll, right }) => return self.on_review_key(scroll, right, k),
            Some(Overlay::Export {
                dir,
                exists,
                scroll,
            }) => return self.on_export_key(dir, exists, scroll, k),
            Some(Overlay::ConfirmRollBack { to, removes }) => {
                // y rolls back (the files named go); anything else keeps everything.
                return match k.code {
                    KeyCode::Char('y') => self.confirmed_roll_back(to),
                    _ if ctrl_c => self.ask_quit(),
                    KeyCode::Char('n') | KeyCode::Esc => {
                        self.info("not rolled back: nothing changed");
                        Vec::new()
                    }
                    _ => {
                        self.overlay = Some(Overlay::ConfirmRollBack { to, removes });
                        Vec::new()
                    }
                };
            }
            Some(Overlay::ConfirmQuit) => {
                // y, q or a second Ctrl-C quit; n or Esc stay; other keys keep the question.
                return match k.code {
                    KeyCode::Char('y') | KeyCode::Char('q') => self.quit_now(),
                    _ if ctrl_c => self.quit_now(),
                    KeyCode::Char('n') | KeyCode::Esc => Vec::new(),
                    _ => {
                        self.overlay = Some(Overlay::ConfirmQuit);
                        Vec::new()
                    }
                };
            }
            Some(Overlay::Help { scroll }) => {
                let max = list_rows::help_max_scroll(self.size);
                return match self.list_key(scroll, max, &k) {
                    Ok(scroll) => {
                        self.overlay = Some(Overlay::Help { scroll });
                        Vec::new()
                    }
                    Err(fx) => self.closed_list(fx),
                };
            }
            Some(Overlay::Messages { scroll }) => {
                let max = list_rows::messages_max_scroll(&self.messages, self.size);
                return match self.list_key(scroll, max, &k) {
                    Ok(scroll) => {
                        self.overlay = Some(Overlay::Messages { scroll });
                        Vec::new()
                    }
                    Err(fx) => self.closed_list(fx),
                };
            }
            None => {}
        }
        let Some(action) = lookup(&self.contexts(), &k) else {
            self.say_where_a_key_works(&k);
            return Vec::new();
        };
        self.on_action(action)
    }

    /// A key with no action here says where it has one, rather than nothing: a pane's key in
    /// another pane or on the start screen, a review's key while the proposal waits behind the
    /// screen (Esc: decide later).
    fn say_where_a_key_works(&mut self, k: &KeyEvent) {
        let pane = [
            (Context::Diagnostics, "the diagnostics pane (3 focuses it)"),
            (Context::Step4, "the step-4 pane (4 focuses it)"),
            (Context::Behaviour, "the behaviour stage (5 shows it)"),
        ]
        .into_iter()
        .find(|(c, _)| lookup(&[*c], k).is_some());
        if self.screen == Screen::Start && pane.is_some() {
            self.warn(NO_SESSION_YET);
        } else if self.run.pending.is_some() && lookup(&[Context::Review], k).is_some() {
            self.warn("a proposal waits for your review: v shows it, then decide");
        } else if let Some((_, name)) = pane {
            self.warn(format!("that key works in {name}"));
        }
    }

    /// A key in a scrolling list overlay (help, messages): the new scroll, clamped to `max`, or
    /// the effects of a key that closes it (`Ctrl-C` asks to quit; `?`, `M`, `q`, `Esc` close).
    fn list_key(&mut self, scroll: u16, max: u16, k: &KeyEvent) -> Result<u16, Vec<Effect>> {
        let page = (self.size.1 / 3).max(3) as i32;
        let delta = match lookup(&[Context::Global], k) {
            Some(Action::Down) => 1,
            Some(Action::Up) => -1,
            Some(Action::PageDown) => page,
            Some(Action::PageUp) => -page,
            Some(Action::Top) => -100_000,
            Some(Action::Bottom) => 100_000,
            Some(Action::Quit) if k.modifiers.contains(KeyModifiers::CONTROL) => {
                return Err(self.ask_quit())
            }
            Some(Action::Help | Action::Messages | Action::Quit) => return Err(Vec::new()),
            _ if k.code == KeyCode::Esc => return Err(Vec::new()),
            _ => 0,
        };
        Ok((scroll.min(max) as i32 + delta).clamp(0, max as i32) as u16)
    }

    /// The help or the messages closed: what they were opened over comes back (unless closing
    /// them opened something else, the quit question).
    fn closed_list(&mut self, fx: Vec<Effect>) -> Vec<Effect> {
        let under = self.overlay_under.take();
        if self.overlay.is_none() {
            self.overlay = under.map(|o| *o);
        }
        fx
    }

    /// Opens the help or the messages over what is shown, keeping it to come back to.
    pub(super) fn open_list(&mut self, list: Overlay) {
        if let Some(o) = self.overlay.take() {
            if !matches!(o, Overlay::Help { .. } | Overlay::Messages { .. }) {
                self.overlay_under = Some(Box::new(o));
            }
        }
        self.overlay = Some(list);
    }

    fn ask_quit(&mut self) -> Vec<Effect> {
        if self.session.running() {
            self.overlay = Some(Overlay::ConfirmQuit);
            Vec::new()
        } else {
            self.quit_now()
        }
    }

    /// Quits: the engine is stopped (a running step 4 with it), so nothing waits for a planner.
    fn quit_now(&mut self) -> Vec<Effect> {
        self.quit = true;
        vec![Effect::CancelRun, Effect::Quit]
    }

    pub fn on_action(&mut self, action: Action) -> Vec<Effect> {
        match (self.screen, action) {
            (_, Action::Quit) => return self.ask_quit(),
            (_, Action::Help) => {
                // Opened at the keys of what it is opened over (a review's, say).
                let scroll = match &self.overlay {
                    Some(Overlay::Review { .. }) => {
                        list_rows::help_scroll_to(self.size, crate::tui::keymap::Context::Review)
                    }
                    _ => 0,
                };
                self.open_list(Overlay::Help { scroll })
            }
            (_, Action::Messages) => {
                // Opened at the newest message.
                let scroll = list_rows::messages_max_scroll(&self.messages, self.size);
                self.open_list(Overlay::Messages { scroll })
            }
            (_, Action::Retry) => return self.retry(),
            (_, Action::Suspend) => return vec![Effect::Suspend],
            (_, Action::ToggleMouse) => {
                self.opts.mouse = !self.opts.mouse;
                self.info(if self.opts.mouse {
                    "mouse on".to_string()
                } else {
                    "mouse off: the terminal can select text".to_string()
                });
                return vec![Effect::SetMouse(self.opts.mouse)];
            }
            (Screen::Start, Action::Up) => self.start_sel = self.start_sel.saturating_sub(1),
            (Screen::Start, Action::Down) => {
                self.start_sel = (self.start_sel + 1).min(SCENARIOS.len() + self.opts.recent.len())
            }
            (Screen::Start, Action::TypeGoal) => {
                self.overlay = Some(Overlay::Input {
                    purpose: InputPurpose::Goal,
                    text: String::new(),
                })
            }
            (Screen::Start, Action::Select) => {
                if let Some(r) = self.start_sel.checked_sub(SCENARIOS.len() + 1) {
                    if let Some(s) = self.opts.recent.get(r) {
                        let dir = s.dir.clone();
                        return self.resume(dir);
                    }
                }
                if self.start_sel >= SCENARIOS.len() {
                    self.overlay = Some(Overlay::Input {
                        purpose: InputPurpose::Goal,
                        text: String::new(),
                    });
                    return Vec::new();
                }
                let s = &SCENARIOS[self.start_sel];
                return self.start_run(s.goal.to_string(), Some(s.name.to_string()));
            }
            (Screen::Start, a) => {
                // The help lists these keys everywhere: on the start screen they say why they wait.
                let moves = matches!(
                    a,
                    Action::PageUp
                        | Action::PageDown
                        | Action::Top
                        | Action::Bottom
                        | Action::FocusNext
                        | Action::FocusPrev
                        | Action::FocusPane(_)
                        | Action::Zoom
                        | Action::Close
                        | Action::CancelCall
                );
                if !moves {
                    self.warn(NO_SESSION_YET);
                }
            }
            (Screen::Main, a) => return self.on_main_action(a),
        }
        Vec::new()
    }

    pub(super) fn on_main_action(&mut self, a: Action) -> Vec<Effect> {
        let page = (self.size.1 / 3).max(3) as i32;
        match a {
            Action::FocusNext => self.focus = Pane::ALL[(self.focus.index() + 1) % PANES],
            Action::FocusPrev => self.focus = Pane::ALL[(self.focus.index() + PANES - 1) % PANES],
            Action::FocusPane(i) => self.focus = Pane::ALL[(i as usize).min(PANES - 1)],
            Action::Zoom => {
                self.zoom = !self.zoom;
                self.follow_plan_step();
            }
            Action::Up => self.scroll_focus(-1),
            Action::Down => self.scroll_focus(1),
            Action::PageUp => self.scroll_focus(-page),
            Action::PageDown => self.scroll_focus(page),
            Action::Top => self.scroll_focus(-100_000),
            Action::Bottom => self.scroll_focus(100_000),
            Action::ToggleAuto => {
                self.auto = !self.auto;
                self.info(if self.auto {
                    "automatic mode: every proposal is accepted".to_string()
                } else {
                    "automatic mode paused: you review each proposal".to_string()
                });
                if self.auto && self.session.review_waiting() {
                    self.session.decided();
                    self.overlay = None;
                    return vec![Effect::Command(Command::Decide(self.auto_decision()))];
                }
            }
            Action::ShowReview => {
                if self.session.review_waiting() {
                    self.overlay = Some(Overlay::Review {
                        scroll: [0, 0],
                        right: false,
                    });
                } else {
                    self.warn("nothing is waiting for review");
                }
            }
            Action::IterPrev | Action::IterNext | Action::IterLatest => self.step_iteration(a),
            Action::RollBack => return self.roll_back(),
            Action::StartCorrection => return self.start_correction(),
            Action::RunBuiltin | Action::RunFastDownward => {
                return self.run_step4(a == Action::RunFastDownward)
            }
            Action::CancelStep4 => return self.cancel_step4(),
            Action::CancelCall => return self.cancel_call(),
            Action::StepPrev if self.focus == Pane::Behaviour => return self.step_stage(-1),
            Action::StepNext if self.focus == Pane::Behaviour => return self.step_stage(1),
            Action::Close if self.focus == Pane::Behaviour => return self.stop_stepping(),
            Action::SendFeedback => return self.send_stage_feedback(),
            Action::ChooseSuite => self.open_choose(super::Choosing::Suite),
            Action::ChooseReference => self.open_choose(super::Choosing::Reference),
            Action::AlignNames => return self.open_alignment(),
            Action::ToggleMark => self.toggle_mark(),
            Action::StepPrev => {
                self.plan_step = self.plan_step.saturating_sub(1);
                self.follow_plan_step();
            }
            Action::StepNext => return self.step_plan(),
            Action::FilterSeverity => {
                self.filter = match self.filter {
                    Filter::All => Filter::Errors,
                    Filter::Errors => Filter::Warnings,
                    Filter::Warnings => Filter::All,
                };
                self.diag_sel = 0;
            }
            Action::JumpToLocation if self.focus == Pane::Step4 => self.jump_to_step4_finding(),
            Action::JumpToLocation => self.jump_to_location(),
            Action::ApplyRepairs => return self.apply_repairs(),
            Action::ApplyFix => return self.apply_fix(),
            Action::NextFix => self.next_fix(),
            Action::Export => self.open_export(),
            Action::EditModel => {
                // From the diagnostics pane, at the selected finding's entry.
                if self.focus == Pane::Diagnostics && self.viewing_other_iteration().is_none() {
                    self.jump_to_location();
                }
                self.open_editor(EditTarget::Model)
            }
            Action::EditPlan => self.open_editor(EditTarget::PlanText),
            _ => {}
        }
        Vec::new()
    }
}
