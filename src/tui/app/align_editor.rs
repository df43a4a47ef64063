//! `g` in the behaviour stage: the alignment editor. It opens once a worker has read the
//! reference (and the run's `--align` file when no alignment was given here yet), lists the
//! alignment the comparison would use with the names left unaligned first, lets the human pick a
//! row's counterpart from the other side's names of its kind (filtered as typed) or none, load an
//! alignment file into it, and confirm: the engine checks it, journals it and runs the behaviour
//! checks again.

use super::{App, Overlay};
use crate::behaviour::Alignment;
use crate::digest::Fingerprint;
use crate::model::Model;
use crate::pipeline::given_alignment::Sources;
use crate::pipeline::Command;
use crate::tui::align_rows::{self, Sheet};
use crate::tui::keymap::{lookup, Action, Context};
use crate::tui::msg::Effect;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::PathBuf;

/// A row's counterpart being picked: the filter typed and the chosen line of what it leaves.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Picking {
    pub filter: String,
    pub sel: usize,
}

/// The editor: the models it aligns (as they were when it opened), what the human gave so far,
/// the sheet made of them, and what is being typed or waited for.
#[derive(Clone, Debug)]
pub struct AlignEditor {
    /// The model the alignment is made for.
    pub fingerprint: Fingerprint,
    pub model: Model,
    pub reference: Model,
    /// Both sides run on the reference's problem (the run's reference has one).
    pub on_reference_problem: bool,
    pub given: Alignment,
    pub sheet: Sheet,
    pub sel: usize,
    pub picking: Option<Picking>,
    /// The alignment file's path being typed (`None`: the field is closed).
    pub file: Option<String>,
    /// The request of a file being read.
    pub loading: Option<u64>,
    /// Confirmed: the engine checks it.
    pub checking: bool,
    pub error: Option<String>,
}

/// The longest filter or path the editor takes.
const MAX_FIELD: usize = 4000;

impl AlignEditor {
    /// The sheet made again from what is given; the selection stays on the row `follow` names
    /// when it is still there (else at its place, where the next row left unaligned moves up).
    fn rebuild(&mut self, follow: Option<(usize, crate::behaviour::Side, String)>) {
        self.sheet = align_rows::sheet(
            &self.model,
            &self.reference,
            self.on_reference_problem,
            &self.given,
        );
        let found = follow.and_then(|(kind, side, name)| {
            self.sheet
                .rows
                .iter()
                .position(|r| r.kind == kind && r.side == side && r.name == name)
        });
        self.sel = found
            .unwrap_or(self.sel)
            .min(self.sheet.rows.len().saturating_sub(1));
    }

    /// What the row being picked for can be aligned with, as filtered.
    pub fn choices(&self) -> Vec<Option<String>> {
        match (&self.picking, self.sheet.rows.get(self.sel)) {
            (Some(p), Some(row)) => align_rows::choices(&self.sheet, row, &p.filter),
            _ => Vec::new(),
        }
    }
}

impl App {
    /// `g`: asks a worker for the reference (and the `--align` file to start from); the editor
    /// opens with its answer.
    pub(super) fn open_alignment(&mut self) -> Vec<Effect> {
        if !self.session.engine_open() {
            self.warn("no session is open: start or resume one first");
            return Vec::new();
        }
        if self.viewing_other_iteration().is_some() {
            self.warn(
                "an earlier iteration is shown: L goes back to the current model to align it",
            );
            return Vec::new();
        }
        let Some(cur) = self.current() else {
            self.warn("no model to align with a reference yet");
            return Vec::new();
        };
        let Some(domain) = self.run.reference.first().map(PathBuf::from) else {
            self.warn("the run has no reference to align with: d chooses one");
            return Vec::new();
        };
        let file = match (&self.run.given_alignment, &self.run.align) {
            (None, Some(f)) => Some(PathBuf::from(f)),
            _ => None,
        };
        let model = Box::new(cur.model.clone());
        self.stage.align_requests += 1;
        let id = self.stage.align_requests;
        self.stage.align_asked = Some(id);
        self.info("reading the reference for the alignment editor…");
        vec![Effect::ReadAlignmentSources {
            id,
            model,
            domain,
            problem: self.run.reference.get(1).map(PathBuf::from),
            file,
        }]
    }

