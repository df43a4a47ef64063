//! The interactive TUI (ratatui + crossterm + tui-textarea): a thin shell around `App::update`.
//! This file owns the terminal (raw mode, alternate screen, mouse, panic restore, Ctrl-Z) and runs
//! effects: engine runs as supervised tokio tasks (a panic in one ends its run with an error on the
//! screen), step 4 in `spawn_blocking` with a cancel flag, exports. It
//! never writes into `App`: what it learns (a tick, a key, a started session, the start flags) goes in
//! as a `Msg` through `App::update`, and it performs the effects that come back. The UI never blocks,
//! and quitting never waits for a planner.

pub mod align_rows;
pub mod app;
pub mod behaviour_rows;
pub mod editor;
pub mod geometry;
pub mod json_lines;
pub mod keymap;
pub mod list_rows;
pub mod msg;
pub mod plan_trace;
pub mod review_rows;
pub mod safe_backend;
pub mod stage_state;
pub mod stage_steps;
pub mod step4_rows;
pub mod theme;
pub mod view;
pub mod wrap;

use crate::pipeline::{
    Backend, Command, Engine, EngineError, EngineOptions, Planner, RunReport, RunState,
};
use app::{App, AppOptions};
use crossterm::event::{self, DisableMouseCapture, EnableMouseCapture, Event as TermEvent};
use crossterm::execute;
use crossterm::terminal::{self, EnterAlternateScreen, LeaveAlternateScreen};
use msg::{Effect, Msg};
use ratatui::backend::CrosstermBackend;
use ratatui::Terminal;
use safe_backend::SafeBackend;
use std::future::Future;
use std::io::{stdout, IsTerminal};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tokio_util::sync::CancellationToken;

/// Makes a backend for a new run (the demo picks its script by scenario).
pub type BackendFactory = Arc<dyn Fn(Option<&str>) -> anyhow::Result<Backend> + Send + Sync>;
/// Makes the backend a session was made with, for its resume (refused when unavailable).
pub type ResumeFactory =
    Arc<dyn Fn(&std::path::Path, &RunState) -> anyhow::Result<Backend> + Send + Sync>;

/// Why an engine task ended without its report, as the screen says it.
#[derive(Debug, thiserror::Error)]
pub enum EngineEnded {
    /// The engine stopped on an error of its own (a cancel, a journal it cannot write, ...).
    #[error(transparent)]
    Failed(#[from] EngineError),
    /// The engine's task panicked, with the panic's message.
    #[error("the engine stopped: {0}")]
    Panicked(String),
    /// The engine's task was cancelled before it ended.
    #[error("the engine stopped: its task was cancelled")]
    Aborted,
}

/// Why a session could not start, as the screen says it (after "cannot start: ").
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// No backend for the run (no API key, an unknown provider, ...): the factory's error with its
    /// causes.
    #[error("{0}")]
    Backend(String),
    /// The engine refused to start or resume the session (a directory it cannot make, a session in
    /// use, a journal it distrusts, ...), with the causes of its error.
    #[error("{}", with_causes(.0))]
    Engine(EngineError),
}

impl StartError {
    /// A backend factory's error, with its causes as `{:#}` gives them.
    pub fn backend(e: &anyhow::Error) -> StartError {
        StartError::Backend(format!("{e:#}"))
    }
}

/// An error and each of its causes, joined by ": ".
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

/// How the shell gets backends: for a new run, and for a resumed session.
pub struct Backends {
    pub start: BackendFactory,
    pub resume: ResumeFactory,
}

/// Everything the TUI starts with.
pub struct TuiStart {
    pub backends: Backends,
    pub engine: EngineOptions,
    pub app: AppOptions,
    pub theme: theme::Theme,
    /// Start a run at once.
    pub run: Option<(String, Option<String>)>,
    /// Open a model (JSON text, and what it was read from) without any LLM.
    pub open: Option<(String, String)>,
    pub resume: Option<PathBuf>,
    /// Where each run's session directory is created.
    pub sessions: PathBuf,
}

fn restore_terminal() {
    let _ = terminal::disable_raw_mode();
    let _ = execute!(
        stdout(),
        DisableMouseCapture,
        LeaveAlternateScreen,
        crossterm::cursor::Show
    );
}

fn enter_terminal(mouse: bool) -> std::io::Result<()> {
    terminal::enable_raw_mode()?;
    execute!(stdout(), EnterAlternateScreen)?;
    if mouse {
        execute!(stdout(), EnableMouseCapture)?;
    }
    Ok(())
}

