//! Feedback has a place and keys do what the help says: messages with a severity on
//! their own line and in a history, failures with a retry key and the resume command, a status
//! line that fits 80 columns, both review columns reachable, help and quit keys everywhere, the
//! export dialog's `~`, errors and file mode. App-driven, rendered at 80x24 and 100x30.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::tui_support;
use crossterm::event::{KeyCode, MouseEvent, MouseEventKind};
use pddl_forge::diagnostic::Severity;
use pddl_forge::pipeline::{Command, Event, Progress, Step};
use pddl_forge::tui::app::{App, Overlay};
use pddl_forge::tui::msg::{Effect, ExportError, Msg};
use pddl_forge::tui::{list_rows, review_rows};
use tui_support::*;

const SIZES: [(u16, u16); 2] = [(80, 24), (100, 30)];

fn sized(mut a: App, (w, h): (u16, u16)) -> App {
    a.update(Msg::Resized(w, h));
    a
}

/// The last two rows of a screen: the message line and the status line.
fn bottom(text: &str) -> (String, String) {
    let rows: Vec<&str> = text.lines().collect();
    (
        rows[rows.len() - 2].to_string(),
        rows[rows.len() - 1].to_string(),
    )
}

#[test]
fn messages_have_a_line_a_severity_and_a_history() {
    for size in SIZES {
        let mut a = sized(app_after_run(), size);
        a.update(key('P')); // Fast Downward is not configured in `opts()`
        let n = a.notice.clone().unwrap();
        assert_eq!(n.severity, Severity::Warning);
        assert!(n.text.starts_with("Fast Downward not found"));
        let (msg, status) = bottom(&render(&a, size.0, size.1));
        assert!(msg.starts_with(" ! Fast Downward not found"), "{msg}");
        assert!(status.contains("step 4: plan of"), "{status}");
        // The next key clears the line; the history keeps every message, newest last.
        a.update(key('j'));
        assert_eq!(a.notice, None);
        a.update(key('M'));
        assert!(matches!(a.overlay, Some(Overlay::Messages { .. })));
        let shown = render(&a, size.0, size.1);
        assert!(shown.contains("Messages ("), "{shown}");
        assert!(shown.contains("Fast Downward not found"), "{shown}");
        assert!(
            shown.contains("session: /tmp/pddl-forge-test-session"),
            "{shown}"
        );
        a.update(code(KeyCode::Esc));
        assert!(a.overlay.is_none());
    }
}

#[test]
fn a_long_message_is_cut_with_a_pointer_to_the_history() {
    let mut a = sized(app_after_run(), (80, 24));
    a.error("x".repeat(200));
    let (msg, _) = bottom(&render(&a, 80, 24));
    assert!(msg.ends_with("… (M: all)"), "{msg}");
    assert_eq!(msg.chars().count(), 80);
}

#[test]
fn the_status_line_fits_80_columns_dropping_fields_by_priority() {
    let mut a = app_reviewing_step2();
    a.opts.demo = true;
    for (w, h) in [(80, 24), (100, 30), (60, 16)] {
        let (_, status) = bottom(&render(&a, w, h));
        let status = status.trim_end();
        assert!(status.chars().count() <= w as usize, "{status}");
        assert!(
            status.contains("waiting for your review (v)"),
            "{w}: {status}"
        );
        assert!(!status.ends_with('…'), "{w}: {status}");
        assert!(status.contains("DEMO"), "{w}: {status}");
    }
    let (_, wide) = bottom(&render(&a, 160, 48));
    assert!(
        wide.contains("DEMO (scripted replay)") && wide.contains("tok"),
        "{wide}"
    );
}

#[test]
fn a_failed_start_is_an_error_where_the_user_looks_and_r_tries_again() {
    for size in SIZES {
        let mut a = sized(app(), size);
        let first = a.update(code(KeyCode::Enter));
        assert!(matches!(first[..], [Effect::StartRun { .. }]));
        a.update(Msg::StartFailed(pddl_forge::tui::StartError::Backend(
            "cannot create /root/s/1-gripper: Permission denied".into(),
        )));
        let text = render(&a, size.0, size.1);
        assert!(!text.contains("(waiting for step 1)"), "{text}");
        assert!(text.contains("Permission denied"), "{text}");
        assert!(text.contains("r tries again"), "{text}");
        // The message line is cleared by a key, the plan pane keeps the failure until it is retried.
        a.update(key('1'));
        assert!(render(&a, size.0, size.1).contains("Permission denied"));
        assert_eq!(a.update(key('r')), first);
        assert_eq!(a.failure, None);
        assert!(a.session.running());
    }
}

