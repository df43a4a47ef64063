//! The TUI driven through `App::update` alone — synthetic keys and canned engine messages, no
//! terminal, no network: start screen, review, automatic mode, timeline, diagnostics, step 4,
//! export, quit, help and mouse.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::tui_support;
use crate::util;
use crossterm::event::{KeyCode, KeyModifiers, MouseButton, MouseEvent, MouseEventKind};
use pddl_forge::diagnostic::Severity;
use pddl_forge::pipeline::scenario::SCENARIOS;
use pddl_forge::pipeline::{Command, Decision, Pending, Progress};
use pddl_forge::tui::app::{Filter, InputPurpose, Overlay, Pane, Screen};
use pddl_forge::tui::editor::EditTarget;
use pddl_forge::tui::keymap::BINDINGS;
use pddl_forge::tui::msg::{Effect, ExportError, Msg};
use ratatui::layout::Rect;
use tui_support::*;

// ---------- start screen ----------

#[test]
fn enter_on_a_scenario_starts_it() {
    let mut a = app();
    assert_eq!(a.screen, Screen::Start);
    let fx = a.update(code(KeyCode::Enter));
    assert_eq!(
        fx,
        vec![Effect::StartRun {
            goal: SCENARIOS[0].goal.to_string(),
            scenario: Some(SCENARIOS[0].name.to_string()),
        }]
    );
    assert_eq!(a.screen, Screen::Main);
    assert!(a.session.running());
}

#[test]
fn down_then_enter_starts_the_second_scenario() {
    let mut a = app();
    assert!(a.update(code(KeyCode::Down)).is_empty());
    assert_eq!(a.start_sel, 1);
    let fx = a.update(code(KeyCode::Enter));
    assert_eq!(
        fx,
        vec![Effect::StartRun {
            goal: SCENARIOS[1].goal.to_string(),
            scenario: Some(SCENARIOS[1].name.to_string()),
        }]
    );
}

#[test]
fn up_stops_at_the_first_and_down_at_the_own_goal_entry() {
    let mut a = app();
    a.update(code(KeyCode::Up));
    assert_eq!(a.start_sel, 0);
    for _ in 0..SCENARIOS.len() + 5 {
        a.update(code(KeyCode::Down));
    }
    assert_eq!(a.start_sel, SCENARIOS.len());
    // Enter on "(your own goal…)" asks for the goal instead of starting anything.
    assert!(a.update(code(KeyCode::Enter)).is_empty());
    assert!(matches!(
        a.overlay,
        Some(Overlay::Input {
            purpose: InputPurpose::Goal,
            ..
        })
    ));
}

#[test]
fn g_then_a_typed_goal_then_enter_starts_it() {
    let mut a = app();
    assert!(a.update(key('g')).is_empty());
    // An empty goal is not started.
    assert!(a.update(code(KeyCode::Enter)).is_empty());
    assert!(type_text(&mut a, "Stack three blockz").is_empty());
    a.update(code(KeyCode::Backspace));
    type_text(&mut a, "s");
    let fx = a.update(code(KeyCode::Enter));
    assert_eq!(
        fx,
        vec![Effect::StartRun {
            goal: "Stack three blocks".into(),
            scenario: None,
        }]
    );
    assert_eq!(a.screen, Screen::Main);
    assert!(a.overlay.is_none());
}

#[test]
fn esc_cancels_the_typed_goal() {
    let mut a = app();
    a.update(key('g'));
    type_text(&mut a, "abc");
    assert!(a.update(code(KeyCode::Esc)).is_empty());
    assert!(a.overlay.is_none());
    assert_eq!(a.screen, Screen::Start);
}

// ---------- review ----------

fn pending_json(a: &pddl_forge::tui::app::App) -> String {
    match &a.run.pending {
        Some(Pending::Model { current, .. }) => current.json.clone(),
        other => panic!("no pending model: {other:?}"),
    }
}

#[test]
fn the_review_overlay_opens_on_a_proposal() {
    let a = app_reviewing_step2();
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
    assert!(a.session.review_waiting());
    assert!(!pending_json(&a).is_empty());
}

#[test]
fn a_accepts() {
    let mut a = app_reviewing_step2();
    assert_eq!(
        a.update(key('a')),
        vec![Effect::Command(Command::Decide(Decision::Accept))]
    );
    assert!(a.overlay.is_none());
    assert!(!a.session.review_waiting());
}

#[test]
fn r_rejects_and_stops() {
    // `r` rejects and stops; asking again is `n` (with a note, or none).
    let mut a = app_reviewing_step2();
    assert_eq!(
        a.update(key('r')),
        vec![Effect::Command(Command::Decide(Decision::RejectAndStop))]
    );
}

#[test]
fn n_with_a_note_rejects_and_asks_again() {
    let mut a = app_reviewing_step2();
    assert!(a.update(key('n')).is_empty());
    assert!(matches!(
        a.overlay,
        Some(Overlay::Input {
            purpose: InputPurpose::Note,
            ..
        })
    ));
    assert!(type_text(&mut a, "Use UPPER case types").is_empty());
    assert_eq!(
        a.update(code(KeyCode::Enter)),
        vec![Effect::Command(Command::Decide(Decision::Reject {
            note: Some("Use UPPER case types".into()),
            ask_again: true
        }))]
    );
    assert!(!a.session.review_waiting());
}

#[test]
fn esc_in_the_note_goes_back_to_the_review() {
    let mut a = app_reviewing_step2();
    a.update(key('n'));
    type_text(&mut a, "x");
    assert!(a.update(code(KeyCode::Esc)).is_empty());
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
    assert!(a.session.review_waiting());
}

#[test]
fn esc_hides_the_review_and_v_brings_it_back() {
    let mut a = app_reviewing_step2();
    assert!(a.update(code(KeyCode::Esc)).is_empty());
    assert!(a.overlay.is_none());
    assert!(
        a.session.review_waiting(),
        "hiding the overlay is no decision"
    );
    a.update(key('v'));
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
}

#[test]
fn e_edits_the_proposal_and_only_a_parsing_edit_is_submitted() {
    let mut a = app_reviewing_step2();
    let original = pending_json(&a);
    assert!(a.update(key('e')).is_empty());
    match &a.overlay {
        Some(Overlay::Editor(ed)) => {
            assert_eq!(ed.target, EditTarget::Proposal);
            assert_eq!(ed.text().trim_end(), original.trim_end());
            assert!(ed.parses);
        }
        other => panic!("no editor: {other:?}"),
    }
    // A stray quote at the start of the second line: the JSON no longer parses.
    a.update(code(KeyCode::Down));
    type_text(&mut a, "\"");
    match &a.overlay {
        Some(Overlay::Editor(ed)) => assert!(!ed.parses, "{:?}", ed.text()),
        other => panic!("no editor: {other:?}"),
    }
    assert!(
        a.update(ctrl('s')).is_empty(),
        "a broken edit was submitted"
    );
    match &a.overlay {
        Some(Overlay::Editor(ed)) => assert!(ed.message.is_some()),
        other => panic!("the editor closed: {other:?}"),
    }
    assert!(a.session.review_waiting());
    // Undo the damage and make a harmless edit (indentation): it is submitted as typed.
    a.update(code(KeyCode::Backspace));
    type_text(&mut a, " ");
    let fx = a.update(ctrl('s'));
    let [Effect::Command(Command::Decide(Decision::Replace(text)))] = fx.as_slice() else {
        panic!("expected a Replace decision, got {fx:?}");
    };
    let mut expected: Vec<String> = original.lines().map(str::to_string).collect();
    expected[1].insert(0, ' ');
    assert_eq!(text.lines().collect::<Vec<_>>(), expected);
    assert!(pddl_forge::model::read_model(text).model.is_some());
    assert!(!a.session.review_waiting());
    assert!(a.overlay.is_none());
}

