//! The editor: it opens at the entry a diagnostic jumped to, numbers its lines, goes to a line,
//! finds text, and soft-wraps the textual plan (prose) instead of clipping its long lines.

use crate::snapshots::step4_goal;
use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::{Event, Progress};
use pddl_forge::tui::app::{App, Overlay};
use pddl_forge::tui::msg::Msg;

fn cursor(a: &App) -> (usize, usize) {
    match &a.overlay {
        Some(Overlay::Editor(ed)) => ed.area.cursor(),
        other => panic!("no editor: {other:?}"),
    }
}

#[test]
fn the_editor_opens_at_the_entry_enter_jumped_to() {
    let mut a = step4_goal();
    a.update(code(KeyCode::Enter));
    let line = a.highlight_line.expect("the root is highlighted");
    assert!(line > 20, "{line}: deep enough that line 1 would hide it");
    a.update(key('e'));
    assert_eq!(cursor(&a), (line, 0));
    let text = render(&a, 80, 24);
    // Its number in the gutter, its text on screen, and where the cursor is in the title.
    assert!(text.contains(&format!("{} ", line + 1)), "{text}");
    assert!(text.contains("\"shiny(room)\""), "{text}");
    assert!(text.contains(&format!("line {}:1", line + 1)), "{text}");
    assert!(text.contains("Ctrl-G go to line"), "{text}");
}

#[test]
fn go_to_line_and_find() {
    let mut a = step4_goal();
    a.update(key('e'));
    assert_eq!(cursor(&a), (0, 0), "no diagnostic jumped: the first line");
    a.update(ctrl('g'));
    type_text(&mut a, "x12");
    assert!(render(&a, 80, 24).contains("go to line: 12"));
    a.update(code(KeyCode::Enter));
    assert_eq!(cursor(&a), (11, 0));
    // Find is case-insensitive, forward from the cursor, and Ctrl-N finds the next one round the end.
    a.update(ctrl('f'));
    type_text(&mut a, "SHINY");
    a.update(code(KeyCode::Enter));
    let Some(Overlay::Editor(ed)) = &a.overlay else {
        panic!("the editor stays open")
    };
    let lines: Vec<String> = ed.area.lines().to_vec();
    let first = lines
        .iter()
        .enumerate()
        .skip(12)
        .find(|(_, l)| l.contains("shiny"))
        .unwrap()
        .0;
    assert_eq!(cursor(&a).0, first);
    let col = lines[first].find("shiny").unwrap();
    assert_eq!(cursor(&a), (first, col));
    let all: Vec<usize> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.contains("shiny"))
        .map(|(i, _)| i)
        .collect();
    let mut seen = vec![cursor(&a).0];
    for _ in 0..all.len() {
        a.update(ctrl('n'));
        seen.push(cursor(&a).0);
    }
    assert_eq!(
        seen.last(),
        seen.first(),
        "round the end and back: {seen:?}"
    );
    for l in &all {
        assert!(seen.contains(l), "{l} never found: {seen:?}");
    }
    // Esc closes a prompt without leaving the editor; the text was not changed by any of it.
    a.update(ctrl('f'));
    a.update(code(KeyCode::Esc));
    let Some(Overlay::Editor(ed)) = &a.overlay else {
        panic!("Esc closed only the prompt")
    };
    assert!(ed.prompt.is_none() && !ed.edited());
}

/// The step-1 text under review, its editor open (`e`).
fn plan_editor() -> App {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    session_started(&mut a);
    let ev = gripper_events();
    let i = nth(ev, 0, |e| matches!(e, Event::PlanTextProposed { .. }));
    feed(&mut a, &ev[..=i]);
    a.update(Msg::Engine(Progress::ReviewRequested));
    a.update(key('e'));
    a
}

#[test]
fn the_textual_plan_is_soft_wrapped_and_numbered() {
    let a = plan_editor();
    let Some(Overlay::Editor(ed)) = &a.overlay else {
        panic!("no editor")
    };
    // The first line is longer than the editor is wide: it goes on, under its text, on the next
    // row (not clipped), and the next line keeps its own number.
    let first = ed.area.lines()[0].clone();
    assert!(
        first.chars().count() > 78 - 3,
        "wider than the text beside the gutter: {first}"
    );
    let last_word = first.split_whitespace().last().unwrap();
    let text = render(&a, 80, 24);
    let top: Vec<&str> = text.lines().take(4).collect();
    assert!(top[2].starts_with(&format!("│   {last_word}")), "{top:?}");
    assert!(top[3].starts_with("│ 2"), "{top:?}");
    let top = top.join("\n");
    assert!(top.contains("│ 1 "), "{top}");
    insta::assert_snapshot!("editor_plan_80x24", text);
}
