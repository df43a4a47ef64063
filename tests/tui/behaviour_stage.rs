//! The behaviour stage (5): the suite's cases with their verdicts and evidence and the comparison
//! with the reference (verdict, agreement both ways, alignment, witnesses), computed by the real
//! suite runner and comparison on a model that drops a ball nobody carries; every result named
//! with the model it is for, and never shown while another model is viewed.

use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::behaviour_check::{compare_reference, run_suite};
use pddl_forge::pipeline::{Event, Progress};
use pddl_forge::tui::app::{App, Pane};
use pddl_forge::tui::msg::Msg;
use std::time::Duration;

pub use crate::util::behaviour::drops_anything;
use crate::util::behaviour::{write_gripper_suite, write_pddl, GRIPPER as CLEAN};

/// The model opened, its step 4 with the suite (a case that passes, one that fails) and the
/// comparison with the clean gripper as the reference, as the engine's job computes them; the
/// files' paths written as fixed names so the screens do not depend on the temporary directory.
pub fn stage_app() -> App {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let suite = write_gripper_suite(d, "", &[]);
    let (rd, rp) = write_pddl(d, "ref-", CLEAN);

    let json = drops_anything();
    let model = pddl_forge::model::read_model(&json).model.unwrap();
    let limits = pddl_forge::plan::Limits::with_timeout(Duration::from_secs(30));
    let mut summary = step4_of(&json);
    let mut b = run_suite(&model, &suite, &limits);
    b.suite = "/work/suite/gripper.ptest.json".into();
    for c in &mut b.cases {
        if let Some(f) = &mut c.evidence.plan_file {
            *f = "/work/suite/drop-first.plan".into();
        }
    }
    let mut r = compare_reference(&model, &rd, Some(&rp), &limits);
    r.domain = "/work/ref/domain.pddl".into();
    r.problem = Some("/work/ref/problem.pddl".into());
    r.message = "explored (timing left out of the test)".into();
    summary.behaviour = Some(Box::new(b));
    summary.reference = Some(Box::new(r));

    let mut a = app();
    open(&mut a, &json);
    a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
        job: None,
        summary,
    }))));
    a
}

#[test]
fn five_shows_the_stage_with_each_case_and_the_reference_for_the_model_named() {
    let mut a = stage_app();
    a.update(key('5'));
    assert_eq!(a.focus, Pane::Behaviour);
    let fp = a.current().unwrap().fingerprint.short().to_string();
    let text = render(&a, 80, 24);
    // The stage takes the main area: the grid's panes are not beside it.
    assert!(!text.contains("Step 4 on"), "{text}");
    assert!(
        text.contains(&format!("5 Behaviour of iteration 0 · {fp}")),
        "{text}"
    );
    assert!(
        text.contains("behaviour: 1 of 2 cases pass, 1 fails"),
        "{text}"
    );
    assert!(
        text.contains("pass    the balls can be delivered"),
        "{text}"
    );
    assert!(
        text.contains("fail    a ball nobody carries is not dropped"),
        "{text}"
    );
    // ↓ selects the failing case: its failing step and the plan file are shown under it.
    a.update(code(KeyCode::Down));
    let text = render(&a, 100, 30);
    assert!(text.contains("▶ fail"), "{text}");
    assert!(
        text.contains("plan file: /work/suite/drop-first.plan"),
        "{text}"
    );
    // Further down, the reference: its verdict, agreement both ways, the witnesses.
    a.update(code(KeyCode::Down));
    let text = render(&a, 100, 30);
    assert!(text.contains("reference: differs"), "{text}");
    assert!(text.contains("agreement: "), "{text}");
    assert!(text.contains("1.00 of the reference's on"), "{text}");
    assert!(text.contains("▶ witness 1"), "{text}");
    assert!(text.contains(&format!("it 0 · {fp}: reference")), "{text}");
    // Tab goes on to the plan pane: the grid again.
    a.update(code(KeyCode::Tab));
    assert_eq!(a.focus, Pane::Plan);
    assert!(render(&a, 80, 24).contains("Step 4"));
}

#[test]
fn the_stage_shows_nothing_while_another_model_is_viewed_or_step4_is_stale() {
    // A run without a suite or a reference says how to give one.
    let mut a = app_after_run();
    a.update(key('5'));
    a.update(key('['));
    let text = render(&a, 80, 24);
    assert!(text.contains("No behaviour checks in this run"), "{text}");
    // The last step 4 was for another model (iteration 7): its behaviour is not shown as this
    // model's, and the stage says why.
    let mut s = stage_app();
    s.update(key('5'));
    let mut other = step4_of(CLEAN);
    other.fingerprint = Some(pddl_forge::digest::Fingerprint::of(CLEAN));
    other.model_at = Some(7);
    s.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
        job: None,
        summary: other,
    }))));
    let text = render(&s, 80, 24);
    assert!(!text.contains("behaviour: 1 of 2"), "{text}");
    assert!(text.contains("step 4 ran on iteration 7"), "{text}");
}

