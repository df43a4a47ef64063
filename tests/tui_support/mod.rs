//! Shared helpers for the TUI tests and benchmark: synthetic keys, a deterministic gripper run
//! (the real engine on the demo backend, replayed from its journal), and rendering to text.
#![allow(clippy::unwrap_used, clippy::expect_used, dead_code)]

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use pddl_forge::pipeline::{
    Backend, Command, Demo, Engine, EngineOptions, Event, PlanSummary, Progress, RunState, Script,
};
use pddl_forge::tui::app::{App, AppOptions};
use pddl_forge::tui::msg::{Effect, Msg};
use pddl_forge::tui::theme::Theme;
use ratatui::backend::TestBackend;
use ratatui::Terminal;
use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Duration;
use tokio::sync::mpsc;

pub const CLEAN: &str = include_str!("../fixtures/models/gripper.json");
pub const BROKEN: &str = include_str!("../fixtures/models/gripper-llm-mistakes.json");

/// The broken gripper model plus an unused predicate and a duplicated object (warnings).
pub fn broken_with_warnings() -> String {
    let s = BROKEN
        .replace(
            "\"carry(ball: BALL, gripper: GRIPPER)\",",
            "\"carry(ball: BALL, gripper: GRIPPER)\",\n    \"lonely(ball: BALL)\",",
        )
        .replace("\"ball3: BALL\",", "\"ball3: BALL\", \"ball3: BALL\",");
    assert_ne!(s, BROKEN);
    s
}

/// A key press as crossterm reports it (upper-case letters carry SHIFT).
pub fn key(c: char) -> Msg {
    let mods = if c.is_ascii_uppercase() {
        KeyModifiers::SHIFT
    } else {
        KeyModifiers::NONE
    };
    Msg::Key(KeyEvent::new(KeyCode::Char(c), mods))
}

pub fn code(c: KeyCode) -> Msg {
    Msg::Key(KeyEvent::new(c, KeyModifiers::NONE))
}

pub fn ctrl(c: char) -> Msg {
    Msg::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL))
}

pub fn opts() -> AppOptions {
    AppOptions {
        provider: "openai".into(),
        model: "test-model".into(),
        demo: false,
        demo_note: None,
        export_dir: std::path::PathBuf::from("/tmp/pddl-forge-export"),
        home: Some(std::path::PathBuf::from("/home/tester")),
        start_notes: Vec::new(),
        mouse: true,
        fast_downward: false,
        recent: Vec::new(),
    }
}

pub fn app() -> App {
    App::new(opts(), Theme::default())
}

/// The state of a session opened on `json` by the real engine (as the shell starts it for
/// `--open`), in a session directory kept for the test binary's life.
pub fn opened_session(json: &str) -> (PathBuf, RunState) {
    let dir = tempfile::tempdir().unwrap().keep();
    let mut e = Engine::start(
        &dir,
        demo_backend("gripper"),
        EngineOptions::default(),
        "(opened test.json)",
        None,
    )
    .unwrap();
    e.open_model(json, "test.json").unwrap();
    (dir, e.state().clone())
}

/// Opens a model as `--open` does, through `App::update`: the app asks for a session, the real
/// engine opens it, and the app is told the session started. Panics when it cannot be read.
pub fn open(app: &mut App, json: &str) {
    let fx = app.update(Msg::OpenModel {
        text: json.to_string(),
        label: "test.json".into(),
    });
    assert!(
        matches!(fx[..], [Effect::OpenSession { .. }]),
        "opening a model asks for a session: {fx:?}"
    );
    let (dir, state) = opened_session(json);
    assert!(state.current.is_some(), "the model can be read");
    assert!(app
        .update(Msg::SessionStarted {
            dir,
            state: Box::new(state),
            worked: std::time::Duration::ZERO,
        })
        .is_empty());
    assert_eq!(app.screen, pddl_forge::tui::app::Screen::Main);
}

pub fn demo_backend(scenario: &str) -> Backend {
    Backend::Demo(Demo {
        script: Script::shipped(scenario).expect("a shipped script"),
        chunk_delay: Duration::ZERO,
    })
}

