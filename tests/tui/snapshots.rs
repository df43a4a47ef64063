//! Text snapshots (insta) of every TUI screen and overlay at 80x24 and 160x48, rendered with
//! ratatui's `TestBackend`; and tiny terminals, where nothing may panic and the size notice shows.
//! Accept new snapshots with `INSTA_UPDATE=always cargo test --test tui snapshots::`, then review them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::tui_support;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::{Event, Progress, Script, Step};
use pddl_forge::tui::app::{App, Overlay, MIN_HEIGHT, MIN_WIDTH};
use pddl_forge::tui::msg::Msg;
use tui_support::*;

fn start() -> App {
    app()
}

/// Step 1 streaming: the prompt went out and about half of the plan text arrived.
fn mid_run() -> App {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    let ev = gripper_events();
    let i = nth(ev, 0, |e| matches!(e, Event::PromptSent { .. }));
    feed(&mut a, &ev[..=i]);
    a.update(Msg::Engine(Progress::Working {
        what: Step::Plan.label().into(),
    }));
    let plan = Script::shipped("gripper").unwrap().plan;
    let mut half = plan.len() / 2;
    while !plan.is_char_boundary(half) {
        half -= 1;
    }
    // In small chunks, as a live model streams.
    let chunk = 7;
    let mut at = 0;
    while at < half {
        let mut end = (at + chunk).min(half);
        while !plan.is_char_boundary(end) {
            end += 1;
        }
        a.update(Msg::Engine(Progress::Delta {
            step: Step::Plan,
            text: plan[at..end].to_string(),
        }));
        at = end;
    }
    a
}

fn review() -> App {
    app_reviewing_step2()
}

/// The finished run viewed at its first iteration, diagnostics focused, the second one selected.
fn diagnostics() -> App {
    let mut a = app_after_run();
    for _ in 0..a.run.timeline.len() {
        a.update(key('['));
    }
    a.update(key('3'));
    a.update(key('j'));
    a
}

/// The finished run's step 4 (from its journal), focused, the first plan step selected.
fn step4() -> App {
    let mut a = app_after_run();
    a.update(key('4'));
    step(&mut a, code(KeyCode::Right));
    assert!(a.trace().is_some());
    a
}

/// The same, stepped to the second-last plan step: the pane has scrolled to keep it in view.
fn step4_late() -> App {
    let mut a = step4();
    let n = a.step4_summary().unwrap().plan.len();
    for _ in 2..n {
        a.update(code(KeyCode::Right));
    }
    assert_eq!(a.plan_step, n - 1);
    a
}

fn help() -> App {
    let mut a = app_after_run();
    a.update(key('?'));
    a
}

fn editor() -> App {
    let mut a = app_reviewing_step2();
    a.update(key('e'));
    assert!(matches!(a.overlay, Some(Overlay::Editor(_))));
    a
}

fn export() -> App {
    let mut a = app_after_run();
    a.update(key('x'));
    assert!(matches!(a.overlay, Some(Overlay::Export { .. })));
    a
}

fn note() -> App {
    let mut a = app_reviewing_step2();
    a.update(key('n'));
    type_text(&mut a, "Use the ROOM type everywhere");
    a
}

fn confirm_quit() -> App {
    let mut a = mid_run();
    a.update(key('q'));
    a
}

fn zoomed() -> App {
    let mut a = app_after_run();
    a.update(key('2'));
    a.update(key('Z'));
    a
}