#[test]
fn an_llm_failure_shows_the_error_and_r_resumes_the_session() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    session_started(&mut a);
    a.update(Msg::Engine(Progress::Event(Box::new(Event::LlmFailed {
        step: Step::Plan,
        iteration: 0,
        error: "HTTP 503 after 3 attempts".into(),
        seconds: 1.0,
        kind: Default::default(),
    }))));
    a.update(Msg::Engine(Progress::Idle));
    let text = render(&a, 100, 30);
    assert!(text.contains("HTTP 503"), "{text}");
    assert!(!text.contains("(waiting for step 1)"), "{text}");
    let msg = a.notice.clone().unwrap();
    assert_eq!(msg.severity, Severity::Error);
    assert!(
        msg.text
            .starts_with("step 1: textual plan failed — r retries"),
        "{}",
        msg.text
    );
    // The plan pane says what to do first, then the whole error.
    let failure = a.failure.clone().unwrap();
    assert!(
        failure.contains("pddl-forge --resume /tmp/pddl-forge-test-session"),
        "{failure}"
    );
    let pane: String = text.lines().take(6).collect::<Vec<_>>().join("\n");
    assert!(pane.contains("r retries"), "{text}");
    // After a key the message line still names the failure.
    a.update(key('1'));
    let screen = render(&a, 100, 30);
    let rows: Vec<&str> = screen.lines().collect();
    assert!(
        rows[rows.len() - 2].contains("the LLM call failed — r retries"),
        "{rows:?}"
    );
    // `r` stops the engine; when it has ended, its session is resumed (as --resume would).
    assert_eq!(a.update(key('r')), vec![Effect::CancelRun]);
    let fx = a.update(Msg::RunEnded(Box::new(Err(
        pddl_forge::pipeline::EngineError::Cancelled.into(),
    ))));
    assert_eq!(
        fx,
        vec![Effect::Resume("/tmp/pddl-forge-test-session".into())]
    );
    assert_eq!(a.failure, None);
}

#[test]
fn r_without_a_failure_says_what_it_is_for() {
    let mut a = app_after_run();
    assert!(a.update(key('r')).is_empty());
    assert!(a.notice_text().unwrap().contains("nothing failed"));
}

#[test]
fn the_demo_provider_says_it_does_not_follow_a_goal_of_ones_own() {
    let mut a = app();
    a.opts.demo = true;
    a.update(key('g'));
    type_text(&mut a, "deliver two parcels by drone");
    let fx = a.update(code(KeyCode::Enter));
    assert!(matches!(fx[..], [Effect::StartRun { scenario: None, .. }]));
    let n = a.notice.clone().unwrap();
    assert_eq!(n.severity, Severity::Warning);
    assert!(
        n.text.contains("replays the scripted 'gripper' run"),
        "{}",
        n.text
    );
    // A scenario says nothing of the kind.
    let mut b = app();
    b.opts.demo = true;
    b.update(code(KeyCode::Enter));
    assert!(b.notice.is_none());
}

/// The review's diagnostics column as rendered: every line between its borders.
fn review_text(a: &App, (w, h): (u16, u16)) -> String {
    render(a, w, h)
}