#[test]
fn esc_in_the_proposal_editor_returns_to_the_review() {
    let mut a = app_reviewing_step2();
    a.update(key('e'));
    assert!(a.update(code(KeyCode::Esc)).is_empty());
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
}

#[test]
fn the_step_1_plan_is_reviewed_and_edited_as_text() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    session_started(&mut a);
    let ev = gripper_events();
    let i = nth(ev, 0, |e| {
        matches!(e, pddl_forge::pipeline::Event::PlanTextProposed { .. })
    });
    feed(&mut a, &ev[..=i]);
    a.update(Msg::Engine(Progress::ReviewRequested));
    let Some(Pending::PlanText(plan)) = a.run.pending.clone() else {
        panic!("{:?}", a.run.pending);
    };
    let screen = render(&a, 160, 48);
    assert!(screen.contains("Step 1 textual plan"), "{screen}");
    a.update(key('e'));
    match &a.overlay {
        Some(Overlay::Editor(ed)) => assert_eq!(ed.target, EditTarget::PlanText),
        other => panic!("{other:?}"),
    }
    type_text(&mut a, "Note: ");
    let fx = a.update(ctrl('s'));
    let [Effect::Command(Command::Decide(Decision::Replace(text)))] = fx.as_slice() else {
        panic!("{fx:?}");
    };
    assert_eq!(text.trim_end(), format!("Note: {}", plan.trim_end()));
}

#[test]
fn shift_r_refuses_to_roll_back_while_a_review_waits() {
    // Proposals 0 and 1 accepted, 2 waiting: `[` steps back from the current model (1) to 0.
    // `R` used to reject proposal 2 for the human and send a new LLM request; it now says what to
    // do and sends nothing.
    let ev = gripper_events();
    let p2 = nth(ev, 2, is_model_proposed);
    let mut a = app_reviewing_step2();
    a.update(key('a'));
    feed(&mut a, &ev[nth(ev, 0, is_model_proposed) + 1..=p2]);
    a.update(Msg::Engine(Progress::ReviewRequested));
    a.update(code(KeyCode::Esc));
    assert_eq!(a.current().unwrap().at, 1);
    a.update(key('['));
    assert_eq!(a.view_iter, Some(0));
    assert!(a.update(key('R')).is_empty(), "nothing is sent");
    assert!(a.session.review_waiting(), "the proposal still waits");
    assert_eq!(a.view_iter, Some(0));
    let said = &a.messages.last().unwrap().text;
    assert!(said.contains("waits for your review"), "{said}");
}

#[test]
fn run_ended_hands_the_model_to_the_user() {
    let a = app_after_run();
    assert!(!a.session.running());
    assert_eq!(a.current().map(|c| c.errors()), Some(0));
    // The engine in human mode stays, idle: nothing failed.
    assert!(a.session.engine_open());
    assert_eq!(a.failure, None);
}

// ---------- automatic mode ----------

#[test]
fn automatic_mode_accepts_at_once_and_asks_again_when_off() {
    let ev = gripper_events();
    let p0 = nth(ev, 0, is_model_proposed);
    let p1 = nth(ev, 1, is_model_proposed);
    let p2 = nth(ev, 2, is_model_proposed);
    let mut a = app_reviewing_step2();
    assert_eq!(
        a.update(key('a')),
        vec![Effect::Command(Command::Decide(Decision::Accept))]
    );
    // Nothing waits: turning automatic mode on decides nothing.
    assert!(a.update(key('A')).is_empty());
    assert!(a.auto);
    feed(&mut a, &ev[p0 + 1..=p1]);
    assert_eq!(
        a.update(Msg::Engine(Progress::ReviewRequested)),
        vec![Effect::Command(Command::Decide(Decision::Accept))]
    );
    assert!(a.overlay.is_none());
    assert!(!a.session.review_waiting());
    // Off again: the next proposal is reviewed by the human.
    assert!(a.update(key('A')).is_empty());
    assert!(!a.auto);
    feed(&mut a, &ev[p1 + 1..=p2]);
    assert!(a.update(Msg::Engine(Progress::ReviewRequested)).is_empty());
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
    assert!(a.session.review_waiting());
}

#[test]
fn a_in_the_review_switches_to_automatic_and_accepts_the_waiting_one() {
    let mut a = app_reviewing_step2();
    assert_eq!(
        a.update(key('A')),
        vec![Effect::Command(Command::Decide(Decision::Accept))]
    );
    assert!(a.auto);
    assert!(a.overlay.is_none());
    assert!(!a.session.review_waiting());
}

// ---------- iteration timeline ----------

#[test]
fn brackets_step_through_the_iterations_and_the_model_pane_follows() {
    let mut a = app_after_run();
    let n = a.run.timeline.len();
    assert!(
        n >= 3,
        "the gripper run has step 2 and two corrections: {n}"
    );
    assert_eq!(a.view_iter, None);
    let latest = a.shown_json().unwrap().to_string();
    a.update(key('['));
    assert_eq!(a.view_iter, Some(n - 2));
    a.update(key('['));
    a.update(key('['));
    a.update(key('['));
    assert_eq!(a.view_iter, Some(0), "[ stops at the first iteration");
    let first = a.run.timeline[0].json.clone().unwrap();
    assert_eq!(a.shown_json(), Some(first.as_str()));
    assert_ne!(first, latest);
    assert_eq!(
        a.shown_diagnostics().len(),
        a.run.timeline[0].diagnostics.len()
    );
    // The pane shows the iteration's JSON: a line only the first iteration has is on screen.
    let screen = render(&a, 160, 60);
    assert!(screen.contains("(iteration 0 of"), "{screen}");
    let only_first = first
        .lines()
        .find(|l| !latest.lines().any(|m| m == *l) && l.trim().len() > 8)
        .expect("the first iteration differs from the last")
        .trim();
    assert!(screen.contains(only_first), "{only_first}\n{screen}");
    for _ in 0..n {
        a.update(key(']'));
    }
    assert_eq!(a.view_iter, None, "] past the end is the latest again");
    a.update(key('['));
    a.update(key('L'));
    assert_eq!(a.view_iter, None);
}

#[test]
fn brackets_without_iterations_say_so() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    a.update(key('['));
    assert_eq!(a.view_iter, None);
    assert_eq!(a.notice_text(), Some("no iterations yet"));
}

// ---------- diagnostics ----------

#[test]
fn the_filter_cycles_all_errors_warnings() {
    let mut a = app();
    open(&mut a, &broken_with_warnings());
    a.update(key('3'));
    assert_eq!(a.focus, Pane::Diagnostics);
    let all = a.filtered_diagnostics().len();
    let errors = a
        .shown_diagnostics()
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .count();
    assert!(errors > 0 && all > errors, "{all} {errors}");
    a.update(key('f'));
    assert_eq!(a.filter, Filter::Errors);
    assert_eq!(a.filtered_diagnostics().len(), errors);
    a.update(key('f'));
    assert_eq!(a.filter, Filter::Warnings);
    assert_eq!(a.filtered_diagnostics().len(), all - errors);
    assert!(a
        .filtered_diagnostics()
        .iter()
        .all(|d| d.severity != Severity::Error));
    a.update(key('f'));
    assert_eq!(a.filter, Filter::All);
    assert_eq!(a.filtered_diagnostics().len(), all);
}