/// A model beyond STRIPS with an action no variant of which is reachable (a `forall` precondition
/// on a predicate nothing produces), a conditional effect that never fires, and a goal formula.
const ADL: &str = r#"{"domain": "rooms", "types": ["ROOM", "BALL"], "constants": [],
  "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "carry(b: BALL)", "glued(b: BALL)",
                 "polished(b: BALL)", "shipped()"],
  "actions": [
    {"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)"],
     "effects": ["not at_robby(from)", "at_robby(to)",
                 "forall(b: BALL): when(glued(b)): and(at(b, to), not at(b, from))"]},
    {"signature": "pick(b: BALL, r: ROOM)", "preconditions": ["at(b, r)", "at_robby(r)"],
     "effects": ["carry(b)", "not at(b, r)"]},
    {"signature": "drop(b: BALL, r: ROOM)", "preconditions": ["carry(b)", "at_robby(r)"],
     "effects": ["at(b, r)", "not carry(b)"]},
    {"signature": "ship(r: ROOM)", "preconditions": ["at_robby(r)", "forall(b: BALL): polished(b)"],
     "effects": ["shipped()"]}
  ],
  "problem": {"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL", "b2: BALL"],
    "init": ["at_robby(rooma)", "at(b1, rooma)", "at(b2, rooma)"],
    "goal": ["forall(b: BALL): at(b, roomb)"]}}"#;

/// Step 4 on that model (the built-in planner, timing zeroed), focused.
fn step4_adl() -> App {
    let mut a = app();
    open(&mut a, ADL);
    a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
        job: None,
        summary: step4_of(ADL),
    }))));
    a.update(key('4'));
    assert!(a.step4_summary().is_some());
    a
}

/// The robot reaches a room only through a door that needs a shiny key nothing makes: the goal
/// waits on drop ← at_robby ← move ← unlocked ← unlock ← shiny.
pub const LOCKED: &str = r#"{"domain": "locked", "types": ["ROOM", "BALL", "GRIPPER"], "constants": [],
 "predicates": ["at_robby(room: ROOM)", "at(ball: BALL, room: ROOM)",
                "carry(ball: BALL, gripper: GRIPPER)", "unlocked(room: ROOM)", "shiny(room: ROOM)"],
 "actions": [
  {"signature": "move(to: ROOM)", "preconditions": ["unlocked(to)"], "effects": ["at_robby(to)"]},
  {"signature": "unlock(room: ROOM)", "preconditions": ["shiny(room)"], "effects": ["unlocked(room)"]},
  {"signature": "drop(ball: BALL, room: ROOM, gripper: GRIPPER)",
   "preconditions": ["carry(ball, gripper)", "at_robby(room)"],
   "effects": ["at(ball, room)", "not carry(ball, gripper)"]}],
 "problem": {"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "ball1: BALL", "left: GRIPPER"],
   "init": ["carry(ball1, left)"], "goal": ["at(ball1, roomb)"]}}"#;

/// Step 4 on that model, its pane focused: the goal said once, with its chain and what to do.
pub fn step4_goal() -> App {
    let mut a = app();
    open(&mut a, LOCKED);
    a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
        job: None,
        summary: step4_of(LOCKED),
    }))));
    a.update(key('4'));
    assert!(a.step4_summary().is_some());
    a
}

/// The same with the diagnostics pane focused: step 4's findings listed beside the checker's.
fn diagnostics_step4() -> App {
    let mut a = step4_goal();
    a.update(key('3'));
    a
}

/// The behaviour stage, the failing case selected with its evidence.
fn behaviour() -> App {
    let mut a = crate::behaviour_stage::stage_app();
    a.update(key('5'));
    a.update(code(KeyCode::Down));
    a
}

