//! One keymap table drives both key handling and the help overlay, so they cannot drift apart.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Where a binding applies. `Global` bindings apply in the main screen unless a more specific
/// context (an overlay, the focused pane) binds the same key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Context {
    Global,
    Start,
    Diagnostics,
    Step4,
    Behaviour,
    Review,
    Editor,
    Alignment,
}

impl Context {
    pub fn title(self) -> &'static str {
        match self {
            Context::Global => "Everywhere",
            Context::Start => "Start screen",
            Context::Diagnostics => "Diagnostics pane",
            Context::Step4 => "Step 4 pane",
            Context::Behaviour => "Behaviour stage",
            Context::Review => "Reviewing a proposal",
            Context::Editor => "Editor",
            Context::Alignment => "Alignment editor (g in the behaviour stage)",
        }
    }
}

/// What a key does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    Quit,
    Help,
    FocusNext,
    FocusPrev,
    FocusPane(u8),
    Zoom,
    Up,
    Down,
    PageUp,
    PageDown,
    Top,
    Bottom,
    ToggleAuto,
    IterPrev,
    IterNext,
    IterLatest,
    RollBack,
    RunBuiltin,
    RunFastDownward,
    StartCorrection,
    StepPrev,
    StepNext,
    CancelStep4,
    FilterSeverity,
    JumpToLocation,
    ApplyRepairs,
    ApplyFix,
    NextFix,
    Export,
    EditPlan,
    EditModel,
    ShowReview,
    ToggleMouse,
    Suspend,
    Accept,
    Reject,
    AskAgain,
    EditProposal,
    Close,
    Submit,
    Recheck,
    Select,
    TypeGoal,
    Retry,
    Messages,
    FocusOther,
    GoToLine,
    Find,
    FindNext,
    CancelCall,
    SendFeedback,
    ChooseSuite,
    ChooseReference,
    AlignNames,
    ToggleMark,
    Forget,
    LoadAlignment,
}

pub struct Binding {
    pub context: Context,
    pub key: KeyCode,
    pub mods: KeyModifiers,
    pub action: Action,
    pub keys: &'static str,
    pub desc: &'static str,
}

const fn b(
    context: Context,
    key: KeyCode,
    mods: KeyModifiers,
    action: Action,
    keys: &'static str,
    desc: &'static str,
) -> Binding {
    Binding {
        context,
        key,
        mods,
        action,
        keys,
        desc,
    }
}

use Action as A;
use Context as C;
use KeyCode as K;
const N: KeyModifiers = KeyModifiers::NONE;
const S: KeyModifiers = KeyModifiers::SHIFT;
const CTRL: KeyModifiers = KeyModifiers::CONTROL;

