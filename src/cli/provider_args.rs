//! Provider and engine flags shared by `run`, `bench` and the TUI, and how they become a backend.

use clap::Args;
use pddl_forge::llm::config::resolve_from_environment;
use pddl_forge::llm::{Overrides, Provider, ProviderKind};
use pddl_forge::pipeline::{Backend, Demo, EngineOptions, RunConfig, Script};
use std::path::PathBuf;
use std::time::Duration;

#[derive(Args, Debug, Clone, Default)]
pub struct ProviderArgs {
    /// openai (any OpenAI-compatible server), anthropic, or demo (offline scripted replay). Default:
    /// inferred from the configuration; demo when nothing is configured.
    #[arg(long)]
    pub provider: Option<String>,
    /// Model name sent to the provider.
    #[arg(long)]
    pub model: Option<String>,
    /// Base URL of the API (e.g. http://127.0.0.1:8080/v1 for a llama.cpp server).
    #[arg(long)]
    pub base_url: Option<String>,
    /// Seconds to wait for a connection.
    #[arg(long, value_parser = super::duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
    pub connect_timeout: Option<f64>,
    /// Seconds without any received byte before a call fails.
    #[arg(long, value_parser = super::duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
    pub read_timeout: Option<f64>,
    /// Seconds a whole LLM call may take, retries included (default 600).
    #[arg(long, value_parser = super::duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
    pub call_timeout: Option<f64>,
    /// Retries after a failed call (429, 5xx, connection errors), 0 to 100.
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=pddl_forge::llm::config::MAX_RETRIES_LIMIT as i64))]
    pub max_retries: Option<u32>,
    /// Upper bound on tokens per reply, 1 to 1000000 (small local models may otherwise ramble until
    /// their context ends).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=pddl_forge::llm::config::MAX_TOKENS_LIMIT as i64))]
    pub max_tokens: Option<u32>,
}

/// The most correction iterations a run may be given.
pub const MAX_ITERATIONS: usize = 1000;

/// `--max-iterations`: a whole number from 1 to [`MAX_ITERATIONS`] (0 would be a run that cannot
/// correct anything; a huge one, a loop with no bound a person meant).
fn iterations(s: &str) -> Result<usize, NotAnIterationLimit> {
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=MAX_ITERATIONS).contains(&n) => Ok(n),
        _ => Err(NotAnIterationLimit(s.to_string())),
    }
}

/// A `--max-iterations` value that is not a whole number from 1 to [`MAX_ITERATIONS`].
#[derive(Debug, thiserror::Error)]
#[error("expected a whole number from 1 to {max}, got '{0}'", max = MAX_ITERATIONS)]
pub struct NotAnIterationLimit(String);

#[derive(Args, Debug, Clone)]
pub struct EngineArgs {
    /// Correction iterations allowed, 1 to 1000 (the paper uses 15).
    #[arg(long, default_value_t = 15, value_parser = iterations)]
    pub max_iterations: usize,
    /// Feed step-4 findings (unreachable goals, unused actions) back to the LLM.
    #[arg(long)]
    pub reachability_feedback: bool,
    /// Apply deterministic repairs before spending an LLM call.
    #[arg(long)]
    pub repairs: bool,
    /// Planner for step 4.
    #[arg(long, value_enum, default_value_t)]
    pub planner: pddl_forge::planner_kind::PlannerKind,
    /// Planner time limit in seconds.
    #[arg(long, default_value_t = 30.0, value_parser = super::duration::seconds, value_name = "SECONDS", allow_negative_numbers = true)]
    pub plan_timeout: f64,
    /// Directory with prompt templates overriding the embedded ones (same file names as `prompts/`).
    #[arg(long)]
    pub prompts: Option<PathBuf>,
    /// Do not ask for schema-constrained JSON output.
    #[arg(long)]
    pub no_structured_output: bool,
    /// A behaviour test suite (`*.ptest.json`, as `pddl-forge test` reads) run on every consistent
    /// model after step 4; its failing cases are fed back to the LLM within --max-iterations.
    #[arg(long, value_name = "SUITE")]
    pub tests: Option<PathBuf>,
    /// A reference domain (and its problem, which both sides then run on) every consistent model
    /// is compared with after step 4 (as `pddl-forge compare`); witnesses of a difference are fed
    /// back to the LLM within --max-iterations.
    #[arg(long, num_args = 1..=2, value_names = ["DOMAIN", "PROBLEM"])]
    pub reference: Vec<PathBuf>,
    /// An alignment of the model's names with the reference's (`pddl-forge compare --align`'s
    /// JSON) that fixes or completes the one proposed, read again each iteration.
    #[arg(long, value_name = "ALIGN.json", requires = "reference")]
    pub align: Option<PathBuf>,
}