#[test]
fn errors_come_before_warnings_and_j_walks_down_the_screen() {
    // 'Duplicated Object' (a warning) sorts before every error kind by name; the errors still
    // come first, and the selection moves through the diagnostics in the order drawn.
    let mut a = app();
    open(&mut a, &broken_with_warnings());
    a.update(key('3'));
    let shown: Vec<_> = a.filtered_diagnostics().into_iter().cloned().collect();
    let first_warning = shown.iter().position(|d| !d.is_error()).unwrap();
    assert!(shown[..first_warning].iter().all(|d| d.is_error()));
    assert!(shown[first_warning..].iter().all(|d| !d.is_error()));
    assert!(shown[first_warning..]
        .iter()
        .any(|d| shown[..first_warning].iter().all(|e| e.kind() > d.kind())));
    let mut last_row = 0;
    for d in &shown {
        let screen = render(&a, 200, 200);
        let head = format!("▶ {} {}", d.severity, d.location());
        let row = screen
            .lines()
            .position(|l| l.contains(&head))
            .unwrap_or_else(|| panic!("{head} is not the selected row:\n{screen}"));
        assert!(row >= last_row, "the selection moved up to {}", d.message);
        last_row = row;
        a.update(key('j'));
    }
}

#[test]
fn enter_jumps_to_the_diagnostics_place_in_the_model() {
    let mut a = app();
    open(&mut a, BROKEN);
    a.update(key('3'));
    let target = a
        .filtered_diagnostics()
        .iter()
        .position(|d| d.path.ends_with("/signature"))
        .expect("a diagnostic on an action signature");
    for _ in 0..target {
        a.update(key('j'));
    }
    assert_eq!(a.diag_sel, target);
    let d = a.filtered_diagnostics()[target].clone();
    a.update(code(KeyCode::Enter));
    assert_eq!(a.focus, Pane::Model);
    let line = a.highlight_line.expect("a highlighted line");
    let text = a
        .shown_json()
        .unwrap()
        .lines()
        .nth(line)
        .unwrap()
        .to_string();
    assert!(
        text.contains("\"signature\""),
        "{d:?} -> line {line}: {text}"
    );
    // The highlighted line is scrolled into view.
    assert!(a.scroll[Pane::Model.index()] as usize <= line);
    // Moving the selection clears the highlight.
    a.update(key('3'));
    a.update(key('j'));
    assert_eq!(a.highlight_line, None);
}

#[test]
fn selection_stays_within_the_list() {
    let mut a = app();
    open(&mut a, BROKEN);
    a.update(key('3'));
    let n = a.filtered_diagnostics().len();
    a.update(code(KeyCode::Up));
    assert_eq!(a.diag_sel, 0);
    a.update(code(KeyCode::End));
    assert_eq!(a.diag_sel, n - 1);
    a.update(key('j'));
    assert_eq!(a.diag_sel, n - 1);
}

#[test]
fn shift_f_asks_the_engine_for_repairs_and_reviews_them() {
    let mut live = Live::open(BROKEN);
    let before = live.app.current().unwrap().errors();
    live.send(key('3'));
    let fx = live.send(key('F'));
    assert_eq!(fx, vec![Effect::Command(Command::Repair)]);
    // The repairs come back as a proposal to review, like any other (the same path as --repairs).
    live.settle();
    assert!(live.app.session.review_waiting());
    assert!(matches!(live.app.overlay, Some(Overlay::Review { .. })));
    assert!(matches!(
        live.app.run.pending,
        Some(Pending::Model {
            origin: pddl_forge::pipeline::Origin::Repair,
            ..
        })
    ));
    live.send(key('a'));
    live.settle();
    let after = live.app.current().unwrap().errors();
    assert!(after < before, "{before} -> {after}");
    // The repaired model is re-checked: its diagnostics are those of its JSON.
    let cur = live.app.current().unwrap();
    let (_, diags) = pddl_forge::check::read_and_check(&cur.json);
    assert_eq!(diags, cur.diagnostics);
    let (dir, app) = live.quit();
    assert_eq!(
        pddl_forge::pipeline::Engine::recorded(&dir).unwrap(),
        app.run
    );
}

#[test]
fn shift_f_on_a_clean_model_says_nothing_applies() {
    let mut live = Live::open(CLEAN);
    live.send(key('3'));
    live.send(key('F'));
    live.until(|p| matches!(p, Progress::Notice(_)));
    assert_eq!(
        live.app.notice_text(),
        Some("no deterministic repair applies")
    );
}

// ---------- step 4 ----------

#[test]
fn p_runs_step_4_and_its_result_is_shown_for_its_model() {
    let mut live = Live::open(CLEAN);
    let fx = live.send(key('p'));
    assert_eq!(
        fx,
        vec![Effect::RunStep4 {
            fast_downward: false
        }]
    );
    assert_eq!(live.app.focus, Pane::Step4);
    live.planned();
    let summary = live
        .app
        .step4_summary()
        .cloned()
        .expect("a result for the current model");
    assert_eq!(summary.status, pddl_forge::plan::Status::Solved);
    assert_eq!(
        summary.fingerprint.as_ref(),
        Some(&live.app.current().unwrap().fingerprint)
    );
    let screen = render(&live.app, 160, 48);
    assert!(screen.contains(&summary.plan[0]), "{screen}");
    assert!(screen.contains("Step 4 on iteration 0"), "{screen}");
}

/// Two round balls to pack; `done` is derived (every ball packed), `loose` too (not packed);
/// `round` is static.
const PACKING: &str = r#"{"domain": "packing", "types": ["BALL"], "constants": [],
  "predicates": ["packed(b: BALL)", "loose(b: BALL)", "done()", "round(b: BALL)"],
  "derived": [{"signature": "loose(b: BALL)", "formula": "not packed(b)"},
              {"signature": "done()", "formula": "forall(b: BALL): not loose(b)"}],
  "actions": [{"signature": "pack(b: BALL)", "preconditions": ["loose(b)", "round(b)"], "effects": ["packed(b)"]}],
  "problem": {"name": "p", "objects": ["b1: BALL", "b2: BALL"], "init": ["round(b1)", "round(b2)"],
    "goal": ["done"]}}"#;

#[test]
fn stepping_through_a_plan_shows_each_steps_changes_the_derived_and_the_static_atoms() {
    let mut live = Live::open(PACKING);
    live.send(key('p'));
    live.planned();
    assert_eq!(live.app.step4_summary().unwrap().plan.len(), 2);
    live.send(code(KeyCode::Right));
    live.send(code(KeyCode::Left));
    let at = |live: &Live| render(&live.app, 160, 48);
    let initial = at(&live);
    assert!(
        initial.contains("derived: loose(b1)  loose(b2)") && !initial.contains("changes:"),
        "{initial}"
    );
    live.send(code(KeyCode::Right));
    live.send(code(KeyCode::Right));
    let last = at(&live);
    let step = &live.app.step4_summary().unwrap().plan[1];
    let ball = if step.contains("b1") { "b1" } else { "b2" };
    assert!(
        last.contains(&format!("changes: +packed({ball})"))
            && last.contains("derived: done()")
            && last.contains("state after step 2: packed(b1)  packed(b2) ")
            && last.contains("static (no action changes them): round(b1)  round(b2)"),
        "{last}"
    );
}