#[test]
fn both_review_columns_scroll_to_their_last_row() {
    for size in SIZES.into_iter().chain([(160, 48)]) {
        let mut a = sized(app_reviewing_step2(), size);
        let Some(pddl_forge::pipeline::Pending::Model { current, .. }) = &a.run.pending else {
            panic!("a model proposal")
        };
        let last = current.diagnostics.last().unwrap().message.clone();
        let tail: String = last.split_whitespace().last().unwrap().to_string();
        let max = a.review_max_scroll();
        if size != (160, 48) {
            assert!(
                max[1] > 0,
                "{size:?}: the diagnostics do not fit, so they scroll"
            );
        }
        // Tab, → and ← switch columns; j, PgDn, End scroll the focused one, never past its end.
        a.update(code(KeyCode::Tab));
        assert!(matches!(
            a.overlay,
            Some(Overlay::Review { right: true, .. })
        ));
        a.update(key('j'));
        let want = 1.min(max[1]);
        assert!(matches!(a.overlay, Some(Overlay::Review { scroll, .. }) if scroll == [0, want]));
        a.update(code(KeyCode::End));
        assert!(matches!(a.overlay, Some(Overlay::Review { scroll, .. }) if scroll[1] == max[1]));
        a.update(code(KeyCode::PageDown));
        a.update(key('j'));
        assert!(matches!(a.overlay, Some(Overlay::Review { scroll, .. }) if scroll[1] == max[1]));
        let text = review_text(&a, size);
        assert!(
            text.contains(&tail),
            "{size:?}: the last diagnostic is visible:\n{text}"
        );
        a.update(code(KeyCode::Home));
        assert!(matches!(
            a.overlay,
            Some(Overlay::Review { scroll: [0, 0], .. })
        ));
        a.update(code(KeyCode::Left));
        a.update(code(KeyCode::PageDown));
        assert!(
            matches!(a.overlay, Some(Overlay::Review { scroll, right: false }) if scroll[0] > 0)
        );
    }
}

#[test]
fn the_wheel_scrolls_the_review_column_under_the_pointer() {
    let mut a = sized(app_reviewing_step2(), (100, 30));
    let (_, cols) = review_rows::columns(pddl_forge::tui::geometry::main_area((100, 30)));
    let at = |c: ratatui::layout::Rect| MouseEvent {
        kind: MouseEventKind::ScrollDown,
        column: c.x + 2,
        row: c.y + 2,
        modifiers: crossterm::event::KeyModifiers::NONE,
    };
    a.update(Msg::Mouse(at(cols[1])));
    assert!(matches!(
        a.overlay,
        Some(Overlay::Review {
            scroll: [0, 3],
            right: true
        })
    ));
    a.update(Msg::Mouse(at(cols[0])));
    assert!(matches!(
        a.overlay,
        Some(Overlay::Review {
            scroll: [3, 3],
            right: false
        })
    ));
}

#[test]
fn a_diff_opens_at_its_first_change_with_context() {
    // A repair of one line: the unchanged lines before it are folded, three kept as context.
    let old = CLEAN;
    let new = CLEAN.replacen("\"ROOM\"", "\"PLACE\"", 1);
    let rows = review_rows::diff_lines_shown(old, &new);
    let text: Vec<String> = rows.iter().map(|r| r.text()).collect();
    let first = text.iter().position(|l| l.starts_with("- ")).unwrap();
    assert!(first <= 1 + review_rows::CONTEXT, "{text:?}");
    assert!(
        text.iter().any(|l| l.contains("unchanged line(s)")),
        "{text:?}"
    );
}

#[test]
fn the_help_scrolls_with_every_scroll_key_and_stops_at_its_end() {
    for size in SIZES {
        let mut a = sized(app_after_run(), size);
        a.update(key('?'));
        let max = list_rows::help_max_scroll(a.size);
        assert!(max > 0, "{size:?}");
        for (k, want) in [
            (code(KeyCode::PageDown), None),
            (code(KeyCode::End), Some(max)),
            (key('j'), Some(max)),
            (code(KeyCode::PageUp), None),
            (code(KeyCode::Home), Some(0)),
            (key('k'), Some(0)),
        ] {
            a.update(k);
            let Some(Overlay::Help { scroll }) = a.overlay else {
                panic!("{size:?}: the help closed")
            };
            if let Some(w) = want {
                assert_eq!(scroll, w, "{size:?}");
            }
        }
        // At its end the last key of the table is on screen.
        a.update(code(KeyCode::End));
        let text = render(&a, size.0, size.1);
        assert!(text.contains("leave the editor"), "{text}");
        a.update(code(KeyCode::Esc));
        assert!(a.overlay.is_none());
    }
}