impl EngineArgs {
    pub fn options(&self) -> anyhow::Result<EngineOptions> {
        let planner = super::plan::planner(self.planner)?;
        if let Some(dir) = &self.prompts {
            if !dir.is_dir() {
                anyhow::bail!(
                    "--prompts {}: no such directory (it holds templates named as in prompts/)",
                    dir.display()
                );
            }
            for step in pddl_forge::llm::prompt::Step::ALL {
                pddl_forge::llm::prompt::Template::load(step, Some(dir))?;
            }
        }
        Ok(EngineOptions {
            config: RunConfig {
                max_iterations: self.max_iterations,
                repairs: self.repairs,
                reachability_feedback: self.reachability_feedback,
                tests: self.tests.as_deref().map(suite).transpose()?,
                reference: self
                    .reference
                    .iter()
                    .map(|p| readable("--reference", p))
                    .collect::<anyhow::Result<_>>()?,
                align: self.align.as_deref().map(alignment_file).transpose()?,
            },
            prompts_dir: self.prompts.clone(),
            planner,
            plan_timeout: pddl_forge::llm::config::checked_seconds(self.plan_timeout)
                .map_err(|e| anyhow::anyhow!("--plan-timeout: {e}"))?,
            structured_output: !self.no_structured_output,
            ..EngineOptions::default()
        })
    }
}

/// The `--tests` manifest as an absolute path (a resume may run elsewhere), once it reads as a
/// suite: a manifest that cannot be used is refused before anything runs.
fn suite(path: &std::path::Path) -> anyhow::Result<PathBuf> {
    let abs = std::path::absolute(path)
        .map_err(|e| anyhow::anyhow!("--tests {}: {e}", path.display()))?;
    pddl_forge::behaviour::check_manifest(&abs).map_err(|e| anyhow::anyhow!("--tests: {e}"))?;
    Ok(abs)
}

/// The `--align` file as an absolute path, once it reads as an alignment (whether its names exist
/// is checked against each model and the reference when they are compared): a file that cannot be
/// used is refused before anything runs.
fn alignment_file(path: &std::path::Path) -> anyhow::Result<PathBuf> {
    let abs = readable("--align", path)?;
    let text = super::input::read_text(&abs)?;
    serde_json::from_str::<pddl_forge::behaviour::Alignment>(&text)
        .map_err(|e| anyhow::anyhow!("--align {}: {e}", path.display()))?;
    Ok(abs)
}

/// A file a flag names, as an absolute path once it can be read (a resume may run elsewhere).
fn readable(flag: &str, path: &std::path::Path) -> anyhow::Result<PathBuf> {
    let abs =
        std::path::absolute(path).map_err(|e| anyhow::anyhow!("{flag} {}: {e}", path.display()))?;
    std::fs::File::open(&abs).map_err(|e| anyhow::anyhow!("{flag} {}: {e}", path.display()))?;
    Ok(abs)
}