/// The table. Order is the order of the help overlay.
pub static BINDINGS: &[Binding] = &[
    b(
        C::Global,
        K::Char('?'),
        N,
        A::Help,
        "?",
        "show or hide this help",
    ),
    b(
        C::Global,
        K::Char('q'),
        N,
        A::Quit,
        "q",
        "quit (asks while an LLM step runs; cancels step 4; resumable)",
    ),
    b(C::Global, K::Char('c'), CTRL, A::Quit, "Ctrl-C", "quit"),
    b(
        C::Global,
        K::Esc,
        N,
        A::CancelCall,
        "Esc",
        "cancel the running LLM call (journaled; r asks again)",
    ),
    b(
        C::Global,
        K::Char('z'),
        CTRL,
        A::Suspend,
        "Ctrl-Z",
        "suspend to the shell (fg resumes)",
    ),
    b(
        C::Global,
        K::Tab,
        N,
        A::FocusNext,
        "Tab",
        "focus the next pane",
    ),
    b(
        C::Global,
        K::BackTab,
        S,
        A::FocusPrev,
        "Shift-Tab",
        "focus the previous pane",
    ),
    b(
        C::Global,
        K::Char('1'),
        N,
        A::FocusPane(0),
        "1-5",
        "focus 1 plan, 2 model, 3 diagnostics, 4 step 4, 5 behaviour",
    ),
    b(C::Global, K::Char('2'), N, A::FocusPane(1), "", ""),
    b(C::Global, K::Char('3'), N, A::FocusPane(2), "", ""),
    b(C::Global, K::Char('4'), N, A::FocusPane(3), "", ""),
    b(C::Global, K::Char('5'), N, A::FocusPane(4), "", ""),
    b(
        C::Global,
        K::Char('Z'),
        S,
        A::Zoom,
        "Z",
        "zoom the focused pane",
    ),
    b(C::Global, K::Up, N, A::Up, "↑ k", "scroll / select up"),
    b(C::Global, K::Char('k'), N, A::Up, "", ""),
    b(
        C::Global,
        K::Down,
        N,
        A::Down,
        "↓ j",
        "scroll / select down",
    ),
    b(C::Global, K::Char('j'), N, A::Down, "", ""),
    b(
        C::Global,
        K::PageUp,
        N,
        A::PageUp,
        "PgUp PgDn",
        "scroll a page",
    ),
    b(C::Global, K::PageDown, N, A::PageDown, "", ""),
    b(
        C::Global,
        K::Home,
        N,
        A::Top,
        "Home End",
        "first / last line",
    ),
    b(C::Global, K::End, N, A::Bottom, "", ""),
    b(
        C::Global,
        K::Char('A'),
        S,
        A::ToggleAuto,
        "A",
        "automatic mode on/off: accept every proposal (pause / continue)",
    ),
    b(
        C::Global,
        K::Char('v'),
        N,
        A::ShowReview,
        "v",
        "show the pending proposal again",
    ),
    b(
        C::Global,
        K::Char('['),
        N,
        A::IterPrev,
        "[ ]",
        "step back / forth through the iterations",
    ),
    b(C::Global, K::Char(']'), N, A::IterNext, "", ""),
    b(
        C::Global,
        K::Char('L'),
        S,
        A::IterLatest,
        "L",
        "back to the current model",
    ),
    b(
        C::Global,
        K::Char('R'),
        S,
        A::RollBack,
        "R",
        "roll back to the iteration shown",
    ),
    b(
        C::Global,
        K::Char('c'),
        N,
        A::StartCorrection,
        "c",
        "start the correction loop (step 3) on the current model",
    ),
    b(
        C::Global,
        K::Char('p'),
        N,
        A::RunBuiltin,
        "p",
        "run step 4 with the built-in planner",
    ),
    b(
        C::Global,
        K::Char('P'),
        S,
        A::RunFastDownward,
        "P",
        "run step 4 with Fast Downward",
    ),
    b(
        C::Global,
        K::Char('e'),
        N,
        A::EditModel,
        "e",
        "edit the current model (from pane 3: at the selected finding)",
    ),
    b(
        C::Global,
        K::Char('E'),
        S,
        A::EditPlan,
        "E",
        "edit the textual plan (before step 2 runs)",
    ),
    b(
        C::Global,
        K::Char('x'),
        N,
        A::Export,
        "x",
        "final check and export (type the directory; ↑ ↓ PgUp PgDn scroll the check)",
    ),
    b(
        C::Global,
        K::Char('m'),
        N,
        A::ToggleMouse,
        "m",
        "mouse on / off (off lets the terminal select text)",
    ),
    b(
        C::Global,
        K::Char('r'),
        N,
        A::Retry,
        "r",
        "after a failure or a cancelled LLM call: start again, or resume the run it stopped",
    ),
    b(
        C::Global,
        K::Char('M'),
        S,
        A::Messages,
        "M",
        "show the messages said so far (errors, refusals, results)",
    ),
    b(C::Start, K::Up, N, A::Up, "↑ ↓", "choose a scenario"),
    b(C::Start, K::Down, N, A::Down, "", ""),
    b(
        C::Start,
        K::Enter,
        N,
        A::Select,
        "Enter",
        "start the chosen scenario or the typed goal",
    ),
    b(
        C::Start,
        K::Char('g'),
        N,
        A::TypeGoal,
        "g",
        "type a goal of your own",
    ),
    b(
        C::Diagnostics,
        K::Enter,
        N,
        A::JumpToLocation,
        "Enter",
        "show the diagnostic's place in the model",
    ),
    b(
        C::Diagnostics,
        K::Char('f'),
        N,
        A::FilterSeverity,
        "f",
        "filter: all / errors / warnings",
    ),
    b(
        C::Diagnostics,
        K::Char('F'),
        S,
        A::ApplyRepairs,
        "F",
        "propose the deterministic repairs (reviewed)",
    ),
    b(
        C::Diagnostics,
        K::Char('a'),
        N,
        A::ApplyFix,
        "a",
        "apply the fix shown to a draft of the model (reviewed: a accepts, r rejects)",
    ),
    b(
        C::Diagnostics,
        K::Char('n'),
        N,
        A::NextFix,
        "n",
        "show the finding's next fix (its edits follow)",
    ),
    b(
        C::Step4,
        K::Left,
        N,
        A::StepPrev,
        "← →",
        "step through the plan: the state after each action",
    ),
    b(C::Step4, K::Right, N, A::StepNext, "", ""),
    b(
        C::Step4,
        K::Enter,
        N,
        A::JumpToLocation,
        "Enter",
        "show the first finding's root in the model (3 lists each finding)",
    ),
    b(
        C::Step4,
        K::Esc,
        N,
        A::CancelStep4,
        "Esc",
        "cancel the running planner (improving: stop, keep the best plan)",
    ),
    b(
        C::Behaviour,
        K::Up,
        N,
        A::Up,
        "↑ ↓ j k",
        "choose a case or a witness (its evidence is shown under it)",
    ),
    b(C::Behaviour, K::Down, N, A::Down, "", ""),
    b(C::Behaviour, K::Char('k'), N, A::Up, "", ""),
    b(C::Behaviour, K::Char('j'), N, A::Down, "", ""),
    b(
        C::Behaviour,
        K::Left,
        N,
        A::StepPrev,
        "← →",
        "step through its plan: both sides' states side by side",
    ),
    b(C::Behaviour, K::Right, N, A::StepNext, "", ""),
    b(
        C::Behaviour,
        K::Esc,
        N,
        A::Close,
        "Esc",
        "stop stepping (back to the list)",
    ),
    b(
        C::Behaviour,
        K::Char('f'),
        N,
        A::SendFeedback,
        "f",
        "send the marked failing items (none: the chosen one) to the LLM as feedback",
    ),
    b(
        C::Behaviour,
        K::Char(' '),
        N,
        A::ToggleMark,
        "Space",
        "mark or unmark the chosen failing case or witness for f (at most 8)",
    ),
    b(
        C::Behaviour,
        K::Char('g'),
        N,
        A::AlignNames,
        "g",
        "give or fix the alignment of the model's names with the reference's (an editor)",
    ),
    b(
        C::Behaviour,
        K::Char('t'),
        N,
        A::ChooseSuite,
        "t",
        "choose the test suite (a path; empty clears it)",
    ),
    b(
        C::Behaviour,
        K::Char('d'),
        N,
        A::ChooseReference,
        "d",
        "choose the reference domain [problem] (empty clears it)",
    ),
    b(
        C::Review,
        K::Char('a'),
        N,
        A::Accept,
        "a",
        "accept the proposal",
    ),
    b(
        C::Review,
        K::Char('r'),
        N,
        A::Reject,
        "r",
        "reject it and stop (keep the previous model; c continues)",
    ),
    b(
        C::Review,
        K::Char('n'),
        N,
        A::AskAgain,
        "n",
        "reject and ask again, with a note",
    ),
    b(
        C::Review,
        K::Char('e'),
        N,
        A::EditProposal,
        "e",
        "edit the proposal, then submit it",
    ),
    b(
        C::Review,
        K::Char('A'),
        S,
        A::ToggleAuto,
        "A",
        "switch to automatic mode (accepts this one too)",
    ),
    b(
        C::Review,
        K::Esc,
        N,
        A::Close,
        "Esc",
        "hide (decide later with v)",
    ),
    b(
        C::Review,
        K::Tab,
        N,
        A::FocusOther,
        "Tab ← →",
        "switch between the diff and the diagnostics",
    ),
    b(C::Review, K::BackTab, S, A::FocusOther, "", ""),
    b(C::Review, K::Left, N, A::FocusOther, "", ""),
    b(C::Review, K::Right, N, A::FocusOther, "", ""),
    b(
        C::Review,
        K::Up,
        N,
        A::Up,
        "↑ ↓ j k",
        "scroll the focused column (also PgUp PgDn Home End, the wheel)",
    ),
    b(C::Review, K::Down, N, A::Down, "", ""),
    b(C::Review, K::Char('k'), N, A::Up, "", ""),
    b(C::Review, K::Char('j'), N, A::Down, "", ""),
    b(C::Review, K::PageUp, N, A::PageUp, "", ""),
    b(C::Review, K::PageDown, N, A::PageDown, "", ""),
    b(C::Review, K::Home, N, A::Top, "", ""),
    b(C::Review, K::End, N, A::Bottom, "", ""),
    b(
        C::Editor,
        K::Char('s'),
        CTRL,
        A::Submit,
        "Ctrl-S",
        "check and submit (only a model that parses)",
    ),
    b(
        C::Editor,
        K::Char('r'),
        CTRL,
        A::Recheck,
        "Ctrl-R",
        "re-check now (also checked as you type)",
    ),
    b(
        C::Editor,
        K::Char('g'),
        CTRL,
        A::GoToLine,
        "Ctrl-G",
        "go to a line (type its number, Enter)",
    ),
    b(
        C::Editor,
        K::Char('f'),
        CTRL,
        A::Find,
        "Ctrl-F",
        "find text (case-insensitive, from the cursor on)",
    ),
    b(
        C::Editor,
        K::Char('n'),
        CTRL,
        A::FindNext,
        "Ctrl-N",
        "find the same text again",
    ),
    b(
        C::Editor,
        K::Down,
        CTRL,
        A::Down,
        "Ctrl-↑ Ctrl-↓",
        "scroll the live-check list",
    ),
    b(C::Editor, K::Up, CTRL, A::Up, "", ""),
    b(
        C::Editor,
        K::Esc,
        N,
        A::Close,
        "Esc",
        "leave the editor (asks first when there are unsubmitted edits)",
    ),
    b(
        C::Alignment,
        K::Up,
        N,
        A::Up,
        "↑ ↓ j k",
        "choose a name (those left unaligned come first, marked !)",
    ),
    b(C::Alignment, K::Down, N, A::Down, "", ""),
    b(C::Alignment, K::Char('k'), N, A::Up, "", ""),
    b(C::Alignment, K::Char('j'), N, A::Down, "", ""),
    b(C::Alignment, K::PageUp, N, A::PageUp, "", ""),
    b(C::Alignment, K::PageDown, N, A::PageDown, "", ""),
    b(C::Alignment, K::Home, N, A::Top, "", ""),
    b(C::Alignment, K::End, N, A::Bottom, "", ""),
    b(
        C::Alignment,
        K::Enter,
        N,
        A::Select,
        "Enter",
        "pick its counterpart: type to filter, ↑ ↓, Enter (or no counterpart); Esc back",
    ),
    b(
        C::Alignment,
        K::Delete,
        N,
        A::Forget,
        "Del",
        "forget what you gave for it (back to the proposal)",
    ),
    b(
        C::Alignment,
        K::Char('o'),
        N,
        A::LoadAlignment,
        "o",
        "load an alignment JSON file (read as --align; its entries replace those named)",
    ),
    b(
        C::Alignment,
        K::Char('s'),
        CTRL,
        A::Submit,
        "Ctrl-S",
        "confirm: journaled, and the behaviour checks run again with it",
    ),
    b(
        C::Alignment,
        K::Esc,
        N,
        A::Close,
        "Esc",
        "leave without confirming (nothing changes)",
    ),
];