/// A named screen and how to get the app into it.
type Screen = (&'static str, fn() -> App);

const SCREENS: &[Screen] = &[
    ("start", start),
    ("mid_run", mid_run),
    ("review", review),
    ("diagnostics", diagnostics),
    ("step4", step4),
    ("step4_late", step4_late),
    ("step4_adl", step4_adl),
    ("step4_goal", step4_goal),
    ("diagnostics_step4", diagnostics_step4),
    ("step4_improving", crate::step4_improve::improving_app),
    ("step4_improved", crate::step4_improve::improved_app),
    ("help", help),
    ("editor", editor),
    ("export", export),
    ("note", note),
    ("confirm_quit", confirm_quit),
    ("zoomed", zoomed),
    ("behaviour", behaviour),
];

#[test]
fn snapshots_80x24_100x30_and_160x48() {
    for (name, make) in SCREENS {
        let a = make();
        for (w, h) in [(80u16, 24u16), (100, 30), (160, 48)] {
            let text = render(&a, w, h);
            assert_eq!(text.lines().count(), h as usize);
            insta::assert_snapshot!(format!("{name}_{w}x{h}"), text);
        }
    }
}

/// The screens the README shows (with the demo provider, as a new user sees them), at 100x30.
/// `tests/project/readme.rs` checks that each README screen block is its snapshot, so they cannot drift.
const README_SCREENS: &[Screen] = &[
    ("readme_review", review),
    ("readme_diagnostics", diagnostics),
    ("readme_step4", step4_late),
];

#[test]
fn readme_screens_100x30() {
    for (name, make) in README_SCREENS {
        let mut a = make();
        a.opts.demo = true;
        insta::assert_snapshot!(*name, render(&a, 100, 30));
    }
}

#[test]
fn the_screens_show_what_they_claim() {
    // Independent of the snapshots: a few facts about each screen's text at 160x48.
    let r = |a: &App| render(a, 160, 48);
    assert!(r(&start()).contains("gripper"));
    let mid = r(&mid_run());
    assert!(mid.contains("streaming"), "{mid}");
    assert!(mid.contains("step 1: textual plan"), "{mid}");
    assert!(r(&review()).contains("Iteration 0, proposed by the LLM"));
    assert!(r(&diagnostics()).contains("▶ "));
    assert!(r(&step4()).contains("state after step 1"));
    let a = step4_late();
    let (k, late) = (a.plan_step, render(&a, 80, 24));
    assert!(
        late.contains(&format!("▶{k:>3} ")) && late.contains(&format!("state after step {k}:")),
        "{late}"
    );
    let adl = r(&step4_adl());
    assert!(
        adl.contains("never applicable: ship") && adl.contains("never fires"),
        "{adl}"
    );
    assert!(!adl.contains("__goal") && !adl.contains("__rule"), "{adl}");
    // The unreachable goal said once, with its chain to the root and what to do.
    let mut zoomed = step4_goal();
    zoomed.update(key('Z'));
    let goal = r(&zoomed);
    assert_eq!(goal.matches("at(ball1, roomb)").count(), 1, "{goal}");
    assert!(
        goal.contains("← drop ← at_robby ← move ← unlocked ← unlock ← shiny")
            && goal.contains("to do: Either add 'shiny'"),
        "{goal}"
    );
    assert!(!goal.contains("unreachable action:"), "{goal}");
    let diags = r(&diagnostics_step4());
    assert!(!diags.contains("no findings"), "{diags}");
    // Each root once: the goal's finding names the actions its root blocks, which are not listed
    // again at the same root.
    assert!(
        diags.contains("Reachability: step 4, this problem (2)")
            && diags.contains("Because of this root"),
        "{diags}"
    );
    assert!(r(&help()).contains("Keys"));
    assert!(r(&editor()).contains("Editing"));
    assert!(r(&export()).contains("Final check"));
    assert!(r(&note()).contains("Use the ROOM type everywhere"));
    assert!(r(&confirm_quit()).contains("Quit anyway?"));
}

/// Step 1 streaming longer than the plan pane is tall: the pane follows the newest text (as the
/// model pane does) instead of staying at its first lines.
#[test]
fn the_plan_pane_follows_a_streaming_step_1() {
    let a = mid_run();
    let last = a
        .stream
        .split_whitespace()
        .last()
        .expect("text streamed")
        .to_string();
    let first = a.stream.lines().next().unwrap().to_string();
    let text = render(&a, 80, 24);
    let pane: String = text
        .lines()
        .take(14)
        .map(|l| l.chars().take(32).collect::<String>())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(pane.contains(&last), "{last:?} not in view:\n{pane}");
    assert!(!pane.contains(&first[..20]), "still at the top:\n{pane}");
}

#[test]
fn the_status_line_has_no_clock_time() {
    for (name, make) in SCREENS {
        let text = render(&make(), 160, 48);
        assert!(text.contains("00:00"), "{name}: the elapsed time moved");
    }
}

#[test]
fn tiny_terminals_show_the_size_notice() {
    for (name, make) in SCREENS {
        let a = make();
        let one = render(&a, 1, 1);
        assert_eq!(one, "p\n", "{name} at 1x1");
        let small = render(&a, 20, 5);
        assert!(small.contains("pddl-forge needs"), "{name} 20x5:\n{small}");
        let below = render(&a, MIN_WIDTH - 1, MIN_HEIGHT - 1);
        assert!(
            below.contains(&format!("at least {MIN_WIDTH}x{MIN_HEIGHT}"))
                && below.contains(&format!("{}x{}", MIN_WIDTH - 1, MIN_HEIGHT - 1)),
            "{name} 59x15:\n{below}"
        );
        // One short in either direction is still too small.
        assert!(render(&a, MIN_WIDTH - 1, 40).contains("pddl-forge needs"));
        assert!(render(&a, 120, MIN_HEIGHT - 1).contains("pddl-forge needs"));
        let at_min = render(&a, MIN_WIDTH, MIN_HEIGHT);
        assert!(!at_min.contains("pddl-forge needs"), "{name}:\n{at_min}");
    }
}

#[test]
fn no_size_panics() {
    let widths = [
        0u16, 1, 2, 3, 5, 8, 20, 40, 59, 60, 61, 62, 63, 66, 79, 80, 81, 200,
    ];
    let heights = [0u16, 1, 2, 3, 5, 10, 15, 16, 17, 18, 19, 20, 23, 25, 60];
    for (name, make) in SCREENS {
        let a = make();
        for &w in &widths {
            for &h in &heights {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| render(&a, w, h)));
                assert!(r.is_ok(), "{name} panicked at {w}x{h}");
            }
        }
    }
}