    /// A worker's answer: the editor opens (`g`), or takes in the file loaded into it.
    pub(super) fn on_alignment_sources(&mut self, id: u64, read: Result<Box<Sources>, String>) {
        if let Some(Overlay::Align(ed)) = &mut self.overlay {
            if ed.loading == Some(id) {
                ed.loading = None;
                match read.map(|s| s.loaded) {
                    Ok(Some(a)) => {
                        let n = merge(&mut ed.given, &a);
                        ed.file = None;
                        ed.error = None;
                        ed.rebuild(None);
                        self.info(format!(
                            "{n} entries loaded into the alignment (Ctrl-S confirms it)"
                        ));
                    }
                    Ok(None) => {}
                    Err(why) => ed.error = Some(why),
                }
                return;
            }
        }
        if self.stage.align_asked != Some(id) {
            return;
        }
        self.stage.align_asked = None;
        let sources = match read {
            Ok(s) => *s,
            Err(why) => {
                self.error(format!("cannot open the alignment editor: {why}"));
                return;
            }
        };
        let Some(cur) = self.current() else {
            return;
        };
        let (model, fingerprint) = (cur.model.clone(), cur.fingerprint.clone());
        let given = match &self.run.given_alignment {
            Some(g) => {
                crate::pipeline::given_alignment::fit(&g.alignment, &model, &sources.reference)
            }
            None => sources.loaded.unwrap_or_default(),
        };
        let on_reference_problem = self.run.reference.len() > 1;
        let sheet = align_rows::sheet(&model, &sources.reference, on_reference_problem, &given);
        let unaligned = sheet.unaligned();
        self.overlay = Some(Overlay::Align(Box::new(AlignEditor {
            fingerprint,
            model,
            reference: sources.reference,
            on_reference_problem,
            given,
            sheet,
            sel: 0,
            picking: None,
            file: None,
            loading: None,
            checking: false,
            error: None,
        })));
        self.info(match unaligned {
            0 => "every name is aligned: Enter changes one, Ctrl-S confirms".to_string(),
            n => format!("{n} names left unaligned (listed first): Enter picks a counterpart"),
        });
    }

    pub(super) fn on_align_key(&mut self, mut ed: Box<AlignEditor>, k: KeyEvent) -> Vec<Effect> {
        let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
        if let Some(mut p) = ed.picking.take() {
            let n = ed.choices().len();
            match k.code {
                KeyCode::Esc => {}
                KeyCode::Enter => {
                    ed.picking = Some(p);
                    let choice = ed
                        .choices()
                        .get(ed.picking.as_ref().map_or(0, |p| p.sel))
                        .cloned();
                    ed.picking = None;
                    match (choice, ed.sheet.rows.get(ed.sel).cloned()) {
                        (Some(c), Some(row)) => {
                            align_rows::choose(&mut ed.given, &row, c);
                            // Aligning what was unaligned goes on with the next one.
                            let follow = row
                                .unaligned
                                .is_none()
                                .then(|| (row.kind, row.side, row.name.clone()));
                            ed.rebuild(follow);
                        }
                        _ => {
                            ed.picking = Some(Picking {
                                filter: String::new(),
                                sel: 0,
                            });
                            ed.error = Some("no name matches: Backspace widens the list".into());
                        }
                    }
                }
                KeyCode::Up => {
                    p.sel = p.sel.saturating_sub(1);
                    ed.picking = Some(p);
                }
                KeyCode::Down => {
                    p.sel = (p.sel + 1).min(n.saturating_sub(1));
                    ed.picking = Some(p);
                }
                KeyCode::Backspace => {
                    p.filter.pop();
                    p.sel = 0;
                    ed.picking = Some(p);
                }
                KeyCode::Char(c) if !ctrl && p.filter.len() < MAX_FIELD => {
                    p.filter.push(c);
                    p.sel = 0;
                    ed.picking = Some(p);
                }
                _ => ed.picking = Some(p),
            }
            self.overlay = Some(Overlay::Align(ed));
            return Vec::new();
        }
        if let Some(mut text) = ed.file.take() {
            let mut fx = Vec::new();
            match k.code {
                KeyCode::Esc => ed.error = None,
                KeyCode::Enter if ed.loading.is_none() => {
                    fx = self.load_alignment_file(&mut ed, &text);
                    ed.file = Some(text);
                }
                KeyCode::Backspace => {
                    text.pop();
                    ed.file = Some(text);
                }
                KeyCode::Char('u') if ctrl => ed.file = Some(String::new()),
                KeyCode::Char(c) if !ctrl && text.len() < MAX_FIELD => {
                    text.push(c);
                    ed.file = Some(text);
                }
                _ => ed.file = Some(text),
            }
            self.overlay = Some(Overlay::Align(ed));
            return fx;
        }
        let n = ed.sheet.rows.len();
        if k.code == KeyCode::Char('?') {
            // The help over the editor, which comes back when it closes.
            self.overlay = Some(Overlay::Align(ed));
            let scroll = crate::tui::list_rows::help_scroll_to(self.size, Context::Alignment);
            self.open_list(Overlay::Help { scroll });
            return Vec::new();
        }
        match lookup(&[Context::Alignment], &k) {
            Some(Action::Close) => {
                self.info("the alignment is as it was: nothing confirmed");
                return Vec::new();
            }
            Some(Action::Up) => ed.sel = ed.sel.saturating_sub(1),
            Some(Action::Down) => ed.sel = (ed.sel + 1).min(n.saturating_sub(1)),
            Some(Action::PageUp) => ed.sel = ed.sel.saturating_sub(10),
            Some(Action::PageDown) => ed.sel = (ed.sel + 10).min(n.saturating_sub(1)),
            Some(Action::Top) => ed.sel = 0,
            Some(Action::Bottom) => ed.sel = n.saturating_sub(1),
            Some(Action::Select) if n > 0 => {
                ed.error = None;
                ed.picking = Some(Picking {
                    filter: String::new(),
                    sel: 0,
                });
            }
            Some(Action::Forget) => {
                if let Some(row) = ed.sheet.rows.get(ed.sel).cloned() {
                    align_rows::forget(&mut ed.given, &row);
                    ed.rebuild(Some((row.kind, row.side, row.name.clone())));
                }
            }
            Some(Action::LoadAlignment) => {
                ed.error = None;
                ed.file = Some(self.run.align.clone().unwrap_or_default());
            }
            Some(Action::Submit) if !ed.checking => return self.confirm_alignment(ed),
            _ => {}
        }
        self.overlay = Some(Overlay::Align(ed));
        Vec::new()
    }