/// Performs a `TraceStage` effect as the runtime does (here on the test's thread) and hands the
/// answer to the app.
fn staged(a: &mut App, fx: &[pddl_forge::tui::msg::Effect]) {
    let Some(pddl_forge::tui::msg::Effect::TraceStage { id, model, request }) = fx.first() else {
        panic!("the first → asks for the states: {fx:?}");
    };
    let states = pddl_forge::pipeline::behaviour_steps::stage_states(model, request).map(Box::new);
    a.update(Msg::StageTraced { id: *id, states });
}

/// The failing case of `stage_app` with its plan file, and the witness, in a suite written again
/// where `stage_app` left its paths (the stage reads the suite and the reference when stepping).
fn stage_app_with_files() -> (tempfile::TempDir, App) {
    let t = tempfile::tempdir().unwrap();
    let mut a = stage_app();
    let d = t.path();
    let suite = write_gripper_suite(d, "", &[]);
    let (rd, rp) = write_pddl(d, "ref-", CLEAN);
    let s = a.run.step4.as_mut().unwrap();
    s.behaviour.as_mut().unwrap().suite = suite.display().to_string();
    let r = s.reference.as_mut().unwrap();
    r.domain = rd.display().to_string();
    r.problem = Some(rp.display().to_string());
    (t, a)
}

#[test]
fn a_witness_is_stepped_through_with_both_states_side_by_side() {
    let (_t, mut a) = stage_app_with_files();
    a.update(key('5'));
    a.update(code(KeyCode::Down));
    a.update(code(KeyCode::Down));
    // Witness 1: the model's plan, which the reference rejects at step 2 (drop ball1 roomb left).
    let w = a
        .run
        .step4
        .as_ref()
        .unwrap()
        .reference
        .as_ref()
        .unwrap()
        .witnesses[0]
        .clone();
    assert_eq!((w.kind.as_str(), w.diverges_at), ("plan", 2), "{w:?}");
    let fx = a.update(code(KeyCode::Right));
    assert!(render(&a, 80, 24).contains("(replaying the steps…)"));
    staged(&mut a, &fx);
    let text = render(&a, 80, 24);
    assert!(text.contains("step 1 of 4: (move rooma roomb)"), "{text}");
    assert!(text.contains("model: applies"), "{text}");
    assert!(text.contains("reference: applies"), "{text}");
    assert!(text.contains("model                            "), "{text}");
    assert!(text.contains("at_robby(roomb)"), "{text}");
    // → to step 2: where the sides part, the reference's false precondition named.
    assert!(
        a.update(code(KeyCode::Right)).is_empty(),
        "the states are kept"
    );
    let text = render(&a, 80, 24);
    assert!(
        text.contains("step 2 of 4: (drop ball1 roomb left)  ← the sides part here"),
        "{text}"
    );
    assert!(
        text.contains("reference: does not apply: carry(ball1, left) is false"),
        "{text}"
    );
    assert!(
        text.contains("where they part: carry(ball1, left)"),
        "{text}"
    );
    // On the model the ball is in roomb now; the reference stopped before the drop.
    let row = text
        .lines()
        .find(|l| l.contains("at(ball1, roomb)"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(
        row.split('│').nth(2).is_some_and(|r| r.trim().is_empty()),
        "on the model only: {row}"
    );
    insta::assert_snapshot!("behaviour_witness_step_80x24", text);
    // The atom on one side only is drawn in the theme's added style, the literal where the sides
    // part in the selection style.
    let style_at = |want: &str, skip: usize| {
        let mut t = ratatui::Terminal::new(ratatui::backend::TestBackend::new(80, 24)).unwrap();
        t.draw(|f| pddl_forge::tui::view::render(&a, f)).unwrap();
        let buf = t.backend().buffer().clone();
        let y = text.lines().position(|l| l.contains(want)).unwrap();
        let row = text.lines().nth(y).unwrap();
        let col = row.find(want).map(|b| row[..b].chars().count()).unwrap();
        buf[((col + skip) as u16, y as u16)].style()
    };
    let style_of = |want: &str| style_at(want, 0);
    let theme = &a.theme;
    assert_eq!(style_of("at(ball1, roomb)").fg, theme.diff_added().fg);
    let label = "where they part: ";
    assert_eq!(style_of(label).fg, theme.muted().fg);
    let lit = style_at("where they part: carry(ball1, left)", label.len());
    assert_ne!(theme.selection().bg, theme.text().bg);
    assert_eq!(lit.bg, theme.selection().bg);
    assert_ne!(theme.diff_added().fg, theme.text().fg);
    // Esc goes back to the list; ↑ selects another entry and stepping stops.
    a.update(code(KeyCode::Esc));
    assert!(!render(&a, 80, 24).contains("← → step · Esc back to the list"));
}

#[test]
fn a_failing_cases_plan_is_stepped_through_on_the_model() {
    let (_t, mut a) = stage_app_with_files();
    a.update(key('5'));
    a.update(code(KeyCode::Down));
    let fx = a.update(code(KeyCode::Right));
    staged(&mut a, &fx);
    let text = render(&a, 100, 30);
    assert!(
        text.contains("step 1 of 1: (drop ball1 rooma left)"),
        "{text}"
    );
    assert!(
        text.contains("model: applies; the goal does not hold"),
        "{text}"
    );
    assert!(!text.contains("reference (in the model's names)"), "{text}");
    // ← back to the initial state.
    a.update(code(KeyCode::Left));
    assert!(render(&a, 100, 30).contains("the initial state (step 0 of 1)"));
}

/// The faulty model opened, then the clean one accepted after it (as an edit), and the clean
/// model's step 4 with its comparison with the faulty one, as the engine's job computes it.
pub fn change_app() -> App {
    use pddl_forge::pipeline::behaviour_change::compare_previous;
    use pddl_forge::pipeline::{Actor, Origin, Verdict};
    let mut a = app();
    open(&mut a, &drops_anything());
    let before = a.current().unwrap().clone();
    let clean = pddl_forge::model::read_model(CLEAN).model.unwrap();
    let json = pddl_forge::model::to_json_string(&clean);
    for e in [
        Event::ModelProposed {
            iteration: 1,
            origin: Origin::Edit,
            model: Some(json.clone()),
            raw: None,
            diagnostics: vec![],
            edits: vec![],
        },
        Event::Decided {
            iteration: 1,
            verdict: Verdict::Accept,
            by: Actor::Human,
        },
    ] {
        a.update(Msg::Engine(Progress::Event(Box::new(e))));
    }
    assert_eq!(a.current().unwrap().at, 1);
    let mut summary = step4_of(&json);
    let limits = pddl_forge::plan::Limits::with_timeout(Duration::from_secs(30));
    let mut p = compare_previous(&clean, (0, before.fingerprint, before.model), &limits);
    p.check.message = "explored (timing left out of the test)".into();
    summary.previous = Some(Box::new(p));
    a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
        job: None,
        summary,
    }))));
    a
}