#[test]
fn a_step_4_that_did_not_finish_says_why_once_and_no_made_up_time() {
    use pddl_forge::pipeline::{Event, PlanSummary};
    let shown = |message: &str, seconds: f64, interrupted: bool| {
        let mut a = app();
        open(&mut a, CLEAN);
        let summary = PlanSummary {
            planner: pddl_forge::planner_kind::PlannerKind::Builtin,
            status: pddl_forge::plan::Status::Cancelled,
            message: message.into(),
            verdict_text: format!("step 4 did not finish: {message}"),
            fingerprint: Some(a.current().unwrap().fingerprint.clone()),
            seconds,
            interrupted,
            ..PlanSummary::default()
        };
        a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
            job: None,
            summary,
        }))));
        a.update(key('4'));
        render(&a, 160, 48)
    };
    let cancelled = shown("cancelled", 2.5, false);
    assert!(!cancelled.contains("built-in: cancelled"), "{cancelled}");
    assert!(cancelled.contains("built-in ran 2.500 s"), "{cancelled}");
    let why = "interrupted: the session stopped while step 4 ran";
    let interrupted = shown(why, 0.0, true);
    assert!(
        !interrupted.contains(&format!("built-in: {why}")),
        "{interrupted}"
    );
    assert!(
        interrupted.contains("how long it ran is not known") && !interrupted.contains("0.000 s"),
        "{interrupted}"
    );
}

#[test]
fn the_step_4_pane_says_whether_the_goal_is_proved_reachable_unreachable_or_unknown() {
    use pddl_forge::pipeline::{Event, PlanSummary};
    use pddl_forge::plan::Status;
    let shown = |status: Status, verdict: pddl_forge::plan::Verdict| {
        let mut a = app();
        open(&mut a, CLEAN);
        let summary = PlanSummary {
            planner: pddl_forge::planner_kind::PlannerKind::Builtin,
            status,
            message: "time limit of 1.000 s reached".into(),
            verdict: Some(verdict),
            verdict_text: "every goal is reachable when delete effects are ignored".into(),
            // What an older journal wrote after any run without a plan.
            goal_reachable: Some(false),
            fingerprint: Some(a.current().unwrap().fingerprint.clone()),
            ..PlanSummary::default()
        };
        a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
            job: None,
            summary,
        }))));
        a.update(key('4'));
        render(&a, 160, 48)
    };
    let limit = shown(
        Status::TimeLimit,
        pddl_forge::plan::Verdict::RelaxedReachable,
    );
    assert!(limit.contains("goal: unknown (timeout"), "{limit}");
    assert!(!limit.contains("unreachable"), "{limit}");
    let proved = shown(
        Status::Unsolvable,
        pddl_forge::plan::Verdict::RelaxedReachable,
    );
    assert!(proved.contains("goal: unreachable (proved"), "{proved}");
}

#[test]
fn p_again_cancels_the_running_step_4_and_esc_cancels_too() {
    // A model whose grounding takes long, so step 4 is still running when the keys arrive.
    let mut live = Live::open(&util::heavy_gripper());
    live.send(key('p'));
    live.until(|p| matches!(p, Progress::Event(e) if matches!(**e, pddl_forge::pipeline::Event::Step4Started { .. })));
    assert!(live.app.run.step4_running.is_some());
    let screen = render(&live.app, 100, 30);
    assert!(screen.contains("Esc cancels"), "{screen}");
    live.send(key('p'));
    live.planned();
    assert_eq!(
        live.app.run.step4.as_ref().unwrap().status,
        pddl_forge::plan::Status::Cancelled
    );
    live.until(|p| matches!(p, Progress::Event(e) if matches!(**e, pddl_forge::pipeline::Event::Step4Started { .. })));
    assert_eq!(
        live.send(code(KeyCode::Esc)),
        vec![Effect::Command(Command::CancelStep4)]
    );
    live.planned();
    assert!(live.app.run.step4_running.is_none());
    // Nothing runs now: Esc has nothing to cancel.
    assert!(live.send(code(KeyCode::Esc)).is_empty());
    assert_eq!(live.app.notice_text(), Some("step 4 is not running"));
    let (dir, app) = live.quit();
    assert_eq!(
        pddl_forge::pipeline::Engine::recorded(&dir).unwrap(),
        app.run
    );
}

#[test]
fn quit_stops_the_engine_whatever_runs() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(key('p'));
    assert_eq!(a.update(key('q')), vec![Effect::CancelRun, Effect::Quit]);
    assert!(a.quit);
}

#[test]
fn step_4_needs_a_consistent_model() {
    let mut a = app();
    open(&mut a, BROKEN);
    assert!(a.update(key('p')).is_empty());
    assert!(a.notice_text().unwrap_or_default().contains("error(s)"));
}

#[test]
fn fast_downward_is_refused_when_not_found() {
    let mut a = app();
    open(&mut a, CLEAN);
    assert!(a.update(key('P')).is_empty());
    assert!(a
        .notice_text()
        .unwrap_or_default()
        .contains("Fast Downward"));
}

// ---------- verdicts are bound to their model ----------

#[test]
fn after_a_roll_back_no_screen_shows_the_older_verdict() {
    let mut live = Live::finished("tyreworld");
    live.send(Msg::Resized(100, 30));
    assert!(live.app.step4_summary().is_some());
    let final_at = live.app.current().unwrap().at;
    // `[` to the previous iteration (2 errors), `R` rolls back to it — after asking, since the
    // session directory's plan and PDDL of the final model would go.
    live.send(key('['));
    assert!(live.send(key('R')).is_empty());
    assert!(matches!(
        live.app.overlay,
        Some(Overlay::ConfirmRollBack { .. })
    ));
    let fx = live.send(key('y'));
    assert_eq!(
        fx,
        vec![Effect::Command(Command::RollBack { to: final_at - 1 })]
    );
    live.settle();
    assert_eq!(live.app.current().unwrap().at, final_at - 1);
    assert!(
        live.app.step4_summary().is_none(),
        "no verdict for this model"
    );
    assert_eq!(
        live.app.run.step4_staleness().unwrap(),
        format!(
            "step 4 ran on iteration {final_at}; the current model is iteration {}",
            final_at - 1
        )
    );
    let screen = render(&live.app, 100, 30);
    assert!(
        screen.contains(&format!("step 4 ran on iteration {final_at};")),
        "the step-4 pane says so:\n{screen}"
    );
    assert!(!screen.contains("verdict:"), "{screen}");
    assert!(
        screen.contains("step 4 stale"),
        "the status line says so:\n{screen}"
    );
    // The final check says it too, and export writes no plan.
    live.send(key('x'));
    let screen = render(&live.app, 100, 30);
    assert!(
        screen.contains("plan.txt: the model has 2 error(s)"),
        "{screen}"
    );
    let out = tempfile::tempdir().unwrap();
    if let Some(Overlay::Export { dir, .. }) = &mut live.app.overlay {
        *dir = out.path().display().to_string();
    }
    live.send(code(KeyCode::Enter));
    live.until(|p| matches!(p, Progress::Exported(_)));
    assert!(out.path().join("report.md").exists());
    assert!(!out.path().join("plan.txt").exists());
    let md = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    assert!(!md.contains("valid for this problem"), "{md}");
    // Quit and resume: the same state, roll back and export included.
    let (dir, app) = live.quit();
    let recorded = pddl_forge::pipeline::Engine::recorded(&dir).unwrap();
    assert_eq!(recorded, app.run);
    assert_eq!(recorded.exports.len(), 1);
    assert_eq!(recorded.current.as_ref().unwrap().at, final_at - 1);
}