    /// The typed path read by a worker against both models (`~` is the home directory).
    fn load_alignment_file(&mut self, ed: &mut AlignEditor, text: &str) -> Vec<Effect> {
        let words = super::stage_dialog::split_paths(text);
        let [word] = &words[..] else {
            ed.error =
                Some("type the path of one alignment JSON file (quote one with spaces)".into());
            return Vec::new();
        };
        let Some(path) = super::input::expand_home(word, self.opts.home.as_deref()) else {
            ed.error = Some(
                "cannot expand ~: the home directory is not known (type the full path)".into(),
            );
            return Vec::new();
        };
        let Some(domain) = self.run.reference.first() else {
            ed.error = Some("the run has no reference any more: d chooses one".into());
            return Vec::new();
        };
        self.stage.align_requests += 1;
        let id = self.stage.align_requests;
        ed.loading = Some(id);
        ed.error = None;
        vec![Effect::ReadAlignmentSources {
            id,
            model: Box::new(ed.model.clone()),
            domain: PathBuf::from(domain),
            problem: self.run.reference.get(1).map(PathBuf::from),
            file: Some(path),
        }]
    }

    /// Ctrl-S: the alignment given to the engine (none given: none of the human's any more); the
    /// editor waits for its answer.
    fn confirm_alignment(&mut self, mut ed: Box<AlignEditor>) -> Vec<Effect> {
        if self.run.in_flight.is_some() {
            ed.error = Some(
                "an LLM call is running: confirm once it has answered (Esc cancels it)".into(),
            );
            self.overlay = Some(Overlay::Align(ed));
            return Vec::new();
        }
        let given = &ed.given;
        let empty = *given == Alignment::default();
        let command = Command::ChooseAlignment {
            fingerprint: ed.fingerprint.clone(),
            alignment: (!empty).then(|| Box::new(ed.given.clone())),
        };
        ed.checking = true;
        ed.error = None;
        self.overlay = Some(Overlay::Align(ed));
        vec![Effect::Command(command)]
    }
}

/// `into` with every entry of `from` (an entry of the same name replaced); how many there were.
fn merge(into: &mut Alignment, from: &Alignment) -> usize {
    if *into == Alignment::default() {
        // Nothing given yet: the file as it is (whatever else it says kept).
        *into = from.clone();
        return align_rows::KINDS
            .iter()
            .enumerate()
            .map(|(k, _)| align_rows::map_mut(into, k).len())
            .sum::<usize>()
            + into.parameters.predicates.len()
            + into.parameters.actions.len();
    }
    let mut n = 0;
    for k in 0..align_rows::KINDS.len() {
        let src = match k {
            0 => &from.types,
            1 => &from.predicates,
            2 => &from.actions,
            _ => &from.objects,
        };
        for (key, v) in src {
            align_rows::map_mut(into, k).insert(key.clone(), v.clone());
            n += 1;
        }
    }
    // The argument orders the file gives, an order of the same name replaced.
    for (into, from) in [
        (&mut into.parameters.predicates, &from.parameters.predicates),
        (&mut into.parameters.actions, &from.parameters.actions),
    ] {
        for (key, order) in from {
            into.insert(key.clone(), order.clone());
            n += 1;
        }
    }
    n
}
