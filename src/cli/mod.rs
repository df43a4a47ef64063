//! Command-line definitions (clap) and dispatch to one file per subcommand.
//!
//! Exit codes are shared by every subcommand: 0 success, 1 the input was used but has problems
//! (errors found, no plan, invalid plan, a time or memory limit or a cancel stopped the planner), 2 the
//! input could not be used (unreadable, wrong shape, unsupported by the planner, a planner error).

/// `println!` for human-readable output: the line passes through `pddl_forge::text::sanitize`, so
/// untrusted text (names, LLM replies, provider errors) never reaches the terminal raw. Every
/// subcommand prints with `out!` and `err!`, never `println!` (checked by `tests/cli/hardening.rs`).
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(&format!(
            "{}\n",
            pddl_forge::text::sanitize(&format!($($t)*))
        ))
    };
}

/// `eprintln!` for human-readable messages, sanitized as `out!` is.
macro_rules! err {
    ($($t:tt)*) => {
        eprintln!("{}", pddl_forge::text::sanitize(&format!($($t)*)))
    };
}

mod analyze;
mod bench;
mod check;
mod compare;
mod compile;
mod duration;
mod import;
mod input;
mod plan;
mod provider_args;
mod run;
mod schema;
mod task_input;
mod test_suite;
mod tui;
mod validate;

use clap::{Args, Parser, Subcommand, ValueEnum};
use pddl_forge::planner_kind::PlannerKind;
use std::path::PathBuf;

pub const EXIT_OK: u8 = 0;
pub const EXIT_PROBLEMS: u8 = 1;
pub const EXIT_UNUSABLE: u8 = 2;

#[derive(Parser, Debug)]
#[command(
    name = "pddl-forge",
    version,
    about = "Consistent PDDL domains from natural language, with an LLM and a human in the loop"
)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// With no subcommand: the interactive TUI.
    #[command(flatten)]
    pub tui: tui::TuiArgs,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum Format {
    #[default]
    Human,
    Json,
}

/// The flags `plan` and `analyze` share: which planner, its time limit, the output format.
#[derive(Args, Debug)]
pub struct PlanFlags {
    /// Which planner runs.
    #[arg(long, value_enum, default_value_t)]
    planner: PlannerKind,
    /// Wall-clock limit in seconds (above 0, at most 86400).
    #[arg(long, default_value_t = 30.0, value_parser = duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
    timeout: f64,
    /// human (text) or json.
    #[arg(long, value_enum, default_value_t)]
    format: Format,
}

/// A goal as a value: text with something in it (`--goal ''` is refused, not an empty run).
pub fn goal_text(s: &str) -> Result<String, EmptyGoal> {
    if s.trim().is_empty() {
        Err(EmptyGoal)
    } else {
        Ok(s.to_string())
    }
}

/// `--goal` given with nothing in it.
#[derive(Debug, thiserror::Error)]
#[error("the goal is empty; describe in words what should be achieved")]
pub struct EmptyGoal;