#[test]
fn q_quits_from_a_review_and_a_second_ctrl_c_quits_from_the_question() {
    let mut a = app_reviewing_step2();
    assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
    assert_eq!(a.update(key('q')), vec![Effect::CancelRun, Effect::Quit]);
    assert!(a.quit);
    // While work runs Ctrl-C asks; the question names its keys and the real resume command.
    let mut b = app();
    b.update(code(KeyCode::Enter));
    session_started(&mut b);
    let ev = gripper_events();
    let i = nth(ev, 0, |e| matches!(e, Event::PromptSent { .. }));
    feed(&mut b, &ev[..=i]);
    assert!(b.session.running());
    assert!(b.update(ctrl('c')).is_empty());
    assert!(matches!(b.overlay, Some(Overlay::ConfirmQuit)));
    let text = render(&b, 100, 30);
    assert!(
        text.contains("Ctrl-C quit") && text.contains("Esc stay"),
        "{text}"
    );
    assert!(
        text.contains("--resume /tmp/pddl-forge-test-session"),
        "{text}"
    );
    assert!(!text.contains("--resume DIR"), "{text}");
    // Another key keeps the question; a second Ctrl-C quits.
    b.update(key('x'));
    assert!(matches!(b.overlay, Some(Overlay::ConfirmQuit)));
    assert_eq!(b.update(ctrl('c')), vec![Effect::CancelRun, Effect::Quit]);
}

#[test]
fn the_export_dialog_expands_the_home_and_keeps_its_errors_in_view() {
    let mut a = app_after_run();
    a.update(key('x'));
    for _ in 0..40 {
        a.update(code(KeyCode::Backspace));
    }
    type_text(&mut a, "~/out");
    let fx = a.update(code(KeyCode::Enter));
    assert_eq!(
        fx,
        vec![Effect::Command(Command::Export {
            dir: "/home/tester/out".into(),
            overwrite: false
        })]
    );
    a.update(Msg::Engine(Progress::Exported(Err(ExportError::Failed(
        "/home/tester/out is a file, not a directory: choose another directory".into(),
    )))));
    assert!(matches!(a.overlay, Some(Overlay::Export { .. })));
    for size in SIZES {
        let text = render(&a, size.0, size.1);
        assert!(text.contains("is a file, not a directory"), "{text}");
    }
    assert_eq!(a.notice.clone().unwrap().severity, Severity::Error);
    // Enter tries again; success closes the dialog and says where the files went, visible at
    // 80 columns.
    assert_eq!(a.update(code(KeyCode::Enter)).len(), 1);
    a.update(Msg::Engine(Progress::Exported(Ok(
        "/home/tester/out2".into()
    ))));
    assert!(a.overlay.is_none());
    let (msg, _) = bottom(&render(&a, 80, 24));
    assert!(msg.contains("exported to /home/tester/out2"), "{msg}");
    // Without a known home, `~` is refused rather than created as a directory named `~`.
    let mut b = app_after_run();
    b.opts.home = None;
    b.update(key('x'));
    for _ in 0..40 {
        b.update(code(KeyCode::Backspace));
    }
    type_text(&mut b, "~");
    assert!(b.update(code(KeyCode::Enter)).is_empty());
    assert!(b.notice_text().unwrap().contains("cannot expand ~"));
}

#[test]
fn exported_files_are_shared_and_a_file_in_the_way_is_named() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    let files = vec![("model.json".to_string(), "{}".to_string())];
    let out = tmp.path().join("out");
    pddl_forge::pipeline::outputs::write(&out, &files, false).unwrap();
    let mode = std::fs::metadata(out.join("model.json"))
        .unwrap()
        .permissions()
        .mode();
    // Readable by others, as the umask allows (the usual 022 gives 0644).
    let umask = {
        // SAFETY: umask has no memory-safety preconditions; it is set back at once.
        let m = unsafe { libc::umask(0o022) };
        unsafe { libc::umask(m) };
        m as u32
    };
    assert_eq!(mode & 0o777, 0o644 & !umask, "mode {mode:o}");
    let file = tmp.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    let Err(ExportError::Failed(e)) = pddl_forge::pipeline::outputs::write(&file, &files, false)
    else {
        panic!("a file is not a directory")
    };
    assert!(e.contains("is a file, not a directory"), "{e}");
    assert!(e.contains("plain"), "{e}");
}