/// A seconds flag as a `Duration`. The flags are parsed by `duration::seconds`, so every value here
/// already follows the rule; one that does not (a flag without that parser) is dropped, never a panic.
fn secs(s: Option<f64>) -> Option<Duration> {
    s.and_then(|v| pddl_forge::llm::config::checked_seconds(v).ok())
}

/// What the flags say for the settings: this provider, model and API root, and the flags' limits.
fn overrides(
    args: &ProviderArgs,
    provider: Option<String>,
    model: Option<String>,
    base_url: Option<String>,
) -> Overrides {
    Overrides {
        provider,
        model,
        base_url,
        connect_timeout: secs(args.connect_timeout),
        read_timeout: secs(args.read_timeout),
        call_timeout: secs(args.call_timeout),
        max_retries: args.max_retries,
        max_tokens: args.max_tokens,
        ..Overrides::default()
    }
}

/// What a human is told about the backend chosen.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BackendNote {
    /// The demo provider: what it replays, and (when nothing is configured) how to get a live model.
    Demo {
        replays: String,
        instead: Option<&'static str>,
    },
    /// A live provider, with the configuration's warnings (a key file others can read).
    Live { warnings: Vec<String> },
}

impl BackendNote {
    /// The note as `run` prints it on stderr (`None`: nothing to say).
    pub fn text(&self) -> Option<String> {
        match self {
            BackendNote::Demo {
                replays,
                instead: Some(how),
            } => Some(format!("{replays}; {how}")),
            BackendNote::Demo { replays, .. } => Some(replays.clone()),
            BackendNote::Live { warnings } if warnings.is_empty() => None,
            BackendNote::Live { warnings } => Some(warnings.join("\n")),
        }
    }

    /// The note as the TUI's status shows it: the demo's one line, or the warnings on one line.
    pub fn banner(&self) -> Option<String> {
        match self {
            BackendNote::Demo { replays, .. } => {
                Some(format!("{replays} — scripted replay, not a live model"))
            }
            BackendNote::Live { warnings } => (!warnings.is_empty()).then(|| warnings.join("; ")),
        }
    }
}

/// The backend the flags, environment and config file select. API keys come only from the
/// environment or the config file (a flag would leak into shell history and process lists).
pub fn backend(
    args: &ProviderArgs,
    scenario: Option<&str>,
) -> anyhow::Result<(Backend, BackendNote)> {
    let overrides = overrides(
        args,
        args.provider.clone(),
        args.model.clone(),
        args.base_url.clone(),
    );
    let settings = resolve_from_environment(&overrides)?;
    // Warnings (a key file others can read) go with the note, which callers show; the demo uses
    // no key.
    if settings.kind == ProviderKind::Demo {
        return demo(scenario);
    }
    let note = BackendNote::Live {
        warnings: settings.warnings.clone(),
    };
    Ok((Backend::Live(Provider::from_settings(&settings)?), note))
}

/// The demo provider for a new run: the scenario's shipped script, else gripper's (which does not
/// follow the goal).
fn demo(scenario: Option<&str>) -> anyhow::Result<(Backend, BackendNote)> {
    if let Some((n, s)) = scenario.and_then(|n| Some((n, Script::shipped(n)?))) {
        let replays = format!(
            "demo provider: replaying the scripted '{n}' run shipped with pddl-forge (not a live model)"
        );
        let note = BackendNote::Demo {
            replays,
            instead: None,
        };
        return Ok((Backend::Demo(Demo::new(s)), note));
    }
    let script = Script::shipped("gripper")
        .ok_or_else(|| anyhow::anyhow!("the demo scripts are missing from this build"))?;
    let note = BackendNote::Demo {
        replays: "demo provider: no live model is configured".into(),
        instead: Some("replaying the scripted 'gripper' run (it does not follow your goal). Set OPENAI_API_KEY, ANTHROPIC_API_KEY or --base-url for a live model."),
    };
    Ok((Backend::Demo(Demo::new(script)), note))
}

