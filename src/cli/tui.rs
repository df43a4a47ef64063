//! `pddl-forge` / `pddl-forge tui`: flags for the interactive TUI and how they become its start state.

use super::input;
use super::provider_args::{backend, resume_backend, EngineArgs, ProviderArgs};
use clap::Args;
use pddl_forge::diagnostic::Severity;
use pddl_forge::pipeline::scenario::{names, scenario};
use pddl_forge::tui::app::{AppOptions, Notice};
use pddl_forge::tui::theme::Theme;
use pddl_forge::tui::{BackendFactory, Backends, ResumeFactory, TuiStart};
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Args, Debug, Clone)]
pub struct TuiArgs {
    /// Start one of the paper's scenarios at once.
    #[arg(long, conflicts_with_all = ["goal", "open", "resume"], value_name = "NAME")]
    pub scenario: Option<String>,
    /// Start a run for this goal at once.
    #[arg(long, conflicts_with_all = ["open", "resume"], value_name = "TEXT", value_parser = super::goal_text)]
    pub goal: Option<String>,
    /// Open MODEL.json, or DOMAIN.pddl PROBLEM.pddl, and check and analyse it without any LLM.
    #[arg(long, num_args = 1..=2, value_name = "FILE", conflicts_with = "resume")]
    pub open: Vec<PathBuf>,
    /// Resume the session in this directory.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Theme: dark (default), light, high-contrast, or a TOML file (a partial theme overrides only what it names).
    #[arg(long)]
    pub theme: Option<String>,
    /// Start with the mouse off (the terminal can select text); `m` toggles it.
    #[arg(long)]
    pub no_mouse: bool,
    /// Step 4 with the built-in planner stops at its first plan; by default it goes on to cheaper
    /// plans while time is left within --plan-timeout, shown as they come (Esc keeps the best).
    #[arg(long)]
    pub no_improve: bool,
    /// Where each run's session directory is created.
    #[arg(long, default_value = "pddl-forge-sessions")]
    pub sessions: PathBuf,
    /// Default directory offered by the export dialog.
    #[arg(long, default_value = "pddl-forge-export")]
    pub export_dir: PathBuf,
    #[command(flatten)]
    pub provider: ProviderArgs,
    #[command(flatten)]
    pub engine: EngineArgs,
}

/// A model to open: its JSON text, what it was read from, and the import's warnings.
struct Opened {
    text: String,
    label: String,
    warnings: Vec<String>,
}

fn is_pddl(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pddl"))
}

/// The model to open. Whatever cannot be opened (an unreadable file, a file that is not a model,
/// a domain without its problem, PDDL that does not import) is refused here with the reason and
/// its location, before the screen takes over (exit 2), as `--resume` is. A model with checker
/// errors opens: correcting it is what the TUI is for.
fn open_text(files: &[PathBuf]) -> anyhow::Result<Option<Opened>> {
    let label = files
        .iter()
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>()
        .join(" + ");
    match files {
        [] => Ok(None),
        [domain] if is_pddl(domain) => anyhow::bail!(
            "--open {0}: a PDDL domain needs its problem: --open {0} PROBLEM.pddl",
            domain.display()
        ),
        [model] => {
            let text = input::read_text(model)?;
            let (read, diags) = pddl_forge::check::findings_of_text(&text);
            // The rule `check` uses (exit 2 there): JSON that is not a model (a report.json, `{}`)
            // is refused, not opened as an empty model.
            if input::unusable(read.is_some(), &diags) {
                anyhow::bail!(
                    "--open {}: not a model (expected the JSON model, or DOMAIN.pddl PROBLEM.pddl):\n{}",
                    model.display(),
                    input::error_lines(model, &diags).join("\n")
                );
            }
            Ok(Some(Opened {
                text,
                label,
                warnings: Vec::new(),
            }))
        }
        [domain, problem] => {
            let d = pddl_forge::pddl::Source::new(
                domain.display().to_string(),
                input::read_text(domain)?,
            );
            let p = pddl_forge::pddl::Source::new(
                problem.display().to_string(),
                input::read_text(problem)?,
            );
            let i = pddl_forge::pddl::import(&d, Some(&p))
                .map_err(|e| anyhow::anyhow!("--open: {e}"))?;
            Ok(Some(Opened {
                text: pddl_forge::model::to_json_string(&i.model),
                label,
                warnings: i.warnings.iter().map(ToString::to_string).collect(),
            }))
        }
        _ => anyhow::bail!("--open takes MODEL.json or DOMAIN.pddl PROBLEM.pddl"),
    }
}

