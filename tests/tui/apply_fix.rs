//! The diagnostics pane's fixes applied with a key: `n` picks the alternative shown (its edits
//! follow), `a` applies it to a draft that the engine journals as a human's edit and proposes for
//! review; a placeholder fix is refused, naming what to fill in.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::tui_support::*;
use pddl_forge::diagnostic::Code;
use pddl_forge::pipeline::{Actor, Command, Engine, Event, Origin, Pending, Verdict};
use pddl_forge::tui::app::Overlay;
use pddl_forge::tui::msg::Effect;

/// Selects the first finding of `code` in the diagnostics pane (focused).
fn select(live: &mut Live, code: Code) {
    live.send(key('3'));
    for _ in 0..50 {
        let at = live.app.filtered_diagnostics()[live.app.diag_sel].code;
        if at == code {
            return;
        }
        live.send(key('j'));
    }
    panic!("no {code} finding");
}

fn journal(dir: &std::path::Path) -> Vec<Event> {
    pddl_forge::pipeline::journal::read::<Event>(dir)
        .unwrap()
        .events
}

#[test]
fn n_cycles_the_fixes_and_a_applies_the_shown_one_as_a_reviewed_edit() {
    let mut live = Live::open(BROKEN);
    select(&mut live, Code::UndefinedObject);
    let d = live.app.filtered_diagnostics()[live.app.diag_sel].clone();
    assert!(d.fixes.len() >= 2, "{d:?}");
    let screen = render(&live.app, 100, 40);
    assert!(screen.contains("▸ fix 1/"), "{screen}");
    live.send(key('n'));
    assert_eq!(live.app.shown_fix_index(&d), 1);
    let screen = render(&live.app, 100, 40);
    assert!(screen.contains("▸ fix 2/"), "{screen}");
    assert!(screen.contains(&d.fixes[1].title[..30]), "{screen}");
    // The diff follows the fix shown: the second fix's edit is on screen, the first's is not.
    let edit = |i: usize| match &d.fixes[i].patch[0] {
        pddl_forge::patch::Op::Replace { path, value, .. } => format!("~ {path}: {value}"),
        op => panic!("{op:?}"),
    };
    assert!(screen.contains(&edit(1)), "{screen}");
    assert!(!screen.contains(&edit(0)), "{screen}");

    let before = live.app.current().unwrap().clone();
    let fx = live.send(key('a'));
    let Some(Effect::Command(Command::ApplyFix { fix, .. })) = fx.first() else {
        panic!("{fx:?}")
    };
    assert_eq!(*fix, d.fixes[1]);
    live.settle();
    // A proposal of a human's edit, reviewed like a correction.
    assert!(live.app.session.review_waiting());
    assert!(matches!(live.app.overlay, Some(Overlay::Review { .. })));
    let Some(Pending::Model {
        origin, current, ..
    }) = &live.app.run.pending
    else {
        panic!("a model proposal waits")
    };
    assert_eq!(*origin, Origin::Edit);
    let mut want = serde_json::from_str(&before.json).unwrap();
    pddl_forge::patch::apply(&mut want, &d.fixes[1].patch).unwrap();
    let want = pddl_forge::model::to_json_string(
        &pddl_forge::model::read_model(&want.to_string())
            .model
            .unwrap(),
    );
    assert_eq!(current.json, want);
    let review = render(&live.app, 100, 40);
    assert!(review.contains("fixed: 1 error"), "{review}");
    assert!(review.contains("remaining:"), "{review}");
    // The model is unchanged until the human accepts.
    assert_eq!(live.app.current().unwrap().json, before.json);
    live.send(key('a'));
    live.settle();
    assert_eq!(live.app.current().unwrap().json, want);
    assert_eq!(
        live.app.current().unwrap().errors() + 1,
        before.errors(),
        "the fix removed its error and added none"
    );
    let (dir, app) = live.quit();
    assert_eq!(Engine::recorded(&dir).unwrap(), app.run);
    // Journaled by the engine as a human's edit, with the fix's title, and the human's decision.
    let events = journal(&dir);
    let proposed = events
        .iter()
        .rposition(|e| matches!(e, Event::ModelProposed { origin: Origin::Edit, edits, .. } if edits[0].description == d.fixes[1].title))
        .expect("the edit is journaled");
    assert!(matches!(
        events[proposed + 1],
        Event::Decided {
            verdict: Verdict::Accept,
            by: Actor::Human,
            ..
        }
    ));
}

#[test]
fn r_rejects_the_fix_and_the_session_still_resumes() {
    let mut live = Live::open(BROKEN);
    select(&mut live, Code::DuplicatedPredicate);
    let before = live.app.current().unwrap().json.clone();
    live.send(key('a'));
    live.settle();
    assert!(live.app.session.review_waiting());
    live.send(key('r'));
    live.settle();
    assert_eq!(live.app.current().unwrap().json, before);
    assert!(live.app.run.pending.is_none());
    let (dir, app) = live.quit();
    assert_eq!(Engine::recorded(&dir).unwrap(), app.run);
    // The run had finished already: rejecting the fix finishes nothing twice, so a resume
    // trusts the journal.
    let finished = journal(&dir)
        .iter()
        .filter(|e| matches!(e, Event::RunFinished { .. }))
        .count();
    assert_eq!(finished, 1);
    Engine::resume(
        &dir,
        demo_backend("gripper"),
        pddl_forge::pipeline::EngineOptions::default(),
    )
    .expect("the journal is trusted");
}

#[test]
fn a_placeholder_fix_is_refused_naming_what_to_fill_in() {
    let mut v: serde_json::Value = serde_json::from_str(CLEAN).unwrap();
    v["problem"]["goal"] = serde_json::json!([]);
    let text = serde_json::to_string_pretty(&v).unwrap();
    let mut live = Live::open(&text);
    select(&mut live, Code::EmptyGoal);
    let fx = live.send(key('a'));
    assert!(fx.is_empty(), "{fx:?}");
    let said = live.app.notice_text().unwrap().to_string();
    assert!(
        said.contains("a literal that must hold once the task is done")
            && said.contains("/problem/goal/-")
            && said.contains("e edits"),
        "{said}"
    );
}

#[test]
fn a_fix_is_refused_while_another_iteration_is_shown_or_a_proposal_waits() {
    let mut live = Live::open(BROKEN);
    select(&mut live, Code::DuplicatedPredicate);
    live.send(key('a'));
    live.settle();
    live.send(code(crossterm::event::KeyCode::Esc));
    let fx = live.send(key('a'));
    assert!(fx.is_empty());
    assert_eq!(
        live.app.notice_text(),
        Some("decide the pending proposal first (v shows it)")
    );
}

#[test]
fn e_in_the_diagnostics_pane_opens_the_editor_at_the_selected_entry() {
    let mut live = Live::open(BROKEN);
    select(&mut live, Code::UndefinedObject);
    let d = live.app.filtered_diagnostics()[live.app.diag_sel].clone();
    let line =
        pddl_forge::tui::json_lines::pointer_line(&live.app.current().unwrap().json, &d.path)
            .unwrap();
    assert!(line > 10, "{line}");
    live.send(key('e'));
    let Some(Overlay::Editor(ed)) = &live.app.overlay else {
        panic!("the editor opens")
    };
    assert_eq!(ed.area.cursor().0, line);
}