/// Panics on other threads while the screen is the TUI's: reported after it is restored.
static DEFERRED_PANICS: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// Runs `work` as a task of its own and reports its end: its result, or — when it panicked or was
/// aborted — an error naming why, so a dead engine task shows on the screen instead of wedging it.
pub async fn supervise<F>(work: F) -> Result<RunReport, EngineEnded>
where
    F: Future<Output = Result<RunReport, EngineError>> + Send + 'static,
{
    match tokio::spawn(work).await {
        Ok(r) => r.map_err(EngineEnded::Failed),
        Err(e) if e.is_panic() => Err(EngineEnded::Panicked(panic_message(
            e.into_panic().as_ref(),
        ))),
        Err(_) => Err(EngineEnded::Aborted),
    }
}

/// The text of a panic payload (`panic!` gives a `&str` or a `String`).
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// Runs the TUI until the user quits. Returns the process exit code.
pub fn run(start: TuiStart) -> anyhow::Result<u8> {
    if !stdout().is_terminal() {
        anyhow::bail!("the TUI needs a terminal; for scripts use `pddl-forge run` (headless)");
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    // A panic on this thread ends the program: restore the terminal first. One on another thread
    // (an engine task: caught by `supervise` and shown as an error) leaves the TUI running, so the
    // terminal stays as it is and the report waits until the screen is the shell's again.
    let main = std::thread::current().id();
    let hook: Arc<dyn Fn(&std::panic::PanicHookInfo<'_>) + Send + Sync> =
        Arc::from(std::panic::take_hook());
    let inner = hook.clone();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().id() == main {
            restore_terminal();
            inner(info);
        } else if let Ok(mut deferred) = DEFERRED_PANICS.lock() {
            let thread = std::thread::current()
                .name()
                .unwrap_or("unnamed")
                .to_string();
            deferred.push(format!("thread '{thread}' panicked: {info}"));
        }
    }));
    enter_terminal(start.app.mouse)?;
    let result = rt.block_on(main_loop(start));
    restore_terminal();
    let _ = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| hook(info)));
    if let Ok(deferred) = DEFERRED_PANICS.lock() {
        for p in deferred.iter() {
            eprintln!("{p}");
        }
    }
    // Cancelled jobs get a moment to stop (Fast Downward's process group is killed on cancel), but
    // the exit never waits for a planner: whatever still runs is left behind.
    rt.shutdown_timeout(Duration::from_millis(500));
    // Back in the shell: where the session is and how to pick it up again.
    if let Ok(Some(dir)) = &result {
        let dir = crate::text::sanitize(&dir.display().to_string()).into_owned();
        eprintln!("session: {dir}\nresume with: pddl-forge --resume {dir}");
    }
    result.map(|_| 0)
}

struct Shell {
    tx: mpsc::UnboundedSender<Msg>,
    backends: Backends,
    engine: EngineOptions,
    sessions: PathBuf,
    commands: Option<mpsc::UnboundedSender<Command>>,
    cancel: Option<CancellationToken>,
    /// The directory of the latest session (printed with its resume command on exit).
    session: Option<PathBuf>,
    input_paused: Arc<AtomicBool>,
}

/// Runs until the user quits; returns the latest session's directory.
async fn main_loop(start: TuiStart) -> anyhow::Result<Option<PathBuf>> {
    let (tx, mut rx) = mpsc::unbounded_channel::<Msg>();
    let mut app = App::new(start.app, start.theme);
    let input_paused = Arc::new(AtomicBool::new(false));
    spawn_input(tx.clone(), input_paused.clone());
    let ticker = tx.clone();
    tokio::spawn(async move {
        let mut iv = tokio::time::interval(Duration::from_millis(120));
        loop {
            iv.tick().await;
            if ticker.send(Msg::Tick(Instant::now())).is_err() {
                break;
            }
        }
    });
    let mut shell = Shell {
        tx: tx.clone(),
        backends: start.backends,
        engine: start.engine,
        sessions: start.sessions,
        commands: None,
        cancel: None,
        session: None,
        input_paused,
    };
    let mut terminal = Terminal::new(SafeBackend::new(CrosstermBackend::new(stdout())))?;
    // What the flags ask for goes in as messages, like everything else.
    let mut first = Vec::new();
    if let Ok((w, h)) = terminal::size() {
        first.push(Msg::Resized(w, h));
    }
    if let Some((text, label)) = start.open {
        first.push(Msg::OpenModel { text, label });
    }
    if let Some(dir) = start.resume {
        first.push(Msg::Resume(dir));
    } else if let Some((goal, scenario)) = start.run {
        first.push(Msg::StartRun { goal, scenario });
    }
    for m in first {
        for e in app.update(m) {
            shell.perform(&app, e, &mut terminal)?;
        }
    }
    loop {
        terminal.draw(|f| view::render(&app, f))?;
        let Some(first) = rx.recv().await else { break };
        let mut batch = vec![first];
        while batch.len() < 512 {
            match rx.try_recv() {
                Ok(m) => batch.push(m),
                Err(_) => break,
            }
        }
        for m in batch {
            for e in app.update(m) {
                shell.perform(&app, e, &mut terminal)?;
            }
        }
        if app.quit {
            break;
        }
    }
    shell.cancel_all();
    Ok(shell.session.take())
}