pub fn run(args: TuiArgs) -> anyhow::Result<u8> {
    let run = match (&args.scenario, &args.goal) {
        (Some(n), _) => match scenario(n) {
            Some(s) => Some((s.goal.to_string(), Some(s.name.to_string()))),
            None => anyhow::bail!("unknown scenario '{n}' (known: {})", names().join(", ")),
        },
        (None, Some(g)) => Some((g.clone(), None)),
        _ => None,
    };
    let opened = open_text(&args.open)?;
    // The import's warnings are printed, as the CLI's other commands print them, and said on
    // the screen too.
    let mut start_notes = Vec::new();
    if let Some(o) = &opened {
        for w in &o.warnings {
            err!("{w}");
            start_notes.push(Notice {
                severity: Severity::Warning,
                text: format!("import: {w}"),
            });
        }
    }
    let open = opened.map(|o| (o.text, o.label));
    // A resume is checked before the screen takes over: a session whose provider cannot be used
    // here is refused with the reason (exit 2), never continued with another. Its backend is the
    // one the session was made with, and the screen names that one (not what this environment
    // would start: a resumed live session is not the demo because no key is set now).
    let resumed = match &args.resume {
        Some(dir) => {
            input::session_dir(dir)?;
            let rec = pddl_forge::pipeline::Engine::recorded(dir)?;
            Some(resume_backend(&args.provider, dir, &rec)?)
        }
        None => None,
    };
    // Resolve once up front, so a configuration error is reported before the screen takes over.
    let (probe, note) = match resumed {
        Some(r) => r,
        None => backend(&args.provider, args.scenario.as_deref())?,
    };
    let demo = probe.is_demo();
    let (provider, model) = (probe.provider_name().to_string(), probe.model_name());
    let demo_note = note.banner();
    let pargs = args.provider.clone();
    // A start that fails says the error's own message (not its causes), as it always has.
    let start: BackendFactory = Arc::new(move |scenario: Option<&str>| {
        backend(&pargs, scenario)
            .map(|(b, _)| b)
            .map_err(|e| anyhow::anyhow!("{e}"))
    });
    let pargs = args.provider.clone();
    let resume: ResumeFactory =
        Arc::new(move |dir, rec| resume_backend(&pargs, dir, rec).map(|(b, _)| b));
    let theme_spec = args.theme.clone().or_else(configured_theme);
    let (theme, theme_err) = Theme::resolve(theme_spec.as_deref());
    // A theme asked for on the command line that cannot be used is refused, with the choices.
    if let (Some(spec), Some(e)) = (&args.theme, &theme_err) {
        if std::path::Path::new(spec).exists() {
            anyhow::bail!("--{}", e.trim_end_matches("; using the default"));
        }
        anyhow::bail!(
            "--theme {spec}: no such theme; give dark, light, high-contrast, or a theme file (TOML)"
        );
    }
    /// How many recent sessions the start screen offers (they fit 80x24 with the demo note).
    const RECENT_SESSIONS: usize = 3;
    let mut app = AppOptions {
        provider,
        model,
        demo,
        demo_note,
        start_notes,
        export_dir: args.export_dir.clone(),
        home: std::env::var_os("HOME").map(PathBuf::from),
        mouse: !args.no_mouse,
        fast_downward: pddl_forge::plan::fast_downward::find_driver().is_some(),
        recent: pddl_forge::pipeline::recent::recent_sessions(&args.sessions, RECENT_SESSIONS),
    };
    if let Some(e) = theme_err {
        app.start_notes.push(Notice {
            severity: Severity::Error,
            text: e,
        });
    }
    pddl_forge::tui::run(TuiStart {
        backends: Backends { start, resume },
        engine: pddl_forge::pipeline::EngineOptions {
            improve: !args.no_improve,
            ..args.engine.options()?
        },
        app,
        theme,
        run,
        open,
        resume: args.resume.clone(),
        sessions: args.sessions.clone(),
    })
}

/// `[tui] theme = "..."` from the config file, when `--theme` is not given.
fn configured_theme() -> Option<String> {
    let env = |k: &str| std::env::var(k).ok();
    let path = pddl_forge::llm::config::default_config_path(&env)?;
    let text = std::fs::read_to_string(path).ok()?;
    let table: toml::Table = text.parse().ok()?;
    table.get("tui")?.get("theme")?.as_str().map(str::to_string)
}