/// The backend a session was made with, for its resume: the recorded provider, model and base URL
/// (the API key comes from the environment or the config file, as always — it is never recorded).
/// Flags may repeat what was recorded but not change it; a provider that cannot be used now is
/// refused with the reason, never replaced by another (a demo never stands in for a live model).
pub fn resume_backend(
    args: &ProviderArgs,
    dir: &std::path::Path,
    rec: &pddl_forge::pipeline::RunState,
) -> anyhow::Result<(Backend, BackendNote)> {
    let made_with = match &rec.base_url {
        _ if rec.is_demo() => "the demo provider (a scripted replay)".to_string(),
        Some(url) => format!("{} ({} at {url})", rec.provider_name(), rec.model_name),
        None => format!("{} ({})", rec.provider_name(), rec.model_name),
    };
    let differs = |flag: &Option<String>, recorded: Option<&str>| {
        flag.as_deref().is_some_and(|f| {
            Some(f.trim_end_matches('/')) != recorded.map(|r| r.trim_end_matches('/'))
        })
    };
    let provider = (!rec.is_demo()).then_some(rec.provider_name());
    if differs(&args.provider, Some(rec.provider_name()))
        || (provider.is_some() && differs(&args.model, Some(rec.model_name.as_str())))
        || (provider.is_some() && differs(&args.base_url, rec.base_url.as_deref()))
    {
        anyhow::bail!(
            "{} was made with {made_with}; a resume continues with the same provider and model \
             (drop --provider, --model and --base-url, or start a new run)",
            dir.display()
        );
    }
    if rec.is_demo() {
        let name = rec
            .scenario
            .as_deref()
            .filter(|s| Script::shipped(s).is_some())
            .unwrap_or("gripper");
        let script = Script::shipped(name)
            .ok_or_else(|| anyhow::anyhow!("the demo scripts are missing from this build"))?;
        let replays = format!(
            "demo provider: resuming the scripted '{name}' run recorded in this session (not a live model)"
        );
        let note = BackendNote::Demo {
            replays,
            instead: None,
        };
        return Ok((Backend::Demo(Demo::new(script)), note));
    }
    let overrides = overrides(
        args,
        Some(rec.provider_name().to_string()),
        Some(rec.model_name.clone()),
        rec.base_url.clone(),
    );
    let (live, warnings) = resolve_from_environment(&overrides)
        .and_then(|s| Ok((Provider::from_settings(&s)?, s.warnings)))
        .map_err(|e| {
            anyhow::anyhow!(
                "cannot resume {}: it was made with {made_with}, which cannot be used here: {e}",
                dir.display()
            )
        })?;
    Ok((Backend::Live(live), BackendNote::Live { warnings }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_demo_note_reads_whole_on_stderr_and_its_first_part_in_the_tui() {
        let note = demo(None).unwrap().1;
        assert_eq!(
            note.text().unwrap(),
            "demo provider: no live model is configured; replaying the scripted 'gripper' run (it \
             does not follow your goal). Set OPENAI_API_KEY, ANTHROPIC_API_KEY or --base-url for a \
             live model."
        );
        assert_eq!(
            note.banner().unwrap(),
            "demo provider: no live model is configured — scripted replay, not a live model"
        );
        let shipped = demo(Some("pizza")).unwrap().1;
        let replays = "demo provider: replaying the scripted 'pizza' run shipped with pddl-forge \
                       (not a live model)";
        assert_eq!(shipped.text().unwrap(), replays);
        assert_eq!(
            shipped.banner().unwrap(),
            format!("{replays} — scripted replay, not a live model")
        );
    }

    #[test]
    fn a_live_note_is_its_warnings() {
        let none = BackendNote::Live { warnings: vec![] };
        assert_eq!((none.text(), none.banner()), (None, None));
        let two = BackendNote::Live {
            warnings: vec!["a".into(), "b".into()],
        };
        assert_eq!(two.text().unwrap(), "a\nb");
        assert_eq!(two.banner().unwrap(), "a; b");
    }
}