/// Reads terminal events on a thread of its own (crossterm's reads block).
fn spawn_input(tx: mpsc::UnboundedSender<Msg>, paused: Arc<AtomicBool>) {
    std::thread::spawn(move || loop {
        if paused.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(50));
            continue;
        }
        match event::poll(Duration::from_millis(50)) {
            Ok(true) => {
                let msg = match event::read() {
                    Ok(TermEvent::Key(k)) => Msg::Key(k),
                    Ok(TermEvent::Mouse(m)) => Msg::Mouse(m),
                    Ok(TermEvent::Resize(w, h)) => Msg::Resized(w, h),
                    _ => continue,
                };
                if tx.send(msg).is_err() {
                    break;
                }
            }
            Ok(false) => {}
            Err(_) => break,
        }
    });
}

type Term = Terminal<SafeBackend<CrosstermBackend<std::io::Stdout>>>;

impl Shell {
    fn session_dir(&self, label: &str) -> PathBuf {
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        let clean: String = label
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
            .take(24)
            .collect();
        let base = self.sessions.join(format!(
            "{stamp}-{}",
            if clean.is_empty() { "run" } else { &clean }
        ));
        let mut dir = base.clone();
        let mut n = 1;
        while dir.exists() {
            n += 1;
            dir = PathBuf::from(format!("{}-{n}", base.display()));
        }
        dir
    }

    /// Tells the app the session started (before anything the engine reports), then runs the
    /// engine in human mode: it takes the app's commands and reports back as messages.
    fn spawn_engine(&mut self, engine: Engine) {
        // How long the session worked before (a resume's earlier processes), from its journal.
        let worked = crate::pipeline::journal::replay(engine.dir()).map_or(0.0, |r| {
            crate::pipeline::journal::working_seconds(&r.events)
        });
        let _ = self.tx.send(Msg::SessionStarted {
            dir: engine.dir().to_path_buf(),
            state: Box::new(engine.state().clone()),
            worked: Duration::try_from_secs_f64(worked).unwrap_or_default(),
        });
        self.session = Some(engine.dir().to_path_buf());
        let (ptx, mut prx) = mpsc::unbounded_channel();
        let (ctx, crx) = mpsc::unbounded_channel::<Command>();
        self.commands = Some(ctx);
        let cancel = CancellationToken::new();
        self.cancel = Some(cancel.clone());
        let mut engine = engine
            .with_progress(ptx)
            .with_commands(crx)
            .with_cancel(cancel);
        let tx = self.tx.clone();
        tokio::spawn(async move {
            while let Some(p) = prx.recv().await {
                if tx.send(Msg::Engine(p)).is_err() {
                    break;
                }
            }
        });
        let tx = self.tx.clone();
        tokio::spawn(async move {
            // The engine (and the session's lock) is dropped inside the supervised task, before
            // the app hears of the end, so `r` can resume the session at once.
            let r = supervise(async move { engine.run().await }).await;
            let _ = tx.send(Msg::RunEnded(Box::new(r)));
        });
    }

    /// Runs a freshly started engine, or tells the app why it could not start.
    fn launch(&mut self, started: Result<Engine, StartError>) {
        match started {
            Ok(engine) => self.spawn_engine(engine),
            Err(err) => {
                let _ = self.tx.send(Msg::StartFailed(err));
            }
        }
    }

    /// Stops the engine (a running step 4 is cancelled with it; nothing waits for it).
    fn cancel_all(&mut self) {
        if let Some(c) = &self.cancel {
            c.cancel();
        }
        self.commands = None;
    }

    fn command(&self, c: Command) {
        if let Some(tx) = &self.commands {
            let _ = tx.send(c);
        }
    }