/// The app driven together with a real engine in human mode, as the shell does: effects that
/// are commands go to the engine, and what the engine reports is fed back into `App::update`.
pub struct Live {
    pub app: App,
    pub dir: PathBuf,
    rt: tokio::runtime::Runtime,
    commands: Option<mpsc::UnboundedSender<Command>>,
    progress: mpsc::UnboundedReceiver<Progress>,
    engine: Option<tokio::task::JoinHandle<()>>,
}

impl Live {
    fn spawn(app: App, engine: Engine) -> Live {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        let (ptx, prx) = mpsc::unbounded_channel();
        let (ctx, crx) = mpsc::unbounded_channel();
        let dir = engine.dir().to_path_buf();
        let state = engine.state().clone();
        let mut engine = engine.with_progress(ptx).with_commands(crx);
        let handle = rt.spawn(async move {
            let _ = engine.run().await;
        });
        let mut live = Live {
            app,
            dir: dir.clone(),
            rt,
            commands: Some(ctx),
            progress: prx,
            engine: Some(handle),
        };
        live.app.update(Msg::SessionStarted {
            dir,
            state: Box::new(state),
            worked: std::time::Duration::ZERO,
        });
        live
    }

    /// A session opened on `json` (`--open`), idle.
    pub fn open(json: &str) -> Live {
        Live::open_with(json, EngineOptions::default())
    }

    /// The same, the engine with these options.
    pub fn open_with(json: &str, opts: EngineOptions) -> Live {
        let mut app = app();
        app.update(Msg::OpenModel {
            text: json.into(),
            label: "test.json".into(),
        });
        let dir = tempfile::tempdir().unwrap().keep();
        let mut e = Engine::start(
            &dir,
            demo_backend("gripper"),
            opts,
            "(opened test.json)",
            None,
        )
        .unwrap();
        e.open_model(json, "test.json").unwrap();
        let mut live = Live::spawn(app, e);
        live.settle();
        live
    }

    /// A demo scenario run from the start screen, every proposal accepted (automatic mode), idle.
    pub fn finished(scenario: &str) -> Live {
        let mut app = app();
        app.auto = true;
        let s = pddl_forge::pipeline::scenario::scenario(scenario).unwrap();
        app.update(Msg::StartRun {
            goal: s.goal.into(),
            scenario: Some(s.name.into()),
        });
        let dir = tempfile::tempdir().unwrap().keep();
        let e = Engine::start(
            &dir,
            demo_backend(scenario),
            EngineOptions::default(),
            s.goal,
            Some(s.name),
        )
        .unwrap();
        let mut live = Live::spawn(app, e);
        live.until(|p| *p == Progress::Idle);
        live.app.auto = false;
        live
    }

    /// A demo scenario run from the start screen in review mode, up to its first review.
    pub fn reviewing(scenario: &str) -> Live {
        let mut app = app();
        let s = pddl_forge::pipeline::scenario::scenario(scenario).unwrap();
        app.update(Msg::StartRun {
            goal: s.goal.into(),
            scenario: Some(s.name.into()),
        });
        let dir = tempfile::tempdir().unwrap().keep();
        let e = Engine::start(
            &dir,
            demo_backend(scenario),
            EngineOptions::default(),
            s.goal,
            Some(s.name),
        )
        .unwrap();
        let mut live = Live::spawn(app, e);
        live.until(|p| *p == Progress::ReviewRequested);
        live
    }

    /// The session journaled in `dir` resumed in a new app (as `--resume` does), up to its first
    /// review or idleness.
    pub fn resumed(dir: &std::path::Path, scenario: &str) -> Live {
        let e = Engine::resume(dir, demo_backend(scenario), EngineOptions::default()).unwrap();
        let mut app = app();
        app.update(Msg::Resume(dir.to_path_buf()));
        let mut live = Live::spawn(app, e);
        live.settle();
        live
    }

    /// Sends a message to the app and performs its effects as the shell would.
    pub fn send(&mut self, m: Msg) -> Vec<Effect> {
        let fx = self.app.update(m);
        for e in &fx {
            match e {
                Effect::Command(c) => {
                    let _ = self.commands.as_ref().unwrap().send(c.clone());
                }
                Effect::RunStep4 { .. } => {
                    let _ = self
                        .commands
                        .as_ref()
                        .unwrap()
                        .send(Command::Plan(pddl_forge::pipeline::Planner::Builtin));
                }
                Effect::CancelRun => self.commands = None,
                Effect::TracePlan { .. } => traced(&mut self.app, e),
                _ => {}
            }
        }
        fx
    }