#[test]
fn the_stage_says_what_the_correction_changed_against_the_previous_model() {
    let mut a = change_app();
    let before = a.run.timeline[0].json.clone().unwrap();
    let fp0 = pddl_forge::digest::Fingerprint::of(&before);
    let fp1 = a.current().unwrap().fingerprint.short().to_string();
    a.update(key('5'));
    let text = render(&a, 80, 24);
    assert!(
        text.contains(&format!("5 Behaviour of iteration 1 · {fp1}")),
        "{text}"
    );
    assert!(
        text.contains(&format!(
            "what this correction changes: against iteration 0 · {}",
            fp0.short()
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!("it 1 · {fp1} against it 0: differs")),
        "{text}"
    );
    assert!(
        text.contains("agreement: 1.00 of this model's random walks run on iteration 0"),
        "{text}"
    );
    // The earlier model drops a ball nobody carries: its witnesses are accepted by it.
    assert!(text.contains("▶ witness 1"), "{text}");
    assert!(
        text.contains("accepted by iteration 0, parts at step"),
        "{text}"
    );
    // Stepped through against the earlier model, taken from the timeline.
    let fx = a.update(code(KeyCode::Right));
    let Some(pddl_forge::tui::msg::Effect::TraceStage { request, .. }) = fx.first() else {
        panic!("{fx:?}")
    };
    assert!(matches!(
        **request,
        pddl_forge::pipeline::behaviour_steps::StageRequest::Against { .. }
    ));
    staged(&mut a, &fx);
    let text = render(&a, 80, 24);
    assert!(text.contains("iteration 0: applies"), "{text}");
    a.update(code(KeyCode::Right));
    let text = render(&a, 80, 24);
    assert!(text.contains("model: does not apply: carry("), "{text}");
    insta::assert_snapshot!("behaviour_change_step_80x24", text);
}

#[test]
fn a_witness_is_stepped_through_with_the_alignment_its_comparison_used() {
    let (_t, mut a) = stage_app_with_files();
    let mut used = pddl_forge::behaviour::Alignment::default();
    used.predicates.insert("carry".into(), Some("carry".into()));
    used.parameters
        .predicates
        .insert("carry".into(), vec![0, 1]);
    let r = a.run.step4.as_mut().unwrap().reference.as_mut().unwrap();
    r.alignment = Some(used.clone());
    a.update(key('5'));
    a.update(code(KeyCode::Down));
    a.update(code(KeyCode::Down));
    let fx = a.update(code(KeyCode::Right));
    let Some(pddl_forge::tui::msg::Effect::TraceStage { request, .. }) = fx.first() else {
        panic!("{fx:?}")
    };
    match &**request {
        pddl_forge::pipeline::behaviour_steps::StageRequest::Witness { alignment, .. } => {
            assert_eq!(alignment.as_ref(), Some(&used));
        }
        other => panic!("{other:?}"),
    }
    staged(&mut a, &fx);
    let text = render(&a, 80, 24);
    assert!(text.contains("step 1 of 4: (move rooma roomb)"), "{text}");
    assert!(text.contains("reference: applies"), "{text}");
}
