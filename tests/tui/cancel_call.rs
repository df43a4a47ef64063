//! `Esc` while an LLM call runs cancels that call (the engine aborts it and journals the cancel),
//! the session stays open and `r` asks again; `q` and `Ctrl-C` still quit.

use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::{Actor, Command, Event, Step};
use pddl_forge::tui::app::{App, Overlay};
use pddl_forge::tui::msg::Effect;

/// The gripper run with step 1's prompt sent and its reply not yet in.
fn calling() -> App {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    session_started(&mut a);
    let ev = gripper_events();
    let i = nth(ev, 0, |e| matches!(e, Event::PromptSent { .. }));
    feed(&mut a, &ev[..=i]);
    assert!(a.run.in_flight.is_some() && a.session.running());
    a
}

#[test]
fn esc_during_an_llm_call_cancels_it_and_r_asks_again() {
    let mut a = calling();
    let fx = a.update(code(KeyCode::Esc));
    assert_eq!(fx, vec![Effect::Command(Command::CancelCall)]);
    assert!(!a.quit, "Esc does not quit");
    assert!(a.overlay.is_none(), "nor asks to");
    // The engine journals it; the app folds it and says what to do next.
    feed(
        &mut a,
        &[
            Event::LlmCancelled {
                step: Step::Plan,
                iteration: 0,
                seconds: 0.5,
                by: Actor::Human,
            },
            Event::RunFinished {
                completed: false,
                reason: "you cancelled the LLM call of step 1: textual plan; r asks again".into(),
            },
        ],
    );
    assert!(a.run.cancelled_call.is_some() && a.run.in_flight.is_none());
    let text = render(&a, 80, 24);
    assert!(text.contains("r asks again"), "{text}");
    // r resumes the session (the engine is stopped first, then the same step is asked again).
    assert_eq!(a.update(key('r')), vec![Effect::CancelRun]);
    assert!(!a.quit);
}

#[test]
fn esc_without_a_call_says_so_and_q_still_quits_during_one() {
    let mut a = app_after_run();
    assert!(a.update(code(KeyCode::Esc)).is_empty());
    assert!(a
        .notice
        .as_ref()
        .is_some_and(|n| n.text.contains("no LLM call is running")));
    let mut a = calling();
    a.update(key('q'));
    assert!(matches!(a.overlay, Some(Overlay::ConfirmQuit)));
    let fx = a.update(key('y'));
    assert!(a.quit && fx.contains(&Effect::Quit));
    // In the step-4 pane, Esc cancels the call when no planner runs.
    let mut a = calling();
    a.update(key('4'));
    assert_eq!(
        a.update(code(KeyCode::Esc)),
        vec![Effect::Command(Command::CancelCall)]
    );
}