#[test]
fn an_edit_after_the_run_is_journaled_and_makes_step_4_stale() {
    let mut live = Live::finished("gripper");
    live.send(key('e'));
    assert!(matches!(live.app.overlay, Some(Overlay::Editor(_))));
    // Rename the domain in the editor and submit.
    if let Some(Overlay::Editor(ed)) = &live.app.overlay {
        assert!(ed.text().contains("\"domain\": \"gripper\""));
    }
    let edited = live
        .app
        .current()
        .unwrap()
        .json
        .replacen("\"gripper\"", "\"gripper-edited\"", 1);
    live.app.overlay = Some(Overlay::Editor(Box::new(
        pddl_forge::tui::editor::Editor::new(EditTarget::Model, &edited),
    )));
    let fx = live.send(ctrl('s'));
    assert_eq!(fx, vec![Effect::Command(Command::Edit(edited))]);
    live.settle();
    assert_eq!(live.app.current().unwrap().model.domain, "gripper-edited");
    assert!(live.app.run.step4_stale());
    let (dir, app) = live.quit();
    assert_eq!(
        pddl_forge::pipeline::Engine::recorded(&dir).unwrap(),
        app.run
    );
}

#[test]
fn right_steps_through_the_plan_with_the_state_after_each_action() {
    let mut live = Live::open(CLEAN);
    live.send(key('p'));
    live.planned();
    let (_, mut a) = live.quit();
    let summary = a.step4_summary().cloned().unwrap();
    let n = summary.plan.len();
    assert!(n >= 3, "{summary:?}");
    assert!(a.trace().is_none());
    step(&mut a, code(KeyCode::Right));
    assert_eq!(a.plan_step, 1);
    let trace = a.trace().cloned().expect("a trace after one step");
    assert_eq!(trace.len(), n + 1, "the initial state and one per step");
    // The first step is a pick or a move: either way the state after it differs from the initial.
    assert_ne!(trace.state(0).unwrap(), trace.state(1).unwrap());
    let screen = render(&a, 160, 48);
    assert!(screen.contains("state after step 1"), "{screen}");
    for _ in 0..n + 3 {
        a.update(code(KeyCode::Right));
    }
    assert_eq!(a.plan_step, n, "→ stops at the last step");
    // The final state satisfies the goal.
    for g in ["at(ball1, roomb)", "at(ball2, roomb)", "at(ball3, roomb)"] {
        assert!(
            !trace.state(0).unwrap().iter().any(|f| f == g),
            "{g} already initially"
        );
        assert!(
            trace.state(n).unwrap().iter().any(|f| f == g),
            "{g} not in {:?}",
            trace.state(n).unwrap()
        );
    }
    a.update(code(KeyCode::Left));
    assert_eq!(a.plan_step, n - 1);
}