/// The export dialog at 80x24 with a final check longer than the screen: the destination being
/// typed and the keys stay visible (typed keys were going into a field pushed off the dialog), and
/// the findings scroll above them.
#[test]
fn the_export_dialog_keeps_its_field_and_keys_in_view_at_80x24() {
    let mut model: serde_json::Value = serde_json::from_str(CLEAN).unwrap();
    let preds = model["predicates"].as_array_mut().unwrap();
    for i in 0..25 {
        preds.push(serde_json::json!(format!("spare{i}(ball: BALL)")));
    }
    let mut a = app();
    open(&mut a, &model.to_string());
    a.update(key('x'));
    let screen = render(&a, 80, 24);
    assert!(screen.contains("pddl-forge-export▏"), "{screen}");
    assert!(screen.contains("Enter export"), "{screen}");
    assert!(screen.contains("rows 1-"), "{screen}");
    assert!(screen.contains("'spare0'"), "{screen}");
    a.update(key('q'));
    let screen = render(&a, 80, 24);
    assert!(screen.contains("pddl-forge-exportq▏"), "{screen}");
    for _ in 0..4 {
        a.update(code(KeyCode::Down));
    }
    let screen = render(&a, 80, 24);
    assert!(screen.contains("rows 5-"), "{screen}");
    assert!(!screen.contains("'spare0'"), "{screen}");
    a.update(code(KeyCode::End));
    let screen = render(&a, 80, 24);
    assert!(screen.contains("'spare24'"), "{screen}");
    assert!(screen.contains("pddl-forge-exportq▏") && screen.contains("Enter export"));
}

/// A note longer than its box shows its end, where the next typed character goes.
#[test]
fn a_long_note_shows_where_typing_goes() {
    let mut a = app_reviewing_step2();
    a.update(key('n'));
    let long = "use the ROOM type everywhere and ".repeat(8) + "THE-END";
    type_text(&mut a, &long);
    let screen = render(&a, 80, 24);
    assert!(screen.contains("THE-END▏"), "{screen}");
}

