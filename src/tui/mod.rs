//! The interactive TUI (ratatui + crossterm + tui-textarea): a thin shell around `App::update`.
//! This file owns the terminal (raw mode, alternate screen, mouse, panic restore, Ctrl-Z) and runs
//! effects: engine runs as tokio tasks, step 4 in `spawn_blocking` with a cancel flag, exports. It
//! never writes into `App`: what it learns (a tick, a key, a started session, the start flags) goes in
//! as a `Msg` through `App::update`, and it performs the effects that come back. The UI never blocks,
//! and quitting never waits for a planner.

pub mod app;
pub mod editor;
pub mod export;
pub mod geometry;
pub mod json_lines;
pub mod keymap;
pub mod msg;
pub mod step4_rows;
pub mod theme;
pub mod view;
pub mod wrap;

use crate::pipeline::engine::summarize;
use crate::pipeline::{Backend, Decision, Engine, EngineOptions, Planner, Review};
use crate::plan::Limits;
use app::{App, AppOptions};
use crossterm::event::{self, DisableMouseCapture, EnableMouseCapture, Event as TermEvent};
use crossterm::execute;
use crossterm::terminal::{self, EnterAlternateScreen, LeaveAlternateScreen};
use msg::{Effect, ExportError, ExportFiles, Msg};
use ratatui::backend::CrosstermBackend;
use ratatui::Terminal;
use std::io::{stdout, IsTerminal};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, oneshot};
use tokio_util::sync::CancellationToken;

/// Makes a backend for a run (the demo picks its script by scenario).
pub type BackendFactory = Arc<dyn Fn(Option<&str>) -> Result<Backend, String> + Send + Sync>;

/// Everything the TUI starts with.
pub struct TuiStart {
    pub backend: BackendFactory,
    pub engine: EngineOptions,
    pub app: AppOptions,
    pub theme: theme::Theme,
    /// Start a run at once.
    pub run: Option<(String, Option<String>)>,
    /// Open a model (JSON text) without any LLM.
    pub open: Option<String>,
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

/// Runs the TUI until the user quits. Returns the process exit code.
pub fn run(start: TuiStart) -> anyhow::Result<u8> {
    if !stdout().is_terminal() {
        anyhow::bail!("the TUI needs a terminal; for scripts use `pddl-forge run` (headless)");
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        restore_terminal();
        hook(info);
    }));
    enter_terminal(start.app.mouse)?;
    let result = rt.block_on(main_loop(start));
    restore_terminal();
    // Cancelled jobs get a moment to stop (Fast Downward's process group is killed on cancel), but
    // the exit never waits for a planner: whatever still runs is left behind.
    rt.shutdown_timeout(Duration::from_millis(500));
    result
}

struct Shell {
    tx: mpsc::UnboundedSender<Msg>,
    backend: BackendFactory,
    engine: EngineOptions,
    sessions: PathBuf,
    reply: Arc<Mutex<Option<oneshot::Sender<Decision>>>>,
    cancel: Option<CancellationToken>,
    /// The cancel flag of each step-4 job still running, by job id.
    step4: Vec<(u64, Arc<AtomicBool>)>,
    input_paused: Arc<AtomicBool>,
}