    /// Feeds what the engine reports until `want` matches one report (30 s at most).
    pub fn until(&mut self, want: impl Fn(&Progress) -> bool) {
        let deadline = std::time::Instant::now() + Duration::from_secs(30);
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            let p = self
                .rt
                .block_on(async { tokio::time::timeout(left, self.progress.recv()).await })
                .expect("the engine answered in time")
                .expect("the engine runs");
            let hit = want(&p);
            let fx = self.app.update(Msg::Engine(p));
            for e in fx {
                if let Effect::Command(c) = e {
                    let _ = self.commands.as_ref().unwrap().send(c);
                }
            }
            if hit {
                return;
            }
        }
    }

    /// Until the engine is idle (or waits for a review).
    pub fn settle(&mut self) {
        self.until(|p| matches!(p, Progress::Idle | Progress::ReviewRequested));
    }

    /// Until step 4 finished.
    pub fn planned(&mut self) {
        self.until(|p| matches!(p, Progress::Event(e) if matches!(**e, Event::Planned { .. })));
    }

    /// Quits as the shell does (the engine's commands close) and waits for the engine to end.
    pub fn quit(mut self) -> (PathBuf, App) {
        self.commands = None;
        if let Some(h) = self.engine.take() {
            self.rt
                .block_on(async { tokio::time::timeout(Duration::from_secs(30), h).await })
                .expect("the engine ends once its commands are gone")
                .unwrap();
        }
        while let Ok(p) = self.progress.try_recv() {
            self.app.update(Msg::Engine(p));
        }
        (self.dir, self.app)
    }
}

/// Answers an `Effect::TracePlan` as the shell does (here on this thread, at once).
pub fn traced(app: &mut App, e: &Effect) {
    if let Effect::TracePlan { id, model, plan } = e {
        let trace = pddl_forge::tui::plan_trace::plan_trace(model, plan).map(Box::new);
        assert!(app.update(Msg::PlanTraced { id: *id, trace }).is_empty());
    }
}

/// Sends `m` and answers the plan traces it asks for; returns its effects.
pub fn step(app: &mut App, m: Msg) -> Vec<Effect> {
    let fx = app.update(m);
    for e in &fx {
        traced(app, e);
    }
    fx
}

/// Types each character of `text` as a key press; returns every effect.
pub fn type_text(app: &mut App, text: &str) -> Vec<pddl_forge::tui::msg::Effect> {
    text.chars().flat_map(|c| app.update(key(c))).collect()
}

/// Every timing in an event set to zero, so what the TUI shows is deterministic.
fn zero_times(e: &mut Event) {
    match e {
        Event::ResponseReceived { seconds, .. } | Event::LlmFailed { seconds, .. } => {
            *seconds = 0.0
        }
        Event::Planned { summary, .. } => summary.seconds = 0.0,
        _ => {}
    }
}

/// The journal of a real headless gripper run on the demo backend (every proposal accepted),
/// with timings zeroed. Computed once per test binary.
pub fn gripper_events() -> &'static [Event] {
    static EVENTS: OnceLock<Vec<Event>> = OnceLock::new();
    EVENTS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let backend = Backend::Demo(Demo {
            script: Script::shipped("gripper").expect("gripper script"),
            chunk_delay: Duration::ZERO,
        });
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async {
            let mut e = Engine::start(
                dir.path(),
                backend,
                EngineOptions::default(),
                pddl_forge::pipeline::scenario::SCENARIOS[0].goal,
                Some("gripper"),
            )
            .unwrap();
            e.run().await.unwrap();
        });
        pddl_forge::pipeline::journal::replay(dir.path())
            .unwrap()
            .events
            .into_iter()
            .map(|v| {
                let mut e: Event = serde_json::from_value(v).unwrap();
                zero_times(&mut e);
                e
            })
            .collect()
    })
}

pub fn engine(e: &Event) -> Msg {
    Msg::Engine(Progress::Event(Box::new(e.clone())))
}

/// Feeds events into the app; panics if any of them asks for an effect (events never should).
pub fn feed(app: &mut App, events: &[Event]) {
    for e in events {
        let fx = app.update(engine(e));
        assert!(fx.is_empty(), "an engine event produced effects: {fx:?}");
    }
}