/// Every overlay is drawn in the theme's colours: its cells have the theme's background (not the
/// terminal's default, which put the light theme's dark text on a dark terminal's black), and the
/// help's key column the theme's key colour.
#[test]
fn overlays_are_drawn_in_the_theme_colours() {
    use ratatui::backend::TestBackend;
    use ratatui::style::Color;
    use ratatui::Terminal;
    let theme = pddl_forge::tui::theme::Theme::builtin("light").unwrap();
    let bg = theme.base().bg.unwrap();
    let key_fg = theme
        .json(pddl_forge::tui::theme::JsonRole::Key)
        .fg
        .unwrap();
    assert_ne!(bg, Color::Reset);
    for (name, make) in [
        ("help", help as fn() -> App),
        ("review", review),
        ("export", export),
        ("note", note),
        ("confirm_quit", confirm_quit),
        ("editor", editor),
    ] {
        let mut a = make();
        a.theme = theme.clone();
        let mut t = Terminal::new(TestBackend::new(100, 30)).unwrap();
        t.draw(|f| pddl_forge::tui::view::render(&a, f)).unwrap();
        let buf = t.backend().buffer();
        let reset: Vec<(u16, u16)> = (0..30)
            .flat_map(|y| (0..100).map(move |x| (x, y)))
            .filter(|&(x, y)| buf[(x, y)].bg == Color::Reset)
            .collect();
        assert!(
            reset.is_empty(),
            "{name}: {} cell(s) with the terminal's background, first at {:?}",
            reset.len(),
            reset.first()
        );
        if name == "help" {
            // The key column: the cells of a binding's keys.
            let text = tui_support::buffer_text(buf);
            let (y, line) = text
                .lines()
                .enumerate()
                .find(|(_, l)| l.contains("  ?  ") || l.contains("│  ?"))
                .expect("the help lists ?");
            let x = line.chars().position(|c| c == '?').unwrap() as u16;
            assert_eq!(buf[(x, y as u16)].fg, key_fg, "{line}");
        }
    }
}

/// Without colour (NO_COLOR) the start screen's selection still shows: it is marked with `▶`.
#[test]
fn the_start_screens_selection_shows_without_colour() {
    let mut a = start();
    let screen = render(&a, 80, 24);
    assert!(screen.contains("▶ gripper"), "{screen}");
    a.update(code(KeyCode::Down));
    let screen = render(&a, 80, 24);
    assert!(!screen.contains("▶ gripper"), "{screen}");
    assert!(screen.contains("▶ pizza"), "{screen}");
}

/// The start screen offers the sessions directory's recent sessions; with the demo note and three of
/// them it still fits 80x24 (the last line is the selected row's own line), and Enter on one asks
/// for its resume.
#[test]
fn the_start_screen_offers_recent_sessions() {
    use pddl_forge::pipeline::recent::RecentSession;
    use pddl_forge::tui::msg::Effect;
    let mut o = opts();
    o.demo = true;
    o.demo_note = Some(
        "demo provider: no live model is configured — scripted replay, not a live model".into(),
    );
    o.recent = (1..=3)
        .map(|i| RecentSession {
            dir: std::path::PathBuf::from(format!("/tmp/sessions/179816892{i}-gripper")),
            name: format!("179816892{i}-gripper"),
            label: if i == 2 {
                "A robot must carry three balls to the other room, one in each gripper, quickly"
                    .into()
            } else {
                "gripper".into()
            },
        })
        .collect();
    let mut a = App::new(o, pddl_forge::tui::theme::Theme::default());
    for _ in 0..7 {
        a.update(code(KeyCode::Down));
    }
    let screen = render(&a, 80, 24);
    insta::assert_snapshot!("start_recent_80x24", screen);
    assert!(screen.contains("▶ resume 1798168922-gripper"), "{screen}");
    assert!(
        screen.contains("Enter resumes the session in /tmp/sessions/1798168922-gripper"),
        "{screen}"
    );
    let effects = a.update(code(KeyCode::Enter));
    assert!(
        effects.contains(&Effect::Resume("/tmp/sessions/1798168922-gripper".into())),
        "{effects:?}"
    );
}