#[test]
fn esc_in_the_editor_asks_before_it_discards_edits() {
    for size in SIZES {
        let mut a = sized(app_reviewing_step2(), size);
        a.update(key('e'));
        // No edits: Esc leaves at once (back to the review).
        a.update(code(KeyCode::Esc));
        assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
        a.update(key('e'));
        type_text(&mut a, "x");
        a.update(code(KeyCode::Esc));
        let Some(Overlay::Editor(ed)) = &a.overlay else {
            panic!("{size:?}: the first Esc keeps the editor")
        };
        assert!(ed.confirm_leave);
        let text = render(&a, size.0, size.1);
        assert!(text.contains("Esc again discards them"), "{text}");
        // Another key cancels the question; Esc asks again, and a second Esc leaves.
        a.update(code(KeyCode::Left));
        a.update(code(KeyCode::Esc));
        assert!(matches!(a.overlay, Some(Overlay::Editor(_))));
        a.update(code(KeyCode::Esc));
        assert!(matches!(a.overlay, Some(Overlay::Review { .. })));
    }
}

#[test]
fn the_plan_editor_shows_no_json_status() {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    session_started(&mut a);
    let ev = gripper_events();
    let i = nth(ev, 0, |e| matches!(e, Event::PlanTextProposed { .. }));
    feed(&mut a, &ev[..=i]);
    a.update(Msg::Engine(Progress::ReviewRequested));
    a.update(key('e'));
    let text = render(&a, 80, 24);
    assert!(text.contains("textual plan,"), "{text}");
    assert!(!text.contains("parses"), "{text}");
    assert!(text.contains("free text"), "{text}");
}

#[test]
fn the_live_check_list_scrolls_to_every_finding() {
    let mut a = sized(app_reviewing_step2(), (80, 24));
    a.update(key('e'));
    let n = match &a.overlay {
        Some(Overlay::Editor(ed)) => ed.diagnostics.len(),
        _ => panic!("the editor"),
    };
    assert!(n > 5, "{n}");
    let text = render(&a, 80, 24);
    assert!(
        text.contains(&format!(" of {n} (Ctrl-↑ Ctrl-↓ scroll)")),
        "{text}"
    );
    for _ in 0..n + 3 {
        a.update(Msg::Key(crossterm::event::KeyEvent::new(
            KeyCode::Down,
            crossterm::event::KeyModifiers::CONTROL,
        )));
    }
    let Some(Overlay::Editor(ed)) = &a.overlay else {
        panic!("the editor stays open")
    };
    assert_eq!(ed.diag_scroll, n - 1);
    let last = ed.diagnostics[n - 1].location();
    let text = render(&a, 80, 24);
    assert!(text.contains(&format!("{n}-{n} of {n}")), "{text}");
    let list: String = text.lines().rev().take(9).collect::<Vec<_>>().join("\n");
    assert!(list.contains(&last), "{last}: {list}");
    // The text itself was not touched by the list's keys.
    assert!(!ed.edited());
}

#[test]
fn start_notes_are_messages_at_once() {
    let mut o = opts();
    o.start_notes = vec![pddl_forge::tui::app::Notice {
        severity: Severity::Warning,
        text: "import: action costs dropped".into(),
    }];
    let a = App::new(o, pddl_forge::tui::theme::Theme::default());
    assert_eq!(a.notice_text(), Some("import: action costs dropped"));
    assert_eq!(a.messages.len(), 1);
    let (msg, _) = bottom(&render(&a, 80, 24));
    assert!(msg.contains("! import: action costs dropped"), "{msg}");
}

#[test]
fn the_step4_pane_keeps_every_explanation() {
    let mut a = app_after_run();
    let mut s = a.run.step4.clone().unwrap();
    let kind = pddl_forge::diagnostic::Code::parse("unreachable-action").unwrap();
    // Each unreachable action is said with its reason (as the analysis words its finding).
    for i in 0..7 {
        s.unreachable_actions.push(format!("a{i}"));
        s.findings.push(pddl_forge::diagnostic::Diagnostic::new(
            kind,
            format!("/actions/{i}"),
            format!(
                "The action 'a{i}' can never be applied in this problem: explanation number {i}."
            ),
            "",
        ));
    }
    a.run.step4 = Some(s);
    let rows = pddl_forge::tui::step4_rows::rows(&a.step4_pane(), 200);
    let text: Vec<String> = rows.rows.iter().map(|r| r.text()).collect();
    for i in 0..7 {
        assert!(
            text.iter()
                .any(|l| l.contains(&format!("explanation number {i}"))),
            "{text:?}"
        );
    }
    // And the pane scrolls to the last of its rows.
    a.update(key('4'));
    a.update(code(KeyCode::End));
    let last = a.step4_summary().unwrap().plan.len();
    let pane = render(&a, 80, 24);
    assert!(pane.contains(&format!("{last:>3} (")), "{pane}");
}

