//! The behaviour stage's commands: `f` sends the selected failing case or witness to the LLM as
//! feedback (refused for a pass, while an LLM call runs, or without a result for the current
//! model), and `t` / `d` choose the run's suite and reference in a dialog that shows why files
//! cannot be used; a resumed session keeps what was chosen and shows the same stage.

use crate::behaviour_stage::{change_app, drops_anything, stage_app};
use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::behaviour_feedback::ChosenItem;
use pddl_forge::pipeline::{Command, Event, Origin, Pending, Progress};
use pddl_forge::tui::app::{App, Choosing, Overlay};
use pddl_forge::tui::msg::{Effect, Msg};
use std::path::Path;

fn sent(fx: &[Effect]) -> (&pddl_forge::digest::Fingerprint, &[ChosenItem]) {
    match fx {
        [Effect::Command(Command::SendFeedback { fingerprint, items })] => (fingerprint, items),
        _ => panic!("f sends feedback: {fx:?}"),
    }
}

#[test]
fn f_sends_the_selected_failing_case_or_witness_and_refuses_a_pass() {
    let mut a = stage_app();
    a.update(key('5'));
    let fp = a.current().unwrap().fingerprint.clone();
    // The first case passes: nothing is sent, and the message line says why.
    assert!(a.update(key('f')).is_empty());
    let said = a.notice_text().unwrap();
    assert!(
        said.contains("case 'the balls can be delivered' passes: only a failing case"),
        "{said}"
    );
    // The failing case: the command names it and the model its verdict is for.
    a.update(code(KeyCode::Down));
    let fx = a.update(key('f'));
    let (f, items) = sent(&fx);
    assert_eq!(*f, fp);
    assert_eq!(
        items,
        [ChosenItem::Case {
            index: 1,
            label: "a ball nobody carries is not dropped".into()
        }]
    );
    assert!(a
        .notice_text()
        .unwrap()
        .contains("sending case 'a ball nobody carries is not dropped' to the LLM"));
    // A witness of the reference.
    a.update(code(KeyCode::Down));
    let fx = a.update(key('f'));
    assert_eq!(sent(&fx).1, [ChosenItem::Witness { index: 0 }]);
}

#[test]
fn f_sends_a_change_from_the_previous_model_as_unwanted() {
    let mut a = change_app();
    a.update(key('5'));
    let fx = a.update(key('f'));
    assert_eq!(sent(&fx).1, [ChosenItem::Change { index: 0 }]);
    assert!(a
        .notice_text()
        .unwrap()
        .contains("sending change 1 from iteration 0 to the LLM"));
    // The prompt's words for it: the earlier model's behaviour is the intended one.
    let plan = a.run.plan_for_current().unwrap();
    let (against, n, text) =
        pddl_forge::pipeline::behaviour_feedback::render(plan, &[ChosenItem::Change { index: 0 }]);
    assert_eq!(n, 1);
    assert!(
        against.contains("the previous accepted model (iteration 0)"),
        "{against}"
    );
    assert!(text.contains("behave as iteration 0 did here"), "{text}");
    assert!(
        text.contains("iteration 0 accepts these steps and your model does not"),
        "{text}"
    );
}

#[test]
fn f_is_refused_while_an_llm_call_runs_or_the_result_is_another_models() {
    let mut a = stage_app();
    a.update(key('5'));
    a.update(code(KeyCode::Down));
    feed(
        &mut a,
        &[Event::PromptSent {
            step: pddl_forge::pipeline::Step::Correct,
            iteration: 1,
            prompt: "p".into(),
        }],
    );
    assert!(a.update(key('f')).is_empty());
    assert!(
        a.notice_text()
            .unwrap()
            .contains("an LLM call is running: send feedback once it has answered"),
        "{:?}",
        a.notice_text()
    );
    // Step 4 last ran on another model: its verdicts are not this model's to send.
    let mut a = stage_app();
    a.update(key('5'));
    a.update(code(KeyCode::Down));
    let mut other = step4_of(CLEAN);
    other.fingerprint = Some(pddl_forge::digest::Fingerprint::of(CLEAN));
    other.model_at = Some(7);
    feed(
        &mut a,
        &[Event::Planned {
            job: None,
            summary: other,
        }],
    );
    assert!(a.update(key('f')).is_empty());
    let said = a.notice_text().unwrap();
    assert!(
        said.contains(
            "no behaviour result on the current model to send: step 4 ran on iteration 7"
        ),
        "{said}"
    );
}

/// Types `text` into the app through the live engine.
fn type_live(live: &mut Live, text: &str) {
    for c in text.chars() {
        live.send(key(c));
    }
}

fn chosen(p: &Progress) -> bool {
    matches!(p, Progress::BehaviourChosen(_))
}

/// The stage's rows as text (the same rows the view draws).
fn stage_rows(app: &App) -> Vec<String> {
    pddl_forge::tui::behaviour_rows::rows(&app.stage(), 78)
        .rows
        .iter()
        .map(|r| r.text())
        .collect()
}

fn write_suite(d: &Path) -> std::path::PathBuf {
    crate::util::behaviour::write_gripper_suite(d, "", &[])
}