/// The step-4 pane's inner text at 80x24: the bottom-right quarter, between its borders.
fn step4_pane_80x24(a: &pddl_forge::tui::app::App) -> String {
    render(a, 80, 24)
        .lines()
        .skip(12)
        .take(11)
        .map(|l| l.chars().skip(44).collect::<String>())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_selected_plan_step_stays_visible_at_80x24() {
    let mut a = app_after_run();
    a.update(Msg::Resized(80, 24));
    a.update(key('4'));
    let n = a.step4_summary().unwrap().plan.len();
    assert!(n >= 8, "a plan longer than the pane: {n}");
    let marker = |k: usize| format!("▶{k:>3} ");
    for k in 1..=n {
        step(&mut a, code(KeyCode::Right));
        assert_eq!(a.plan_step, k);
        let pane = step4_pane_80x24(&a);
        assert!(pane.contains(&marker(k)), "step {k} not shown:\n{pane}");
        assert!(pane.contains(&format!("state after step {k}:")), "{pane}");
    }
    // ↑ Home and End scroll freely with a step selected (the whole pane is reachable)...
    a.update(code(KeyCode::Home));
    assert!(step4_pane_80x24(&a).contains("verdict:"));
    a.update(code(KeyCode::End));
    assert!(step4_pane_80x24(&a).contains(&format!("state after step {n}:")));
    for _ in 0..20 {
        a.update(code(KeyCode::Up));
    }
    assert!(step4_pane_80x24(&a).contains("verdict:"));
    // ...and stepping brings the selected step into view again.
    for k in (1..n).rev() {
        a.update(code(KeyCode::Left));
        let pane = step4_pane_80x24(&a);
        assert!(
            pane.contains(&marker(k)),
            "step {k} not shown going back:\n{pane}"
        );
    }
    // Before step 1: the initial state.
    a.update(code(KeyCode::Left));
    assert_eq!(a.plan_step, 0);
    let pane = step4_pane_80x24(&a);
    assert!(pane.contains("▶  0 (initial state)"), "{pane}");
    assert!(pane.contains("initial state: "), "{pane}");
    a.update(code(KeyCode::Home));
    assert!(step4_pane_80x24(&a).contains("verdict:"));
}

#[test]
fn a_step_selected_in_a_big_terminal_stays_visible_after_shrinking_it() {
    let mut a = app_after_run();
    a.update(Msg::Resized(160, 48));
    a.update(key('4'));
    let n = a.step4_summary().unwrap().plan.len();
    for _ in 0..n - 1 {
        step(&mut a, code(KeyCode::Right));
    }
    a.update(Msg::Resized(80, 24));
    let pane = step4_pane_80x24(&a);
    assert!(pane.contains(&format!("▶{:>3} ", n - 1)), "{pane}");
    // The scroll kept in the app is what is shown: one ↓ moves on from there by one row (the
    // step and what it changed are taller than the pane here), not from another place.
    let rows = |a: &pddl_forge::tui::app::App| -> Vec<String> {
        let pane = step4_pane_80x24(a);
        let lines: Vec<&str> = pane.lines().collect();
        lines[1..lines.len() - 1]
            .iter()
            .map(|l| l.to_string())
            .collect()
    };
    let (before, shown) = (a.scroll[3], rows(&a));
    a.update(code(KeyCode::Down));
    assert_eq!(a.scroll[3], before + 1);
    assert_eq!(rows(&a)[..shown.len() - 1], shown[1..]);
}

// ---------- export ----------

fn live_ready_to_export() -> Live {
    let mut live = Live::open(CLEAN);
    live.send(key('p'));
    live.planned();
    live
}

fn export_to(live: &mut Live, dir: &std::path::Path) {
    if let Some(Overlay::Export { dir: d, .. }) = &mut live.app.overlay {
        *d = dir.display().to_string();
    }
}

#[test]
fn x_then_enter_exports_every_file() {
    let mut live = live_ready_to_export();
    assert!(live.send(key('x')).is_empty());
    assert!(matches!(live.app.overlay, Some(Overlay::Export { .. })));
    let out = tempfile::tempdir().unwrap();
    export_to(&mut live, &out.path().join("out"));
    let fx = live.send(code(KeyCode::Enter));
    assert_eq!(
        fx,
        vec![Effect::Command(Command::Export {
            dir: out.path().join("out"),
            overwrite: false
        })]
    );
    live.until(|p| matches!(p, Progress::Exported(_)));
    assert!(live.app.overlay.is_none());
    let read = |n: &str| std::fs::read_to_string(out.path().join("out").join(n)).unwrap();
    assert!(read("domain.pddl").contains("(define (domain gripper"));
    assert!(read("problem.pddl").contains("gripper-3-balls"));
    assert!(read("plan.txt").contains("; cost ="));
    assert!(read("report.md").starts_with("# pddl-forge report: gripper"));
    assert!(read("report.json").contains("\"action_count\""));
    assert_eq!(read("model.json"), live.app.current().unwrap().json);
    assert!(live
        .app
        .notice_text()
        .unwrap_or_default()
        .starts_with("exported to"));
}

#[test]
fn an_existing_export_asks_and_y_overwrites() {
    let mut live = live_ready_to_export();
    let out = tempfile::tempdir().unwrap();
    std::fs::write(out.path().join("plan.txt"), "mine").unwrap();
    live.send(key('x'));
    export_to(&mut live, out.path());
    live.send(code(KeyCode::Enter));
    live.until(|p| matches!(p, Progress::Exported(_)));
    match &live.app.overlay {
        Some(Overlay::Export { exists, .. }) => assert_eq!(exists, &vec!["plan.txt".to_string()]),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        std::fs::read_to_string(out.path().join("plan.txt")).unwrap(),
        "mine",
        "nothing is touched before the answer"
    );
    let screen = render(&live.app, 120, 40);
    assert!(
        screen.contains("These files exist: plan.txt. Overwrite?"),
        "{screen}"
    );
    let fx = live.send(key('y'));
    assert!(
        matches!(
            fx.as_slice(),
            [Effect::Command(Command::Export {
                overwrite: true,
                ..
            })]
        ),
        "{fx:?}"
    );
    live.until(|p| matches!(p, Progress::Exported(_)));
    assert!(live.app.overlay.is_none());
    assert_ne!(
        std::fs::read_to_string(out.path().join("plan.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn any_other_key_on_the_overwrite_question_means_no() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(key('x'));
    a.update(code(KeyCode::Enter));
    a.update(Msg::Engine(Progress::Exported(Err(ExportError::Exists(
        vec!["model.json".into()],
    )))));
    assert!(a.update(key('n')).is_empty());
    match &a.overlay {
        Some(Overlay::Export { exists, .. }) => assert!(exists.is_empty()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_broken_model_exports_without_pddl() {
    let mut live = Live::open(BROKEN);
    live.send(key('x'));
    let out = tempfile::tempdir().unwrap();
    export_to(&mut live, out.path());
    live.send(code(KeyCode::Enter));
    live.until(|p| matches!(p, Progress::Exported(_)));
    let mut names: Vec<String> = std::fs::read_dir(out.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    // And the set's manifest, which tells a whole export from one a kill left torn.
    assert_eq!(
        names,
        vec![
            "model.json",
            "pddl-forge-export.json",
            "report.json",
            "report.md"
        ]
    );
}

#[test]
fn nothing_to_export_before_a_model() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    a.update(key('x'));
    assert!(a.overlay.is_none());
    assert_eq!(a.notice_text(), Some("nothing to export yet"));
}

// ---------- quit ----------

#[test]
fn quit_while_running_asks_first() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    assert!(a.session.running());
    assert!(a.update(key('q')).is_empty());
    assert!(matches!(a.overlay, Some(Overlay::ConfirmQuit)));
    assert!(!a.quit);
    // Any other key: stay.
    assert!(a.update(key('n')).is_empty());
    assert!(a.overlay.is_none());
    assert!(!a.quit);
    a.update(key('q'));
    assert_eq!(a.update(key('y')), vec![Effect::CancelRun, Effect::Quit]);
    assert!(a.quit);
}

#[test]
fn ctrl_c_while_running_asks_too() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    assert!(a.update(ctrl('c')).is_empty());
    assert!(matches!(a.overlay, Some(Overlay::ConfirmQuit)));
}

#[test]
fn quit_when_idle_quits_at_once() {
    let mut a = app();
    assert_eq!(a.update(key('q')), vec![Effect::CancelRun, Effect::Quit]);
    assert!(a.quit);
    let mut b = app_after_run();
    assert!(!b.session.running());
    assert_eq!(b.update(key('q')), vec![Effect::CancelRun, Effect::Quit]);
}

// ---------- help ----------

#[test]
fn help_lists_every_binding_with_its_description() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(key('?'));
    assert!(matches!(a.overlay, Some(Overlay::Help { .. })));
    // Tall enough for the whole table.
    let screen = render(&a, 120, 120);
    let mut described = 0;
    let w = BINDINGS
        .iter()
        .map(|b| b.keys.chars().count())
        .max()
        .unwrap()
        + 1;
    for b in BINDINGS.iter().filter(|b| !b.desc.is_empty()) {
        described += 1;
        let row = format!("{:<w$}{}", b.keys, b.desc);
        assert!(
            screen.contains(&row),
            "help lacks `{row}` ({:?})\n{screen}",
            b.action
        );
    }
    assert!(described > 30, "{described}");
    for ctx in [
        "Everywhere",
        "Start screen",
        "Diagnostics pane",
        "Step 4 pane",
    ] {
        assert!(screen.contains(ctx), "{ctx}");
    }
    // A binding without a description is an alias listed under the binding before it.
    for (i, b) in BINDINGS.iter().enumerate() {
        if b.desc.is_empty() {
            assert!(
                BINDINGS[..i]
                    .iter()
                    .rev()
                    .find(|p| p.context == b.context)
                    .is_some_and(|p| !p.desc.is_empty() || p.keys.is_empty()),
                "alias {:?} follows no described binding",
                b.action
            );
        }
    }
}

#[test]
fn help_scrolls_and_closes() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(key('?'));
    let top = render(&a, 100, 24);
    a.update(code(KeyCode::Down));
    a.update(code(KeyCode::Down));
    assert!(matches!(a.overlay, Some(Overlay::Help { scroll: 2 })));
    let scrolled = render(&a, 100, 24);
    assert_ne!(top, scrolled);
    assert!(a.update(code(KeyCode::Esc)).is_empty());
    assert!(a.overlay.is_none());
    assert!(!a.quit, "Esc in help does not quit");
}

// ---------- mouse ----------

fn click(col: u16, row: u16) -> Msg {
    Msg::Mouse(MouseEvent {
        kind: MouseEventKind::Down(MouseButton::Left),
        column: col,
        row,
        modifiers: KeyModifiers::NONE,
    })
}

#[test]
fn a_click_focuses_the_pane_under_it() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(Msg::Resized(160, 48));
    let rects = a.pane_rects(pddl_forge::tui::geometry::main_area((160, 48)));
    // The grid's panes (the behaviour stage is not in the grid: it takes the screen when shown).
    let grid = Pane::ALL
        .into_iter()
        .zip(rects)
        .filter(|(_, r)| r.width > 0);
    assert_eq!(grid.clone().count(), 4);
    for (pane, r) in grid.rev() {
        assert!(a
            .update(click(r.x + r.width / 2, r.y + r.height / 2))
            .is_empty());
        assert_eq!(a.focus, pane, "click in {r:?}");
        // Corners belong to the pane too.
        a.update(key('1'));
        a.update(click(r.x + r.width - 1, r.y + r.height - 1));
        assert_eq!(a.focus, pane, "corner of {r:?}");
    }
}

#[test]
fn with_the_mouse_off_a_click_does_nothing() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(Msg::Resized(160, 48));
    assert_eq!(a.update(key('m')), vec![Effect::SetMouse(false)]);
    let r = a.pane_rects(Rect::new(0, 0, 160, 47))[2];
    let before = a.focus;
    a.update(click(r.x + 2, r.y + 2));
    assert_eq!(a.focus, before);
    assert_eq!(a.update(key('m')), vec![Effect::SetMouse(true)]);
    a.update(click(r.x + 2, r.y + 2));
    assert_eq!(a.focus, Pane::Diagnostics);
}

#[test]
fn the_mouse_wheel_scrolls_the_pane_under_it() {
    let mut a = app();
    open(&mut a, BROKEN);
    a.update(Msg::Resized(160, 48));
    let r = a.pane_rects(Rect::new(0, 0, 160, 47))[Pane::Diagnostics.index()];
    a.update(Msg::Mouse(MouseEvent {
        kind: MouseEventKind::ScrollDown,
        column: r.x + 1,
        row: r.y + 1,
        modifiers: KeyModifiers::NONE,
    }));
    assert_eq!(a.focus, Pane::Diagnostics);
    assert_eq!(a.diag_sel, 3.min(a.filtered_diagnostics().len() - 1));
}

#[test]
fn the_status_line_time_stays_zero_without_a_clock() {
    // Snapshots rely on this: `elapsed` only moves on Tick with a started clock.
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(Msg::Tick(std::time::Instant::now()));
    assert_eq!(a.elapsed, std::time::Duration::ZERO);
    assert!(render(&a, 120, 30).contains("00:00"));
}

// ---------- the clock and the shell's messages ----------

#[test]
fn elapsed_time_is_the_last_tick_minus_the_start() {
    let t0 = std::time::Instant::now();
    let at = |s: u64| Msg::Tick(t0 + std::time::Duration::from_secs(s));
    let mut a = app();
    a.update(at(0));
    a.update(code(KeyCode::Enter));
    assert_eq!(a.started, Some(t0));
    a.update(at(65));
    assert_eq!(a.elapsed, std::time::Duration::from_secs(65));
    assert!(render(&a, 120, 30).contains("01:05"));
    // The run ends: the clock stops there.
    a.update(Msg::RunEnded(Box::new(Err(
        pddl_forge::pipeline::EngineError::Cancelled.into(),
    ))));
    a.update(at(200));
    assert_eq!(a.elapsed, std::time::Duration::from_secs(65));
}

#[test]
fn a_run_started_before_any_tick_is_timed_from_the_first() {
    let t0 = std::time::Instant::now();
    let mut a = app();
    a.update(code(KeyCode::Enter));
    assert_eq!(a.started, None);
    a.update(Msg::Tick(t0));
    assert_eq!(a.started, Some(t0));
    a.update(Msg::Tick(t0 + std::time::Duration::from_secs(3)));
    assert_eq!(a.elapsed, std::time::Duration::from_secs(3));
}

#[test]
fn the_start_flags_arrive_as_messages() {
    // --goal / --scenario: as Enter on the start screen.
    let mut a = app();
    let fx = a.update(Msg::StartRun {
        goal: "Stack blocks".into(),
        scenario: None,
    });
    assert_eq!(
        fx,
        vec![Effect::StartRun {
            goal: "Stack blocks".into(),
            scenario: None
        }]
    );
    assert_eq!(a.screen, Screen::Main);
    assert!(a.session.running());
    // --resume: the shell is asked to resume the session.
    let mut b = app();
    let dir = std::path::PathBuf::from("/tmp/some-session");
    assert_eq!(
        b.update(Msg::Resume(dir.clone())),
        vec![Effect::Resume(dir)]
    );
    assert_eq!(b.screen, Screen::Main);
    // --open: a session is opened on the text, whatever it holds (an unreadable model is shown
    // with why it cannot be read, on the main screen).
    let mut c = app();
    assert_eq!(
        c.update(Msg::OpenModel {
            text: "{ not json".into(),
            label: "bad.json".into()
        }),
        vec![Effect::OpenSession {
            text: "{ not json".into(),
            label: "bad.json".into()
        }]
    );
    assert_eq!(c.screen, Screen::Main);
    let (dir, state) = opened_session("{ not json");
    c.update(Msg::SessionStarted {
        dir,
        state: Box::new(state),
        worked: std::time::Duration::ZERO,
    });
    assert!(c.current().is_none());
    assert_eq!(c.shown_json(), Some("{ not json"));
    assert!(!c.shown_diagnostics().is_empty());
}

#[test]
fn a_started_session_and_a_failed_start_are_messages() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    let ev = gripper_events();
    let mut state = pddl_forge::pipeline::RunState::default();
    state.apply(&ev[0]);
    a.update(Msg::SessionStarted {
        dir: "/tmp/sessions/1-gripper".into(),
        state: Box::new(state.clone()),
        worked: std::time::Duration::ZERO,
    });
    assert_eq!(a.run, state);
    assert_eq!(a.notice_text(), Some("session: /tmp/sessions/1-gripper"));
    assert!(a.session.running());
    let mut b = app();
    b.update(code(KeyCode::Enter));
    b.update(Msg::StartFailed(pddl_forge::tui::StartError::Backend(
        "no API key".into(),
    )));
    assert!(!b.session.running());
    assert_eq!(
        b.notice_text(),
        Some("cannot start: no API key — r tries again (--sessions DIR sets where sessions are made)")
    );
    assert_eq!(
        b.notice.as_ref().map(|n| n.severity),
        Some(pddl_forge::diagnostic::Severity::Error)
    );
}