/// Index of the `n`-th (0-based) event matching `pred`.
pub fn nth(events: &[Event], n: usize, pred: impl Fn(&Event) -> bool) -> usize {
    events
        .iter()
        .enumerate()
        .filter(|(_, e)| pred(e))
        .nth(n)
        .map(|(i, _)| i)
        .expect("no such event")
}

pub fn is_model_proposed(e: &Event) -> bool {
    matches!(e, Event::ModelProposed { .. })
}

/// What the shell tells the app once the engine of a new session runs (its state before any event).
pub fn session_started(a: &mut App) {
    let fx = a.update(Msg::SessionStarted {
        dir: PathBuf::from("/tmp/pddl-forge-test-session"),
        state: Box::default(),
        worked: std::time::Duration::ZERO,
    });
    assert!(fx.is_empty());
}

/// An app in the middle of the gripper run: the step-2 proposal waits for review, overlay open.
/// The run was started from the start screen (Enter on gripper), as a user would.
pub fn app_reviewing_step2() -> App {
    let mut a = app();
    let fx = a.update(code(KeyCode::Enter));
    assert_eq!(fx.len(), 1);
    session_started(&mut a);
    let ev = gripper_events();
    let i = nth(ev, 0, is_model_proposed);
    feed(&mut a, &ev[..=i]);
    assert!(a.update(Msg::Engine(Progress::ReviewRequested)).is_empty());
    a
}

/// The whole gripper run fed in, then `RunEnded`: the app owns the final model.
pub fn app_after_run() -> App {
    let mut a = app();
    a.update(code(KeyCode::Enter));
    session_started(&mut a);
    feed(&mut a, gripper_events());
    // As the engine in human mode reports the end of a run: it is idle and waits for commands.
    a.update(Msg::Engine(Progress::Idle));
    a
}

/// Step 4 on a model with the built-in planner (what the runtime does for `Effect::RunStep4`),
/// timing zeroed.
pub fn step4_of(json: &str) -> PlanSummary {
    let model = pddl_forge::model::read_model(json).model.expect("model");
    let dir = tempfile::tempdir().unwrap();
    let mut s = pddl_forge::pipeline::engine::summarize(
        &model,
        &pddl_forge::pipeline::Planner::Builtin,
        &pddl_forge::plan::Limits::with_timeout(Duration::from_secs(30)),
        dir.path(),
    );
    s.seconds = 0.0;
    s
}

/// A buffer as text: one line per row, each row the cells' symbols (wide symbols skip the cells
/// they cover), trailing spaces trimmed.
pub fn buffer_text(buf: &ratatui::buffer::Buffer) -> String {
    let w = buf.area.width as usize;
    let mut out = String::new();
    if w == 0 {
        return out;
    }
    for row in buf.content.chunks(w) {
        let mut line = String::new();
        let mut skip = 0usize;
        for c in row {
            if skip == 0 {
                line.push_str(c.symbol());
            }
            let width = unicode_width(c.symbol());
            skip = skip.max(width).saturating_sub(1);
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// Display width of a cell symbol: ratatui puts a wide symbol in one cell and blanks the next.
fn unicode_width(s: &str) -> usize {
    s.chars()
        .map(|c| {
            let c = c as u32;
            // East Asian wide and emoji ranges (enough for what the TUI draws).
            let wide = (0x1100..=0x115F).contains(&c)
                || (0x2E80..=0xA4CF).contains(&c)
                || (0xAC00..=0xD7A3).contains(&c)
                || (0xF900..=0xFAFF).contains(&c)
                || (0xFE30..=0xFE4F).contains(&c)
                || (0xFF00..=0xFF60).contains(&c)
                || (0xFFE0..=0xFFE6).contains(&c)
                || (0x1F300..=0x1FAFF).contains(&c)
                || (0x20000..=0x3FFFD).contains(&c);
            if wide {
                2
            } else {
                1
            }
        })
        .sum::<usize>()
        .max(1)
}

/// Renders the app into a `w` x `h` test terminal and returns the screen as text.
pub fn render(app: &App, w: u16, h: u16) -> String {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| pddl_forge::tui::view::render(app, f)).unwrap();
    buffer_text(t.backend().buffer())
}