#[test]
fn an_unreadable_reply_names_one_line_and_enter_goes_there() {
    // Prose before the JSON: serde counts lines inside the JSON, the diagnostic in the reply.
    let reply = "Here is the model:\n\n```json\n{\n  \"domain\": \"gripper\",\n  \"types\": [\"ROOM\",]\n  oops\n}\n```\n";
    let (dir, state) = opened_session(reply);
    let mut a = app();
    a.update(Msg::OpenModel {
        text: reply.into(),
        label: "reply.txt".into(),
    });
    a.update(Msg::SessionStarted {
        dir,
        state: Box::new(state),
        worked: std::time::Duration::ZERO,
    });
    let d = a.shown_diagnostics()[0].clone();
    let line = d.line.expect("an unreadable reply has a line");
    assert!(
        !d.message.contains(" at line "),
        "one line number, the location's: {}",
        d.message
    );
    let shown = a.shown_json().unwrap().to_string();
    assert!(shown.lines().nth(line - 1).is_some());
    a.update(key('3'));
    a.update(code(KeyCode::Enter));
    assert_eq!(a.highlight_line, Some(line - 1));
    assert_eq!(a.focus, pddl_forge::tui::app::Pane::Model);
}

#[test]
fn long_model_lines_wrap_onto_marked_rows() {
    let long = CLEAN.replacen(
        "The robot moves from one room to another.",
        "The robot moves from one room to another, and this description goes on and on well past the edge of the pane to END_OF_THE_LINE.",
        1,
    );
    assert_ne!(long, CLEAN);
    let mut a = app();
    open(&mut a, &long);
    let at = a
        .shown_json()
        .unwrap()
        .lines()
        .position(|l| l.contains("END_OF_THE_LINE"))
        .unwrap();
    for size in SIZES {
        a.update(Msg::Resized(size.0, size.1));
        a.update(key('2'));
        for _ in 0..at {
            a.update(key('j'));
        }
        let text = render(&a, size.0, size.1);
        assert!(text.contains("↪ "), "{text}");
        assert!(text.contains("END_OF_THE_LINE"), "{text}");
        // End still reaches the last line of the model.
        a.update(key('2'));
        a.update(code(KeyCode::End));
        let text = render(&a, size.0, size.1);
        let last = long.trim_end().lines().last().unwrap().trim();
        let pane: Vec<&str> = text.lines().take(size.1 as usize / 2).collect();
        assert!(
            pane.iter().any(|l| l.contains(&format!("│{last}"))),
            "{text}"
        );
        a.update(code(KeyCode::Home));
    }
}

#[test]
fn an_info_does_not_hide_a_warning_before_the_next_key() {
    let mut a = app();
    a.opts.demo = true;
    a.update(key('g'));
    type_text(&mut a, "my own goal");
    a.update(code(KeyCode::Enter));
    session_started(&mut a); // says "session: ..." (info)
    assert!(a
        .notice_text()
        .unwrap()
        .contains("replays the scripted 'gripper' run"));
    assert!(a.messages.iter().any(|m| m.text.starts_with("session: ")));
    // After a key, the next message shows whatever its severity.
    a.update(key('1'));
    a.info("later");
    assert_eq!(a.notice_text(), Some("later"));
}

#[test]
fn long_diff_lines_wrap_onto_marked_rows() {
    let a = app_reviewing_step2();
    let [diff, _] = a.review_diff.as_ref().unwrap().rows([30, 30]);
    let text: Vec<String> = diff.iter().map(|r| r.text()).collect();
    assert!(text.iter().all(|t| t.chars().count() <= 30), "{text:?}");
    let cont = text
        .iter()
        .position(|t| t.starts_with("↪ "))
        .expect("a continued row");
    assert!(text[cont - 1].starts_with("+ ") || text[cont - 1].starts_with("↪ "));
}

#[test]
fn the_focused_review_column_is_marked_without_colour() {
    let mut a = sized(app_reviewing_step2(), (80, 24));
    assert!(render(&a, 80, 24).contains("▶ diff"));
    a.update(code(KeyCode::Tab));
    let text = render(&a, 80, 24);
    assert!(
        text.contains("▶ diagnostics") && !text.contains("▶ diff"),
        "{text}"
    );
}
