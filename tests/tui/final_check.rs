//! The final check before deployment (the export dialog, `report.md`, `report.json`) keeps what
//! step 4 found: unused actions split into reachable-but-unneeded and unreachable (with reasons and
//! suggestions), dead conditional effects, and that all of it holds for this one problem file.

use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::{outputs, Event, Progress};
use pddl_forge::tui::app::{App, Overlay};
use pddl_forge::tui::msg::Msg;

/// `kick` is applicable and never needed; `ship` can never be applied (nothing makes a ball
/// polished); the `when(glued(b))` effect of `move` never fires.
const MODEL: &str = r#"{"domain": "rooms", "types": ["ROOM", "BALL"], "constants": [],
  "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "carry(b: BALL)", "glued(b: BALL)",
                 "polished(b: BALL)", "shipped()", "kicked(b: BALL)"],
  "actions": [
    {"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)"],
     "effects": ["not at_robby(from)", "at_robby(to)",
                 "forall(b: BALL): when(glued(b)): and(at(b, to), not at(b, from))"]},
    {"signature": "pick(b: BALL, r: ROOM)", "preconditions": ["at(b, r)", "at_robby(r)"],
     "effects": ["carry(b)", "not at(b, r)"]},
    {"signature": "drop(b: BALL, r: ROOM)", "preconditions": ["carry(b)", "at_robby(r)"],
     "effects": ["at(b, r)", "not carry(b)"]},
    {"signature": "kick(b: BALL, r: ROOM)", "preconditions": ["at(b, r)", "at_robby(r)"],
     "effects": ["kicked(b)"]},
    {"signature": "ship(r: ROOM)", "preconditions": ["at_robby(r)", "forall(b: BALL): polished(b)"],
     "effects": ["shipped()"]}
  ],
  "problem": {"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL", "b2: BALL"],
    "init": ["at_robby(rooma)", "at(b1, rooma)", "at(b2, rooma)"],
    "goal": ["forall(b: BALL): at(b, roomb)"]}}"#;

fn planned() -> App {
    let mut a = app();
    open(&mut a, MODEL);
    a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
        job: None,
        summary: step4_of(MODEL),
    }))));
    assert!(a.step4_summary().is_some());
    a
}

fn file(a: &App, name: &str) -> String {
    outputs::files(&a.run)
        .into_iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .1
}

/// The export dialog's whole check, scrolled through at 160x48.
fn dialog(a: &mut App) -> String {
    a.update(key('x'));
    assert!(matches!(a.overlay, Some(Overlay::Export { .. })));
    let mut seen = String::new();
    for _ in 0..20 {
        seen.push_str(&render(a, 160, 48));
        a.update(code(KeyCode::Down));
    }
    seen.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[test]
fn dead_conditional_effects_are_in_the_final_check() {
    let mut a = planned();
    let md = file(&a, "report.md");
    assert!(
        md.contains("- dead conditional effect: The conditional effect"),
        "{md}"
    );
    assert!(md.contains("glued(b)"), "{md}");
    let v: serde_json::Value = serde_json::from_str(&file(&a, "report.json")).unwrap();
    let dead = v["dead_conditional_effects"].as_array().expect("an array");
    assert_eq!(dead.len(), 1, "{v:#}");
    assert!(
        dead[0]["path"].as_str().unwrap().starts_with("/actions/0/"),
        "{v:#}"
    );
    assert!(!dead[0]["suggestion"].as_str().unwrap().is_empty(), "{v:#}");
    assert!(dialog(&mut a).contains("dead conditional effect:"));
}

#[test]
fn unreachable_actions_come_with_reason_and_suggestion() {
    let mut a = planned();
    let md = file(&a, "report.md");
    let line = md
        .lines()
        .find(|l| l.starts_with("- unreachable (never applicable) action: ship"))
        .unwrap_or_else(|| panic!("{md}"));
    assert!(
        line.contains(" — why: ") && line.contains(" — to do: "),
        "{line}"
    );
    assert!(line.chars().count() <= 80 + 2 * 160, "bounded: {line}");
    let v: serde_json::Value = serde_json::from_str(&file(&a, "report.json")).unwrap();
    let u = &v["unreachable_actions"];
    assert_eq!(u.as_array().map(Vec::len), Some(1), "{v:#}");
    assert_eq!(u[0]["action"], "ship");
    assert!(
        u[0]["reason"].as_str().unwrap().contains("polished"),
        "{v:#}"
    );
    assert!(!u[0]["suggestion"].as_str().unwrap().is_empty(), "{v:#}");
    let d = dialog(&mut a);
    assert!(
        d.contains("unreachable (never applicable) action: ship — why:"),
        "{d}"
    );
}

#[test]
fn unused_actions_are_split_into_reachable_and_unreachable() {
    let mut a = planned();
    let md = file(&a, "report.md");
    assert!(
        md.contains("- reachable but not needed by this plan: kick\n"),
        "{md}"
    );
    let v: serde_json::Value = serde_json::from_str(&file(&a, "report.json")).unwrap();
    assert_eq!(
        v["reachable_unused_actions"],
        serde_json::json!(["kick"]),
        "{v:#}"
    );
    assert_eq!(
        v["unused_actions"],
        serde_json::json!(["kick", "ship"]),
        "{v:#}"
    );
    // At 80x24 the longer check scrolls: the destination field and the keys stay visible.
    a.update(key('x'));
    let small = render(&a, 80, 24);
    assert!(
        small.contains("Enter export") && small.contains("/tmp/pddl-forge-export"),
        "{small}"
    );
    a.update(code(KeyCode::Esc));
    let d = dialog(&mut a);
    assert!(
        d.contains("reachable but not needed by this plan: kick"),
        "{d}"
    );
    assert!(
        d.contains("unreachable (never applicable) action: ship"),
        "{d}"
    );
}

#[test]
fn the_findings_say_once_they_hold_for_this_problem_file() {
    let mut a = planned();
    let md = file(&a, "report.md");
    assert_eq!(
        md.matches("hold for this problem file only").count(),
        1,
        "{md}"
    );
    let v: serde_json::Value = serde_json::from_str(&file(&a, "report.json")).unwrap();
    assert!(v["findings_scope"]
        .as_str()
        .unwrap()
        .contains("this problem file only"));
    assert!(dialog(&mut a).contains("hold for this problem file only"));
    // Without step 4 on the final model the new fields are null, the schema unchanged.
    let mut b = app();
    open(&mut b, MODEL);
    let v: serde_json::Value = serde_json::from_str(&file(&b, "report.json")).unwrap();
    assert_eq!(v["schema_version"], 1);
    for k in [
        "reachable_unused_actions",
        "unreachable_actions",
        "dead_conditional_effects",
        "findings_scope",
    ] {
        assert!(
            v.get(k).is_some_and(serde_json::Value::is_null),
            "{k}: {v:#}"
        );
    }
}