// ---------- found bugs (ignored until src/tui is fixed; see the report) ----------

/// The diagnostics pane keeps the selection in view by counting logical lines, but the paragraph
/// wraps, so long messages push the selected diagnostic below the pane.
#[test]
fn the_selected_diagnostic_is_always_on_screen() {
    let mut a = app_after_run();
    for _ in 0..a.run.timeline.len() {
        a.update(key('['));
    }
    a.update(key('3'));
    let n = a.filtered_diagnostics().len();
    assert!(n > 5);
    for (w, h) in [(80u16, 24u16), (100, 30), (160, 48)] {
        a.update(code(KeyCode::Home));
        for i in 0..n {
            let screen = render(&a, w, h);
            assert!(
                screen.contains("▶ "),
                "diagnostic {i} of {n} is not visible at {w}x{h}:\n{screen}"
            );
            a.update(key('j'));
        }
    }
}

/// End on the model pane scrolls to line 100000 instead of the last line: the pane goes blank.
#[test]
fn end_on_the_model_pane_shows_the_last_line() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(key('2'));
    a.update(code(KeyCode::End));
    let screen = render(&a, 160, 48);
    let last = a.shown_json().unwrap().lines().last().unwrap().to_string();
    let model_pane = a.pane_rects(Rect::new(0, 0, 160, 47))[1];
    let rows: Vec<&str> = screen
        .lines()
        .skip(model_pane.y as usize + 1)
        .take(model_pane.height as usize - 2)
        .collect();
    assert!(
        rows.iter().any(|r| r
            .chars()
            .skip(model_pane.x as usize + 1)
            .collect::<String>()
            .trim_start()
            .starts_with(last.trim())),
        "the model pane is blank after End:\n{screen}"
    );
}

