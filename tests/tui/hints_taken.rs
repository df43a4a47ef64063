//! A review of an LLM correction says which of the prompt's hints (its "Possible fix" lines) the
//! LLM took: a hint is taken when its patch, applied to the previous model, gives at each pointer it
//! touches the value the proposal has.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::tui_support::*;
use pddl_forge::pipeline::{Event, Pending, Progress, Step};
use pddl_forge::tui::msg::Msg;

/// The gripper demo fed up to its first correction's proposal, waiting for review.
fn reviewing_first_correction() -> pddl_forge::tui::app::App {
    let mut a = app_reviewing_step2();
    let ev = gripper_events();
    let correct = nth(ev, 0, |e| {
        matches!(
            e,
            Event::PromptSent {
                step: Step::Correct,
                ..
            }
        )
    });
    let proposed = correct + ev[correct..].iter().position(is_model_proposed).unwrap();
    let first = nth(ev, 0, is_model_proposed);
    feed(&mut a, &ev[first + 1..=proposed]);
    assert!(a.update(Msg::Engine(Progress::ReviewRequested)).is_empty());
    a
}

/// The review's diagnostics column as text, wide enough for a row per line.
fn diagnostics_column(a: &pddl_forge::tui::app::App) -> Vec<String> {
    let review = a.review_diff.as_ref().expect("a review");
    review.rows([200, 200])[1]
        .iter()
        .map(|r| r.text())
        .collect()
}

#[test]
fn a_review_of_an_llm_correction_says_which_hints_it_took() {
    let a = reviewing_first_correction();
    let rows = diagnostics_column(&a);
    let at = rows
        .iter()
        .position(|r| r.starts_with("hints taken: "))
        .unwrap_or_else(|| panic!("{rows:#?}"));
    let hints = &rows[at + 1..];
    // The fixes the prompt listed (three at most per finding), each once: the same fix listed
    // under three findings is one hint.
    let prompt = a.run.current.as_ref().unwrap();
    let listed = pddl_forge::pipeline::prompts::render_diagnostics(&prompt.diagnostics);
    assert!(
        listed.matches("Possible fix").count() > hints.len(),
        "{listed}"
    );
    for h in hints {
        let title = h.trim_start_matches(['✓', '◐', '·', ' ']);
        let title = title.split(" (partly:").next().unwrap();
        assert!(
            listed.contains(title),
            "{title} not in the prompt:\n{listed}"
        );
    }
    assert_eq!(hints.len(), 10, "{hints:#?}");
    // The duplicate the LLM removed is taken; the rename it made while also typing `to` is partly
    // taken (the signature it changed holds another value); an object it did not use is not.
    let line = |title: &str| {
        hints
            .iter()
            .find(|h| h.contains(title))
            .unwrap_or_else(|| panic!("{title}: {hints:#?}"))
            .clone()
    };
    assert!(line("Remove the second declaration 'gripper_free").starts_with("✓ "));
    assert_eq!(
        line("Rename the type 'Room'"),
        "◐ Rename the type 'Room' to 'ROOM' everywhere (partly: 6 of 8 entries)"
    );
    assert!(line("Use the object 'ball1' instead of 'ball4'").starts_with("· "));
    let taken = hints.iter().filter(|h| h.starts_with("✓ ")).count();
    assert_eq!(rows[at], format!("hints taken: {taken} of {}", hints.len()));
}

#[test]
fn a_proposal_not_from_the_llm_lists_no_hints() {
    let mut live = Live::open(BROKEN);
    live.send(key('3'));
    live.send(key('F'));
    live.settle();
    assert!(matches!(live.app.run.pending, Some(Pending::Model { .. })));
    let rows = diagnostics_column(&live.app);
    assert!(
        rows.iter().all(|r| !r.starts_with("hints taken")),
        "{rows:#?}"
    );
    assert!(pddl_forge::tui::review_rows::hints_taken(&live.app.run).is_empty());
}