    /// Performs one effect. The app is only read (for the mouse setting on resume from Ctrl-Z).
    fn perform(&mut self, app: &App, e: Effect, terminal: &mut Term) -> anyhow::Result<()> {
        match e {
            Effect::Quit => {}
            Effect::CancelRun => self.cancel_all(),
            Effect::StartRun { goal, scenario } => {
                self.cancel_all();
                let dir = self.session_dir(scenario.as_deref().unwrap_or(&goal));
                let started = (self.backends.start)(scenario.as_deref())
                    .map_err(|e| StartError::backend(&e))
                    .and_then(|b| {
                        Engine::start(&dir, b, self.engine.clone(), &goal, scenario.as_deref())
                            .map_err(StartError::Engine)
                    });
                self.launch(started);
            }
            Effect::OpenSession { text, label } => {
                self.cancel_all();
                let dir = self.session_dir("opened");
                let started = (self.backends.start)(None)
                    .map_err(|e| StartError::backend(&e))
                    .and_then(|b| {
                        let goal = format!("(opened {label})");
                        let mut e = Engine::start(&dir, b, self.engine.clone(), &goal, None)
                            .map_err(StartError::Engine)?;
                        e.open_model(&text, &label).map_err(StartError::Engine)?;
                        Ok(e)
                    });
                self.launch(started);
            }
            Effect::Resume(dir) => {
                self.cancel_all();
                let started = Engine::recorded(&dir)
                    .map_err(StartError::Engine)
                    .and_then(|rec| {
                        (self.backends.resume)(&dir, &rec).map_err(|e| StartError::backend(&e))
                    })
                    .and_then(|b| {
                        Engine::resume(&dir, b, self.engine.clone()).map_err(StartError::Engine)
                    });
                self.launch(started);
            }
            Effect::Command(c) => self.command(c),
            Effect::TracePlan { id, model, plan } => {
                // Off the UI thread; the reply comes back as a message (a quit does not wait).
                let tx = self.tx.clone();
                tokio::task::spawn_blocking(move || {
                    let trace = plan_trace::plan_trace(&model, &plan).map(Box::new);
                    let _ = tx.send(Msg::PlanTraced { id, trace });
                });
            }
            Effect::TraceStage { id, model, request } => {
                let tx = self.tx.clone();
                tokio::task::spawn_blocking(move || {
                    let states = crate::pipeline::behaviour_steps::stage_states(&model, &request)
                        .map(Box::new);
                    let _ = tx.send(Msg::StageTraced { id, states });
                });
            }
            Effect::ReadAlignmentSources {
                id,
                model,
                domain,
                problem,
                file,
            } => {
                let tx = self.tx.clone();
                tokio::task::spawn_blocking(move || {
                    let read = crate::pipeline::behaviour_check::read_alignment_sources(
                        &model,
                        &domain,
                        problem.as_deref(),
                        file.as_deref(),
                    )
                    .map(Box::new);
                    let _ = tx.send(Msg::AlignmentSourcesRead { id, read });
                });
            }
            Effect::RunStep4 { fast_downward } => {
                let planner = match (fast_downward, crate::plan::fast_downward::find_driver()) {
                    (true, Some(d)) => Planner::FastDownward(d),
                    _ => Planner::Builtin,
                };
                self.command(Command::Plan(planner));
            }
            Effect::SetMouse(on) => {
                let _ = if on {
                    execute!(stdout(), EnableMouseCapture)
                } else {
                    execute!(stdout(), DisableMouseCapture)
                };
            }
            Effect::Suspend => {
                self.input_paused.store(true, Ordering::Relaxed);
                restore_terminal();
                // SAFETY: raise() with a valid signal number has no memory-safety preconditions.
                unsafe {
                    libc::raise(libc::SIGTSTP);
                }
                enter_terminal(app.opts.mouse)?;
                terminal.clear()?;
                self.input_paused.store(false, Ordering::Relaxed);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn a_panicking_engine_task_is_reported_as_an_error() {
        let r = supervise(async {
            if std::hint::black_box(true) {
                panic!("cannot convert float seconds to Duration");
            }
            Err(EngineError::Cancelled)
        })
        .await;
        assert_eq!(
            r.unwrap_err().to_string(),
            "the engine stopped: cannot convert float seconds to Duration"
        );
        let owned = supervise(async {
            let n = std::hint::black_box(7);
            panic!("step {n} failed");
        })
        .await;
        assert_eq!(
            owned.unwrap_err().to_string(),
            "the engine stopped: step 7 failed"
        );
    }

    #[tokio::test]
    async fn a_finished_engine_task_passes_its_result_through() {
        let cancelled = supervise(async { Err(EngineError::Cancelled) }).await;
        assert!(
            matches!(cancelled, Err(EngineEnded::Failed(EngineError::Cancelled))),
            "{cancelled:?}"
        );
        assert_eq!(
            cancelled.unwrap_err().to_string(),
            "cancelled; the session can be resumed"
        );
        let report = supervise(async { Ok(RunReport::of(&RunState::default())) }).await;
        assert!(report.is_ok(), "{report:?}");
    }

    /// An engine's refusal to start is said as `{:#}` of its error said it: with its causes.
    #[test]
    fn a_start_error_says_the_causes() {
        let refusal = || EngineError::Output {
            path: "/root/s/report.md".into(),
            source: std::io::Error::from(std::io::ErrorKind::PermissionDenied),
        };
        let want = format!("{:#}", anyhow::Error::from(refusal()));
        assert_eq!(StartError::Engine(refusal()).to_string(), want);
        let backend = anyhow::anyhow!("no API key").context("openai");
        assert_eq!(
            StartError::backend(&backend).to_string(),
            "openai: no API key"
        );
    }
}