/// Ctrl-C in the export dialog types a `c` into the directory instead of quitting (the note and
/// goal inputs ignore Ctrl-modified keys).
#[test]
fn ctrl_keys_do_not_type_into_the_export_directory() {
    let mut a = app();
    open(&mut a, CLEAN);
    a.update(key('x'));
    a.update(ctrl('c'));
    match &a.overlay {
        Some(Overlay::Export { dir, .. }) => {
            assert_eq!(dir, &opts().export_dir.display().to_string())
        }
        None => assert!(a.quit, "Ctrl-C closed the dialog without quitting"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn brackets_step_from_the_current_model_after_a_roll_back() {
    let mut a = app_after_run();
    assert_eq!(a.run.timeline.len(), 3);
    feed(
        &mut a,
        &[pddl_forge::pipeline::Event::RolledBack {
            to: 1,
            by: pddl_forge::pipeline::Actor::Human,
        }],
    );
    assert_eq!(a.current().unwrap().at, 1);
    a.update(key('['));
    assert_eq!(a.view_iter, Some(0), "one before the current model");
    a.update(key(']'));
    assert_eq!(a.view_iter, None, "back on the current model");
    a.update(key(']'));
    assert_eq!(a.view_iter, Some(2), "the later proposal, viewed");
    // The hints name keys that lead back from a later iteration: `[` and `L`, not `]`.
    let screen = render(&a, 160, 48);
    assert!(
        screen.contains("L returns to it ([ steps toward it)"),
        "{screen}"
    );
    assert!(!screen.contains("] returns"), "{screen}");
    a.update(key(']'));
    assert_eq!(a.view_iter, Some(2), "stops at the last");
    a.update(key('L'));
    assert_eq!(a.view_iter, None);
}

#[test]
fn an_older_iteration_is_never_shown_beside_the_current_models_step_4() {
    let mut a = app_after_run();
    let plan = a
        .step4_summary()
        .expect("the run planned its model")
        .clone();
    let step = plan.plan.first().expect("a plan step").clone();
    let screen = render(&a, 100, 30);
    assert!(screen.contains(&step), "the plan is shown: {screen}");
    a.update(key('['));
    assert!(a.viewing_other_iteration().is_some());
    assert!(
        a.step4_summary().is_none(),
        "no verdict beside an older model"
    );
    let screen = render(&a, 100, 30);
    assert!(!screen.contains(&step), "the plan is hidden: {screen}");
    assert!(
        screen.contains("viewing iteration 1: step 4 is shown only"),
        "{screen}"
    );
    assert!(
        screen.contains("viewing it"),
        "the status line says so: {screen}"
    );
    a.update(key(']'));
    assert!(a.step4_summary().is_some());
    assert!(render(&a, 100, 30).contains(&step));
}

/// The help or the messages opened during a review and closed give the review back (they hid it,
/// and `a` then did nothing and said nothing); the help opens at the review's keys; a review key
/// while the proposal waits behind the screen says how to see it.
#[test]
fn closing_an_overlay_returns_to_the_review_under_it() {
    let mut a = app_reviewing_step2();
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
    a.update(key('?'));
    let Some(Overlay::Help { scroll }) = a.overlay else {
        panic!("help opens: {:?}", a.overlay.is_some());
    };
    assert!(scroll > 0, "the help starts at the review's keys");
    let screen = render(&a, 80, 24);
    assert!(screen.contains("Reviewing a proposal"), "{screen}");
    a.update(code(KeyCode::Esc));
    assert!(
        matches!(a.overlay, Some(Overlay::Review { .. })),
        "the review is back"
    );
    a.update(key('M'));
    assert!(matches!(a.overlay, Some(Overlay::Messages { .. })));
    a.update(key('M'));
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
    // `a` decides, as it does in the review.
    assert!(matches!(
        a.update(key('a'))[..],
        [Effect::Command(Command::Decide(Decision::Accept))]
    ));

    // Esc is "decide later": a review key then says how to see the proposal.
    let mut b = app_reviewing_step2();
    b.update(code(KeyCode::Esc));
    assert!(b.overlay.is_none());
    assert!(b.update(key('a')).is_empty());
    let said = &b.messages.last().unwrap().text;
    assert!(said.contains("v shows it"), "{said}");
}

/// On the start screen the keys the help lists everywhere (`p`, `x`, `F`, `R`, `[`, `c`, `E`)
/// say why they wait, rather than nothing.
#[test]
fn session_keys_on_the_start_screen_say_why_they_wait() {
    for k in ['p', 'x', 'F', 'R', '[', 'c', 'E', 'v'] {
        let mut a = app();
        let before = a.messages.len();
        assert!(a.update(key(k)).is_empty(), "{k}");
        assert_eq!(a.messages.len(), before + 1, "{k} said nothing");
        let said = &a.messages.last().unwrap().text;
        assert!(said.contains("no session yet"), "{k}: {said}");
    }
}

/// A pane's key pressed with another pane focused says where it works.
#[test]
fn a_panes_key_elsewhere_says_where_it_works() {
    let mut a = app_after_run();
    a.update(key('1'));
    assert!(a.update(key('F')).is_empty());
    let said = &a.messages.last().unwrap().text;
    assert!(said.contains("diagnostics pane"), "{said}");
}

/// A roll back that would remove the session directory's files of the current model (a resumed
/// `run --out` directory's domain.pddl, problem.pddl, plan.txt) asks first, naming them; `n`
/// keeps everything, `y` rolls back.
#[test]
fn a_roll_back_that_removes_files_asks_first_naming_them() {
    let mut a = app_after_run();
    let dir = tempfile::tempdir().unwrap();
    for f in ["domain.pddl", "problem.pddl", "plan.txt", "model.json"] {
        std::fs::write(dir.path().join(f), "x").unwrap();
    }
    a.session_dir = Some(dir.path().to_path_buf());
    // Iteration 0 has errors: its files are model.json and the reports only.
    a.update(key('['));
    a.update(key('['));
    assert_eq!(a.view_iter, Some(0));
    assert!(
        a.update(key('R')).is_empty(),
        "nothing is sent before the answer"
    );
    let Some(Overlay::ConfirmRollBack { to, removes }) = &a.overlay else {
        panic!("no question");
    };
    assert_eq!(*to, 0);
    assert_eq!(removes, &["plan.txt", "domain.pddl", "problem.pddl"]);
    let screen = render(&a, 80, 24);
    for f in ["plan.txt", "domain.pddl", "problem.pddl", "y roll back"] {
        assert!(screen.contains(f), "{f}: {screen}");
    }
    assert!(a.update(key('n')).is_empty());
    assert!(a.overlay.is_none());
    assert_eq!(a.view_iter, Some(0), "nothing changed");
    a.update(key('R'));
    assert_eq!(
        a.update(key('y')),
        vec![Effect::Command(Command::RollBack { to: 0 })]
    );
}

/// A model opened from a file is not labelled as the demo's: no LLM has written anything.
#[test]
fn an_opened_model_is_not_labelled_as_made_by_the_demo() {
    let mut o = opts();
    o.demo = true;
    let mut a = pddl_forge::tui::app::App::new(o, pddl_forge::tui::theme::Theme::default());
    open(&mut a, CLEAN);
    let screen = render(&a, 100, 30);
    assert!(screen.contains("opened file · no LLM"), "{screen}");
    assert!(!screen.contains("DEMO"), "{screen}");
}