#[test]
fn the_suite_chosen_in_the_dialog_runs_a_chosen_case_is_reviewed_and_a_resume_keeps_it() {
    let t = tempfile::tempdir().unwrap();
    let suite = write_suite(t.path());
    let mut live = Live::open(&drops_anything());
    live.send(key('p'));
    live.planned();
    live.send(key('5'));
    let text = render(&live.app, 80, 24);
    assert!(text.contains("t chooses a test suite"), "{text}");

    // t: the dialog; a file that is not there is refused in it, naming the file.
    live.send(key('t'));
    assert!(matches!(
        &live.app.overlay,
        Some(Overlay::Choose(d)) if d.what == Choosing::Suite && d.text.is_empty()
    ));
    type_live(&mut live, "/nonexistent/suite.ptest.json");
    live.send(code(KeyCode::Enter));
    live.until(chosen);
    let Some(Overlay::Choose(d)) = &live.app.overlay else {
        panic!("the dialog stays open")
    };
    let e = d.error.clone().unwrap();
    assert!(e.starts_with("/nonexistent/suite.ptest.json: "), "{e}");
    assert!(render(&live.app, 80, 24).contains("/nonexistent/suite.ptest.json: "));

    // Ctrl-U empties the field; the real suite is read, journaled and run on the model.
    live.send(ctrl('u'));
    type_live(&mut live, &suite.display().to_string());
    live.send(code(KeyCode::Enter));
    live.until(chosen);
    assert!(live.app.overlay.is_none(), "{:?}", live.app.overlay);
    live.planned();
    let text = render(&live.app, 80, 24);
    assert!(
        text.contains("behaviour: 1 of 2 cases pass, 1 fails"),
        "{text}"
    );
    assert_eq!(live.app.run.tests, Some(suite.display().to_string()));
    // The message line says what the checks found, not only step 4's verdict.
    let said = live.app.notice_text().unwrap();
    assert!(
        said.starts_with("step 4: solved")
            && said.contains("; behaviour: 1 of 2 cases pass, 1 fails"),
        "{said}"
    );

    // f on the failing case: one behaviour round about it, reviewed like any proposal.
    live.send(code(KeyCode::Down));
    live.send(key('f'));
    live.until(|p| *p == Progress::ReviewRequested);
    assert!(matches!(live.app.overlay, Some(Overlay::Review { .. })));
    assert!(matches!(
        &live.app.run.pending,
        Some(Pending::Model {
            origin: Origin::Llm,
            ..
        })
    ));
    // Rejected and stopped: the model stays, the stage with it.
    live.send(key('r'));
    live.settle();
    live.send(key('5'));
    let before = stage_rows(&live.app);
    assert!(
        before.iter().any(|r| r.contains("1 of 2 cases pass")),
        "{before:?}"
    );
    let (dir, app) = live.quit();
    let journal = pddl_forge::pipeline::journal::read::<Event>(&dir)
        .unwrap()
        .events;
    assert!(journal
        .iter()
        .any(|e| matches!(e, Event::SuiteChosen { tests: Some(s), .. } if *s == suite.display().to_string())));
    assert!(journal
        .iter()
        .any(|e| matches!(e, Event::FeedbackChosen { .. })));
    assert_eq!(
        pddl_forge::pipeline::Engine::recorded(&dir).unwrap(),
        app.run
    );

    // Resumed from the start screen's list as from --resume: the same suite, the same stage.
    let mut again = Live::resumed(&dir, "gripper");
    again.send(key('5'));
    again.send(code(KeyCode::Down));
    assert_eq!(again.app.run.tests, Some(suite.display().to_string()));
    assert_eq!(stage_rows(&again.app), before);
    // The dialog offers the suite the run has; an empty field clears it.
    again.send(key('t'));
    let Some(Overlay::Choose(d)) = &again.app.overlay else {
        panic!("the dialog")
    };
    assert_eq!(d.text, suite.display().to_string());
    again.send(ctrl('u'));
    again.send(code(KeyCode::Enter));
    again.until(chosen);
    again.planned();
    assert_eq!(again.app.run.tests, None);
    assert!(!render(&again.app, 80, 24).contains("cases pass"));
    again.quit();
}

#[test]
fn the_dialog_fits_80x24_with_the_readers_error() {
    let mut a = stage_app();
    a.update(key('5'));
    a.update(key('d'));
    type_text(&mut a, "/nonexistent/domain.pddl /nonexistent/problem.pddl");
    let fx = a.update(code(KeyCode::Enter));
    assert_eq!(
        fx,
        [Effect::Command(Command::ChooseReference(vec![
            "/nonexistent/domain.pddl".into(),
            "/nonexistent/problem.pddl".into()
        ]))]
    );
    assert!(render(&a, 80, 24).contains("reading the files…"));
    let why = pddl_forge::pipeline::behaviour_check::read_reference(
        Path::new("/nonexistent/domain.pddl"),
        Some(Path::new("/nonexistent/problem.pddl")),
    )
    .unwrap_err();
    a.update(Msg::Engine(Progress::BehaviourChosen(Err(why.clone()))));
    let text = render(&a, 80, 24);
    assert!(text.contains("/nonexistent/domain.pddl: "), "{text}");
    assert!(text.contains("Esc cancel"), "{text}");
    insta::assert_snapshot!("behaviour_reference_dialog_80x24", text);
    // Esc leaves it; nothing else changed.
    a.update(code(KeyCode::Esc));
    assert!(a.overlay.is_none());
    assert!(a.run.reference.is_empty());
}
