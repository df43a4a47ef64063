//! Step 4's findings say what to do and where: `Enter` in the step-4 pane shows the root of the
//! unreachable goal's chain (the precondition to change) in the model pane, the diagnostics pane
//! lists each finding at its root, and `Enter` there jumps to it too.

use crate::snapshots::step4_goal;
use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::tui::app::Pane;
use pddl_forge::tui::json_lines::pointer_line;

#[test]
fn enter_in_the_step4_pane_shows_the_goals_root_in_the_model() {
    let mut a = step4_goal();
    assert_eq!(a.focus, Pane::Step4);
    a.update(code(KeyCode::Enter));
    let json = a.current().unwrap().json.clone();
    // unlock's precondition shiny(room): what nothing makes true.
    let want = pointer_line(&json, "/actions/1/preconditions/0").unwrap();
    assert!(json.lines().nth(want).unwrap().contains("shiny(room)"));
    assert_eq!(a.highlight_line, Some(want));
    assert_eq!(a.focus, Pane::Model);
    let text = render(&a, 100, 30);
    assert!(text.contains("\"shiny(room)\""), "{text}");
    // The diagnostics pane has the goal's finding selected: Enter there goes to the same place.
    a.update(key('3'));
    let sel = a.filtered_diagnostics()[a.diag_sel].clone();
    assert!(
        sel.message
            .starts_with("The goal 'at(ball1, roomb)' is unreachable"),
        "{}",
        sel.message
    );
    a.highlight_line = None;
    a.update(code(KeyCode::Enter));
    assert_eq!(a.highlight_line, Some(want));
}

#[test]
fn enter_in_the_step4_pane_without_findings_says_so() {
    let mut a = app_after_run();
    a.update(key('4'));
    a.update(code(KeyCode::Enter));
    assert_eq!(a.focus, Pane::Step4);
    assert!(a
        .notice
        .as_ref()
        .is_some_and(|n| n.text.contains("step 4 found nothing")));
}

/// The actions on the goal's causal chain end at the goal's root: the diagnostics pane lists that
/// root once, naming them, with the root's suggestion and its fix (applied with `a` like any).
#[test]
fn the_diagnostics_pane_lists_each_root_once() {
    let mut a = step4_goal();
    a.update(key('3'));
    let root = "/actions/1/preconditions/0";
    let at_root: Vec<_> = a
        .filtered_diagnostics()
        .into_iter()
        .filter(|d| d.path == root)
        .cloned()
        .collect();
    assert_eq!(at_root.len(), 1, "{at_root:#?}");
    let goal = &at_root[0];
    assert!(
        goal.message.ends_with(
            "Because of this root these actions can never be applied either: move, unlock, drop."
        ),
        "{}",
        goal.message
    );
    // Its fixes are the root's: what the suggestion names, not the goal's own.
    let first = goal.fixes.first().expect("a fix for the root");
    assert!(
        goal.suggestion.contains(&first.title),
        "{} / {}",
        goal.suggestion,
        first.title
    );
    let text = render(&a, 100, 30);
    assert_eq!(
        text.matches("can never be applied in this").count(),
        0,
        "{text}"
    );
}