fn matches(bind: &Binding, key: &KeyEvent) -> bool {
    let mods = key.modifiers - KeyModifiers::SHIFT;
    let want = bind.mods - KeyModifiers::SHIFT;
    bind.key == key.code && mods == want
}

/// The action for `key` in `context` (falls back to `Global` for the main screen's panes).
pub fn lookup(contexts: &[Context], key: &KeyEvent) -> Option<Action> {
    for c in contexts {
        if let Some(b) = BINDINGS.iter().find(|b| b.context == *c && matches(b, key)) {
            return Some(b.action);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_key_is_bound_twice_in_one_context() {
        for (i, a) in BINDINGS.iter().enumerate() {
            for b2 in &BINDINGS[i + 1..] {
                assert!(
                    !(a.context == b2.context && a.key == b2.key && a.mods == b2.mods),
                    "{} bound twice",
                    a.keys
                );
            }
        }
    }

    #[test]
    fn context_specific_keys_win() {
        let e = KeyEvent::new(K::Char('e'), N);
        assert_eq!(lookup(&[C::Review, C::Global], &e), Some(A::EditProposal));
        assert_eq!(lookup(&[C::Global], &e), Some(A::EditModel));
        let z = KeyEvent::new(K::Char('Z'), S);
        assert_eq!(lookup(&[C::Global], &z), Some(A::Zoom));
    }
}