async fn main_loop(start: TuiStart) -> anyhow::Result<u8> {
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
        backend: start.backend,
        engine: start.engine,
        sessions: start.sessions,
        reply: Arc::new(Mutex::new(None)),
        cancel: None,
        step4: Vec::new(),
        input_paused,
    };
    let mut terminal = Terminal::new(CrosstermBackend::new(stdout()))?;
    // What the flags ask for goes in as messages, like everything else.
    let mut first = Vec::new();
    if let Ok((w, h)) = terminal::size() {
        first.push(Msg::Resized(w, h));
    }
    if let Some(text) = start.open {
        first.push(Msg::OpenModel(text));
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
    Ok(0)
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

type Term = Terminal<CrosstermBackend<std::io::Stdout>>;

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

    /// Tells the app the session started (before anything the engine reports), then runs the engine.
    fn spawn_engine(&mut self, engine: Engine) {
        let _ = self.tx.send(Msg::SessionStarted {
            dir: engine.dir().to_path_buf(),
            state: Box::new(engine.state().clone()),
        });
        let (ptx, mut prx) = mpsc::unbounded_channel();
        let (rtx, mut rrx) = mpsc::unbounded_channel::<crate::pipeline::ReviewRequest>();
        let cancel = CancellationToken::new();
        self.cancel = Some(cancel.clone());
        let mut engine = engine
            .with_progress(ptx)
            .with_review(Review::Ask(rtx))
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
        let slot = self.reply.clone();
        tokio::spawn(async move {
            while let Some(req) = rrx.recv().await {
                if let Ok(mut s) = slot.lock() {
                    *s = Some(req.reply);
                }
                if tx.send(Msg::ReviewRequested).is_err() {
                    break;
                }
            }
        });
        let tx = self.tx.clone();
        tokio::spawn(async move {
            let r = engine.run().await.map_err(|e| e.to_string());
            let _ = tx.send(Msg::RunEnded(r));
        });
    }

    /// Runs a freshly started engine, or tells the app why it could not start.
    fn launch(&mut self, started: anyhow::Result<Engine>) {
        match started {
            Ok(engine) => self.spawn_engine(engine),
            Err(err) => {
                let _ = self.tx.send(Msg::StartFailed(err.to_string()));
            }
        }
    }

    /// Stops whatever still runs: the engine and every step-4 job.
    fn cancel_all(&mut self) {
        if let Some(c) = &self.cancel {
            c.cancel();
        }
        for (_, flag) in self.step4.drain(..) {
            flag.store(true, Ordering::Relaxed);
        }
    }

    /// Performs one effect. The app is only read (for the mouse setting on resume from Ctrl-Z).
    fn perform(&mut self, app: &App, e: Effect, terminal: &mut Term) -> anyhow::Result<()> {
        match e {
            Effect::Quit => {}
            Effect::CancelRun => {
                if let Some(c) = &self.cancel {
                    c.cancel();
                }
            }
            Effect::StartRun { goal, scenario } => {
                let dir = self.session_dir(scenario.as_deref().unwrap_or(&goal));
                let started = (self.backend)(scenario.as_deref())
                    .map_err(anyhow::Error::msg)
                    .and_then(|b| {
                        Ok(Engine::start(
                            &dir,
                            b,
                            self.engine.clone(),
                            &goal,
                            scenario.as_deref(),
                        )?)
                    });
                self.launch(started);
            }
            Effect::StartFromModel { json } => {
                let dir = self.session_dir("model");
                let started = (self.backend)(None)
                    .map_err(anyhow::Error::msg)
                    .and_then(|b| {
                        let mut e =
                            Engine::start(&dir, b, self.engine.clone(), "(opened model)", None)?;
                        e.open_model(&json)?;
                        Ok(e)
                    });
                self.launch(started);
            }
            Effect::Resume(dir) => {
                let backend = (self.backend)(None).map_err(anyhow::Error::msg)?;
                let engine = Engine::resume(&dir, backend, self.engine.clone())?;
                self.spawn_engine(engine);
            }
            Effect::Decide(d) => {
                let sender = self.reply.lock().ok().and_then(|mut s| s.take());
                if let Some(s) = sender {
                    let _ = s.send(d);
                }
            }
            Effect::RunStep4 {
                job,
                json,
                fast_downward,
            } => {
                let planner = match (fast_downward, crate::plan::fast_downward::find_driver()) {
                    (true, Some(d)) => Planner::FastDownward(d),
                    _ => Planner::Builtin,
                };
                // A finished job has dropped its limits: only this list still holds its flag.
                self.step4.retain(|(_, flag)| Arc::strong_count(flag) > 1);
                let cancel = Arc::new(AtomicBool::new(false));
                self.step4.push((job, cancel.clone()));
                let limits = Limits {
                    cancel: Some(cancel),
                    ..Limits::standard(self.engine.plan_timeout)
                };
                let tx = self.tx.clone();
                tokio::task::spawn_blocking(move || {
                    let Some(model) = crate::model::read_model(&json).model else {
                        return;
                    };
                    let dir = tempfile::tempdir().ok();
                    let work = dir
                        .as_ref()
                        .map(|d| d.path().to_path_buf())
                        .unwrap_or_else(std::env::temp_dir);
                    let summary = summarize(&model, &planner, &limits, &work);
                    let _ = tx.send(Msg::Step4Finished { job, summary });
                });
            }
            Effect::CancelStep4 { job } => {
                self.step4.retain(|(j, flag)| {
                    if *j == job {
                        flag.store(true, Ordering::Relaxed);
                    }
                    *j != job
                });
            }
            Effect::Export(files) => {
                let r = export(&files);
                let _ = self.tx.send(Msg::Exported(r));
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

/// Writes the export files; never overwrites unless asked.
pub fn export(files: &ExportFiles) -> Result<String, ExportError> {
    if !files.overwrite {
        let existing: Vec<String> = files
            .files
            .iter()
            .filter(|(n, _)| files.dir.join(n).exists())
            .map(|(n, _)| n.clone())
            .collect();
        if !existing.is_empty() {
            return Err(ExportError::Exists(existing));
        }
    }
    for (name, text) in &files.files {
        crate::atomic::write_atomic(&files.dir.join(name), text.as_bytes())
            .map_err(|e| ExportError::Failed(format!("{name}: {e}")))?;
    }
    Ok(files.dir.display().to_string())
}