#[derive(Subcommand, Debug)]
pub enum Command {
    /// The interactive TUI (also what `pddl-forge` alone starts).
    Tui(tui::TuiArgs),
    /// Run the consistency checks (the paper's Table I and more) on a JSON model.
    Check {
        /// The JSON model (may be wrapped in a Markdown fence or prose, as LLMs write it).
        #[arg(value_name = "MODEL.json")]
        model: PathBuf,
        /// human (one line per finding, with its suggestion) or json.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
        /// Apply the deterministic repairs and write the repaired model to --out.
        #[arg(long, requires = "out")]
        fix: bool,
        /// Where --fix writes the repaired model (only with --fix).
        #[arg(long, requires = "fix", value_name = "FIXED.json")]
        out: Option<PathBuf>,
    },
    /// Compile a JSON model without errors to DIR/domain.pddl and DIR/problem.pddl.
    Compile {
        /// The JSON model to compile.
        #[arg(value_name = "MODEL.json")]
        model: PathBuf,
        /// Directory for domain.pddl and problem.pddl (created when missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Import a PDDL domain (and optionally a problem) into a JSON model.
    Import {
        /// The PDDL domain file.
        #[arg(value_name = "DOMAIN.pddl")]
        domain: PathBuf,
        /// The PDDL problem file (without it the model has an empty problem).
        #[arg(value_name = "PROBLEM.pddl")]
        problem: Option<PathBuf>,
        /// Write the model here instead of standard output.
        #[arg(long, value_name = "MODEL.json")]
        out: Option<PathBuf>,
    },
    /// Find a plan: DOMAIN.pddl PROBLEM.pddl, or MODEL.json (a task with consistency errors is
    /// refused as `check` reports them).
    #[command(
        override_usage = "pddl-forge plan (DOMAIN.pddl PROBLEM.pddl | MODEL.json) [OPTIONS]"
    )]
    Plan {
        /// DOMAIN.pddl PROBLEM.pddl, or MODEL.json.
        #[arg(required = true, num_args = 1..=2, value_name = "FILE")]
        files: Vec<PathBuf>,
        #[command(flatten)]
        how: PlanFlags,
        /// After the first plan, look for cheaper ones until --timeout (built-in planner): weighted
        /// A* at weights 5, 3, 2, 1 bounded by the best cost, each plan validated before it counts.
        #[arg(long)]
        improve: bool,
    },
    /// Plan, then explain unreachable actions and goals and list the actions the plan never uses
    /// (a task with consistency errors is refused as `check` reports them).
    #[command(
        override_usage = "pddl-forge analyze (MODEL.json | DOMAIN.pddl PROBLEM.pddl) [OPTIONS]"
    )]
    Analyze {
        /// MODEL.json, or DOMAIN.pddl PROBLEM.pddl.
        #[arg(required = true, num_args = 1..=2, value_name = "FILE")]
        files: Vec<PathBuf>,
        #[command(flatten)]
        how: PlanFlags,
    },
    /// Run steps 1–4 headless (every proposal accepted) and write the session to --out.
    #[command(
        override_usage = "pddl-forge run (--scenario NAME | --goal TEXT) --out DIR [OPTIONS]\n       \
                          pddl-forge run --resume DIR [OPTIONS]",
        group(clap::ArgGroup::new("start").args(["scenario", "goal", "resume"]).required(true))
    )]
    Run {
        /// One of the paper's scenarios: gripper, pizza, logistics, household, tyreworld.
        #[arg(long, conflicts_with = "goal", value_name = "NAME")]
        scenario: Option<String>,
        /// A goal in your own words.
        #[arg(long, value_name = "TEXT", value_parser = goal_text)]
        goal: Option<String>,
        /// Session directory: journal, model.json, domain.pddl, problem.pddl, plan.txt, report.json
        /// (required with --scenario or --goal).
        #[arg(long, required_unless_present = "resume", value_name = "DIR")]
        out: Option<PathBuf>,
        /// Continue the run journaled in this directory from its last complete event.
        #[arg(long, conflicts_with_all = ["scenario", "goal", "out"], value_name = "DIR")]
        resume: Option<PathBuf>,
        /// Step 4 with the built-in planner goes on to cheaper plans while time is left within
        /// --plan-timeout (as `plan --improve`); the run keeps the cheapest (the TUI's default).
        #[arg(long)]
        improve: bool,
        #[command(flatten)]
        provider: provider_args::ProviderArgs,
        #[command(flatten)]
        engine: provider_args::EngineArgs,
    },
    /// Repeat `run` per scenario and print the paper's Table II and Table I rates.
    Bench {
        /// Comma-separated scenario names (each checked before the first run).
        #[arg(
            long,
            default_value = "gripper,pizza,logistics,household,tyreworld",
            value_name = "LIST"
        )]
        scenarios: String,
        /// Runs per scenario (at least 1).
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
        runs: u32,
        /// Directory for the runs (SCENARIO/run-K), table2.md and bench.json; must not hold runs yet.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        #[command(flatten)]
        provider: provider_args::ProviderArgs,
        #[command(flatten)]
        engine: provider_args::EngineArgs,
    },
    /// Run a behaviour test suite (a *.ptest.json manifest) on a model: each case passes, fails
    /// or is unknown (a limit), with its evidence.
    #[command(
        override_usage = "pddl-forge test SUITE.ptest.json [MODEL.json | DOMAIN.pddl PROBLEM.pddl] [OPTIONS]"
    )]
    Test {
        /// The suite manifest (paths in it are relative to it).
        #[arg(value_name = "SUITE.ptest.json")]
        suite: PathBuf,
        /// The model under test, for cases that name no domain or problem: MODEL.json, or
        /// DOMAIN.pddl PROBLEM.pddl.
        #[arg(num_args = 0..=2, value_name = "FILE")]
        model: Vec<PathBuf>,
        /// Wall-clock limit per case in seconds (above 0, at most 86400); the 2 GiB memory bound
        /// holds too.
        #[arg(long, default_value_t = 30.0, value_parser = duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
        timeout: f64,
        /// human (one line per case, with its evidence) or json.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Compare a model's behaviour with a reference domain: the alignment of their names, witnesses
    /// of each difference (steps one side takes and the other rejects), and the agreement of
    /// random walks.
    #[command(
        override_usage = "pddl-forge compare (MODEL.json | DOMAIN.pddl PROBLEM.pddl) --reference REF_DOMAIN.pddl [REF_PROBLEM.pddl] [OPTIONS]"
    )]
    Compare {
        /// The model: MODEL.json, or DOMAIN.pddl PROBLEM.pddl (or DOMAIN.pddl alone with a
        /// reference problem).
        #[arg(required = true, num_args = 1..=2, value_name = "FILE")]
        model: Vec<PathBuf>,
        /// The reference domain, and its problem (both sides then run on it; without it, on the
        /// model's own problem).
        #[arg(long, required = true, num_args = 1..=2, value_name = "REF.pddl")]
        reference: Vec<PathBuf>,
        /// A JSON alignment ({"types", "predicates", "actions", "objects"}: candidate name to
        /// reference name, or null for none) that fixes or completes the proposed one.
        #[arg(long, value_name = "ALIGN.json")]
        align: Option<PathBuf>,
        /// Wall-clock limit for the whole comparison in seconds (above 0, at most 86400); the
        /// 2 GiB memory bound holds too.
        #[arg(long, default_value_t = 10.0, value_parser = duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
        timeout: f64,
        /// human (alignment, verdict, witnesses side by side) or json.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Check a plan step by step: DOMAIN.pddl PROBLEM.pddl PLAN, or MODEL.json PLAN.
    #[command(
        override_usage = "pddl-forge validate (DOMAIN.pddl PROBLEM.pddl | MODEL.json) PLAN [OPTIONS]"
    )]
    Validate {
        /// DOMAIN.pddl PROBLEM.pddl PLAN, or MODEL.json PLAN (the plan: one action per line, as in
        /// Fast Downward's sas_plan).
        #[arg(required = true, num_args = 2..=3, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Wall-clock limit in seconds (above 0, at most 86400); the 2 GiB memory bound holds too.
        #[arg(long, default_value_t = 30.0, value_parser = duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
        timeout: f64,
        /// human (one line) or json.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

pub fn run(cli: Cli) -> anyhow::Result<u8> {
    let Some(command) = cli.command else {
        return tui::run(cli.tui);
    };
    match command {
        Command::Tui(args) => tui::run(args),
        Command::Check {
            model,
            format,
            fix,
            out,
        } => check::run(&model, format, fix, out.as_deref()),
        Command::Compile { model, out } => compile::run(&model, &out),
        Command::Import {
            domain,
            problem,
            out,
        } => import::run(&domain, problem.as_deref(), out.as_deref()),
        Command::Plan {
            files,
            how,
            improve,
        } => plan::run(&files, how.planner, how.timeout, how.format, improve),
        Command::Analyze { files, how } => {
            analyze::run(&files, how.planner, how.timeout, how.format)
        }
        Command::Validate {
            files,
            timeout,
            format,
        } => validate::run(&files, timeout, format),
        Command::Test {
            suite,
            model,
            timeout,
            format,
        } => test_suite::run(&suite, &model, timeout, format),
        Command::Compare {
            model,
            reference,
            align,
            timeout,
            format,
        } => compare::run(&model, &reference, align.as_deref(), timeout, format),
        Command::Run {
            scenario,
            goal,
            out,
            resume,
            improve,
            provider,
            engine,
        } => runtime()?.block_on(async {
            let args = run::RunArgs {
                scenario: scenario.as_deref(),
                goal: goal.as_deref(),
                out: out.as_deref(),
                resume: resume.as_deref(),
                provider: &provider,
                engine: &engine,
                improve,
                quiet: false,
            };
            Ok(run::execute(args).await?.0)
        }),
        Command::Bench {
            scenarios,
            runs,
            out,
            provider,
            engine,
        } => runtime()?.block_on(bench::run(
            &scenarios,
            runs as usize,
            &out,
            &provider,
            &engine,
        )),
    }
}

/// Prints a value as pretty JSON on stdout: serde escapes C0 controls, `text::escape_json` the rest.
pub fn print_json(v: &impl serde::Serialize) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(v)?;
    write_stdout(&format!("{}\n", pddl_forge::text::escape_json(&json)));
    Ok(())
}

/// Writes `text` to stdout. A reader that went away (`pddl-forge validate … | head`) ends the
/// process quietly with exit 0, as a filter's reader expects, rather than a panic; any other write
/// error (a full disk) is reported on stderr with exit 2.
pub fn write_stdout(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        err!("pddl-forge: cannot write to standard output: {e}");
        std::process::exit(2);
    }
}

/// The last word on a failed command, on stderr and sanitized like every other line.
pub fn report_error(e: &anyhow::Error) {
    err!("pddl-forge: {e:#}");
}

fn runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    Ok(tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?)
}
