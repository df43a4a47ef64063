//! The real Fast Downward planner as a subprocess: runs its driver as the file says, on PDDL files in
//! a temporary directory, with its own time and memory limits, under `subprocess`'s guard (nothing
//! it starts outlives the run; only the tail of its output is kept); maps its documented exit codes
//! to outcomes, reads the plan from `sas_plan`, and finds the action schemas its translator drops as
//! unreachable (absent from the operators of `output.sas`).
//!
//! The cost line of the plan file (`; cost = 7 (general cost)`) is kept in the report's
//! `stated_cost` (and, for a human, at the end of its log), so that step 4 and `plan` compare it with
//! the plan's cost on the model (a different number is an error there).

pub use super::fast_downward_error::FastDownwardError;
use super::fast_downward_error::PlanFileError;
use super::limits::Limits;
use super::outcome::{Outcome, PlanReport, StopReason};
use super::plan_text::{parse_plan_file, StatedCost};
use super::subprocess;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// The search configuration used by [`run`] (as in the paper: greedy search, LAMA's first iteration).
pub const ALIAS: &str = "lama-first";

/// The driver script: `$FAST_DOWNWARD` if set, else `fast-downward.py` or `fast-downward` on `PATH`.
pub fn find_driver() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("FAST_DOWNWARD") {
        let p = PathBuf::from(p);
        return p.exists().then_some(p);
    }
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["fast-downward.py", "fast-downward"] {
            let c = dir.join(name);
            if c.is_file() {
                return Some(c);
            }
        }
    }
    None
}

/// Solves the PDDL task with `--alias lama-first`.
pub fn run(driver: &Path, domain: &Path, problem: &Path, limits: &Limits) -> PlanReport {
    run_alias(driver, domain, problem, ALIAS, limits)
}

/// Solves the PDDL task with the given Fast Downward alias.
pub fn run_alias(
    driver: &Path,
    domain: &Path,
    problem: &Path,
    alias: &str,
    limits: &Limits,
) -> PlanReport {
    let started = Instant::now();
    let fail = |o: Outcome| PlanReport::new("fast-downward", o, started);
    let (domain, problem) = match (absolute(domain), absolute(problem)) {
        (Ok(d), Ok(p)) => (d, p),
        (Err(e), _) | (_, Err(e)) => return fail(Outcome::Error(e.to_string())),
    };
    let dir = match tempfile::Builder::new().prefix("pddl-forge-fd-").tempdir() {
        Ok(d) => d,
        Err(e) => return fail(Outcome::Error(FastDownwardError::TempDir(e).to_string())),
    };
    let mut args = limit_args(limits, started);
    args.extend(["--alias".into(), alias.to_string()]);
    args.push(domain.display().to_string());
    args.push(problem.display().to_string());
    let run = match execute(driver, &args, dir.path(), limits, started) {
        Ok(r) => r,
        Err(e) => return fail(Outcome::Error(e.to_string())),
    };
    let mut report = fail(Outcome::Error(String::new()));
    report.log = tail(&format!("{}\n{}", run.stdout, run.stderr), 40);
    let mut cost_line = None;
    report.expanded = last_count(&run.stdout, "Expanded ");
    report.generated = last_count(&run.stdout, "Generated ");
    report.outcome = match run.end {
        End::Limit(m) => m.into_outcome(),
        End::Exited(status) => match status.code() {
            // 1 to 3 mean "a plan was found, then a limit" only with a plan file: without one, exit
            // code 1 is what Python reports for an uncaught exception (a traceback on stderr).
            Some(code @ 0..=3) => match read_plan(dir.path()) {
                Ok((p, stated)) => {
                    cost_line = Some(stated);
                    Outcome::Solved(p)
                }
                Err(e) if code == 0 => {
                    Outcome::Error(format!("Fast Downward reported success but {e}"))
                }
                Err(e) => Outcome::Error(format!(
                    "Fast Downward exited with code {code} and {e}, so the driver failed (this is not \
                     the documented \"{}\"); last error output: {}",
                    exit_message(code),
                    stderr_tail(&run)
                )),
            },
            Some(code @ (10..=12)) => Outcome::Unsolvable(exit_message(code)),
            Some(code @ (20..=24)) => limit_outcome(code),
            Some(code @ (34 | 37)) => {
                Outcome::Unsupported(format!("{}: {}", exit_message(code), tail(&run.stderr, 5)))
            }
            Some(code) => Outcome::Error(format!(
                "{}; last output: {}",
                exit_message(code),
                tail(&format!("{}\n{}", run.stdout, run.stderr), 8)
            )),
            None => Outcome::Error(format!(
                "Fast Downward was killed by a signal ({status}); last error output: {}",
                stderr_tail(&run)
            )),
        },
    };
    if let Some(stated) = cost_line {
        report.log.push('\n');
        report.log.push_str(&cost_line_text(stated));
        report.stated_cost = stated;
    }
    report.seconds = started.elapsed().as_secs_f64();
    report
}

/// How a solved report's log states the plan file's cost line: `COST_LINE` then the line number and
/// the line (`sas_plan line 12: ; cost = 7 (general cost)`), or that it has none.
pub const COST_LINE: &str = "Fast Downward's plan file, sas_plan ";

fn cost_line_text(stated: Option<StatedCost>) -> String {
    match stated {
        None => format!("{COST_LINE}states no cost"),
        Some(s) => {
            let kind = match s.kind {
                Some(super::plan_text::CostKind::Unit) => " (unit cost)",
                Some(super::plan_text::CostKind::General) => " (general cost)",
                None => "",
            };
            format!("{COST_LINE}line {}: ; cost = {}{kind}", s.line, s.value)
        }
    }
}

/// The limit outcome of an exit code that reports one (20 to 24): 20 and 22 are memory; 21, 23 and
/// 24 (time and memory: the time limit is named first) are time.
fn limit_outcome(code: i32) -> Outcome {
    match code {
        20 | 22 => Outcome::MemoryLimit(exit_message(code)),
        _ => Outcome::TimeLimit(exit_message(code)),
    }
}

/// The last lines of the driver's error output (else of its output), or a note that there was none.
fn stderr_tail(run: &Run) -> String {
    let t = tail(&run.stderr, 12);
    let t = if t.is_empty() {
        tail(&run.stdout, 12)
    } else {
        t
    };
    if t.is_empty() {
        "(none)".to_string()
    } else {
        t
    }
}

/// Fast Downward's documented exit codes, as sentences.
pub fn exit_message(code: i32) -> String {
    let m = match code {
        0 => "a plan was found",
        1 => "a plan was found, then the planner ran out of memory",
        2 => "a plan was found, then the planner ran out of time",
        3 => "a plan was found, then the planner ran out of time and memory",
        10 => "the translator proved the task unsolvable (the goal is unreachable even when delete effects are ignored)",
        11 => "the search proved the task unsolvable (the reachable state space was exhausted)",
        12 => "the search ended without a plan; the configuration is incomplete, so this is no proof of unsolvability",
        20 => "the translator ran out of memory",
        21 => "the translator ran out of time",
        22 => "the search ran out of memory",
        23 => "the search ran out of time",
        24 => "the search ran out of time and memory",
        30 => "the translator failed with a critical error",
        31 => "the translator could not read the input (invalid PDDL)",
        32 => "the search failed with a critical error",
        33 => "the search could not read its input (invalid translator output or search options)",
        34 => "the search configuration does not support a feature of the task (e.g. axioms or conditional effects)",
        35 => "the Fast Downward driver failed with a critical error",
        36 => "the Fast Downward driver was given invalid input (arguments or files)",
        37 => "the Fast Downward driver does not support the requested configuration",
        _ => return format!("Fast Downward exited with the unknown code {code}"),
    };
    format!("{m} (exit code {code})")
}

/// Which domain action schemas Fast Downward's translator keeps as reachable operators.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TranslatorReachability {
    /// Action schema names of the domain (lower case, as the translator prints them).
    pub actions: Vec<String>,
    /// Schemas with at least one ground operator in `output.sas`.
    pub reachable: Vec<String>,
    /// Schemas with none: unreachable by the translator's relaxed reachability analysis.
    pub unreachable: Vec<String>,
    /// Ground operators in `output.sas`.
    pub operators: usize,
    /// The translator proved the goal unreachable (then `output.sas` is a trivial unsolvable task and
    /// every schema is listed as unreachable).
    pub goal_unreachable: bool,
    pub seconds: f64,
}

/// Runs only the translator (`--translate`, keeping unimportant variables so that operators are not
/// dropped for irrelevance) and reports the action schemas absent from its operators.
pub fn unreachable_actions(
    driver: &Path,
    domain: &Path,
    problem: &Path,
    limits: &Limits,
) -> Result<TranslatorReachability, FastDownwardError> {
    let started = Instant::now();
    let domain = absolute(domain)?;
    let problem = absolute(problem)?;
    let text = std::fs::read_to_string(&domain).map_err(|source| FastDownwardError::Read {
        path: domain.clone(),
        source,
    })?;
    let actions = domain_action_names(&text);
    let dir = tempfile::Builder::new()
        .prefix("pddl-forge-fd-")
        .tempdir()
        .map_err(FastDownwardError::TempDir)?;
    let mut args = limit_args(limits, started);
    args.extend([
        "--translate".to_string(),
        domain.display().to_string(),
        problem.display().to_string(),
        "--translate-options".to_string(),
        "--keep-unimportant-variables".to_string(),
    ]);
    let run = execute(driver, &args, dir.path(), limits, started)?;
    let code = match run.end {
        End::Limit(m) => return Err(m.into()),
        End::Exited(s) => s.code(),
    };
    let goal_unreachable = code == Some(10);
    if !matches!(code, Some(0) | Some(10)) {
        let msg = code
            .map(exit_message)
            .unwrap_or_else(|| "killed by a signal".into());
        return Err(FastDownwardError::TranslatorFailed {
            why: msg,
            output: tail(&format!("{}\n{}", run.stdout, run.stderr), 8),
        });
    }
    let sas = std::fs::read_to_string(dir.path().join("output.sas"))
        .map_err(FastDownwardError::NoTranslatorOutput)?;
    let ops = sas_operator_names(&sas);
    let mut reachable = Vec::new();
    let mut unreachable = Vec::new();
    for a in &actions {
        let used = ops.iter().any(|o| {
            o.split_whitespace()
                .next()
                .is_some_and(|n| n.eq_ignore_ascii_case(a))
        });
        if used {
            reachable.push(a.clone());
        } else {
            unreachable.push(a.clone());
        }
    }
    Ok(TranslatorReachability {
        actions,
        reachable,
        unreachable,
        operators: ops.len(),
        goal_unreachable,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// The operator names (`name arg ...`) of a translator output file.
pub fn sas_operator_names(sas: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut lines = sas.lines();
    while let Some(l) = lines.next() {
        if l.trim() == "begin_operator" {
            if let Some(name) = lines.next() {
                out.push(name.trim().to_string());
            }
        }
    }
    out
}

/// The action names declared in a PDDL domain text (`(:action NAME`), lower-cased, comments skipped.
pub fn domain_action_names(domain: &str) -> Vec<String> {
    let mut text = String::with_capacity(domain.len());
    for line in domain.lines() {
        text.push_str(line.split(';').next().unwrap_or(""));
        text.push('\n');
    }
    let lower = text.to_ascii_lowercase();
    let mut names: Vec<String> = Vec::new();
    let mut rest = lower.as_str();
    while let Some(i) = rest.find(":action") {
        let after = &rest[i + ":action".len()..];
        let boundary = after.chars().next().is_some_and(|c| c.is_whitespace());
        if boundary {
            if let Some(name) = after.split_whitespace().next() {
                let name = name.trim_end_matches(')').to_string();
                if !name.is_empty() && !names.contains(&name) {
                    names.push(name);
                }
            }
        }
        rest = after;
    }
    names
}

enum End {
    Exited(ExitStatus),
    Limit(StopReason),
}

struct Run {
    end: End,
    stdout: String,
    stderr: String,
}

fn absolute(p: &Path) -> Result<PathBuf, FastDownwardError> {
    std::fs::canonicalize(p).map_err(|source| FastDownwardError::Open {
        path: p.to_path_buf(),
        source,
    })
}

/// How the driver is started: as the file says. An executable (with a shebang, or a binary) is
/// executed; only a non-executable `.py` goes through `$PYTHON` (default `python3`).
fn driver_command(driver: &Path) -> Result<Command, FastDownwardError> {
    use std::os::unix::fs::PermissionsExt;
    let meta = std::fs::metadata(driver).map_err(|source| FastDownwardError::DriverUnreadable {
        path: driver.to_path_buf(),
        source,
    })?;
    if !meta.is_file() {
        return Err(FastDownwardError::DriverNotAFile(driver.to_path_buf()));
    }
    if meta.permissions().mode() & 0o111 != 0 {
        return Ok(Command::new(driver));
    }
    if driver.extension().is_some_and(|e| e == "py") {
        let mut c = Command::new(std::env::var_os("PYTHON").unwrap_or_else(|| "python3".into()));
        c.arg(driver);
        return Ok(c);
    }
    Err(FastDownwardError::DriverNotRunnable(driver.to_path_buf()))
}

/// Why an executable could not be started, with its interpreter line when it has one.
fn start_error(driver: &Path, source: std::io::Error) -> FastDownwardError {
    let shebang = std::fs::read(driver).ok().and_then(|b| {
        let line = b.split(|&c| c == b'\n').next()?.to_vec();
        let line = String::from_utf8_lossy(&line).trim().to_string();
        line.starts_with("#!").then_some(line)
    });
    FastDownwardError::Start {
        driver: driver.to_path_buf(),
        interpreter: shebang.filter(|_| source.kind() == std::io::ErrorKind::NotFound),
        source,
    }
}

/// Runs the driver in `dir`, in its own process group; the guard in `subprocess` kills the group
/// and every process the driver started (also one that left the group) on every way out.
fn execute(
    driver: &Path,
    args: &[String],
    dir: &Path,
    limits: &Limits,
    started: Instant,
) -> Result<Run, FastDownwardError> {
    let driver =
        std::fs::canonicalize(driver).map_err(|source| FastDownwardError::DriverMissing {
            path: driver.to_path_buf(),
            source,
        })?;
    let mut cmd = driver_command(&driver)?;
    cmd.args(args).current_dir(dir);
    let mut child = subprocess::spawn(cmd).map_err(|e| start_error(&driver, e))?;
    let end = loop {
        match child.try_wait() {
            Ok(Some(status)) => break End::Exited(status),
            Ok(None) => {}
            Err(e) => return Err(FastDownwardError::Wait(e)),
        }
        let cancelled = limits
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed));
        if cancelled {
            break End::Limit(StopReason::Cancelled);
        }
        if let Some(t) = limits.timeout {
            if started.elapsed() >= t {
                break End::Limit(StopReason::TimeLimit(format!(
                    "time limit of {:.3} s reached",
                    t.as_secs_f64()
                )));
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let (stdout, stderr) = child.finish();
    Ok(Run {
        end,
        stdout,
        stderr,
    })
}

/// The driver's own limits: its `--overall-memory-limit`, and an `--overall-time-limit` of the time
/// left (rounded up, plus a second) so that it stops by itself even if pddl-forge is killed.
fn limit_args(limits: &Limits, started: Instant) -> Vec<String> {
    let mut args = Vec::new();
    if let Some(t) = limits.timeout {
        let left = t.saturating_sub(started.elapsed());
        let secs = left.as_secs() + 1 + u64::from(left.subsec_nanos() > 0);
        args.push("--overall-time-limit".into());
        args.push(format!("{secs}s"));
    }
    if let Some(m) = limits.max_memory_bytes {
        args.push("--overall-memory-limit".into());
        args.push(format!("{}M", (m / (1024 * 1024)).max(1)));
    }
    args
}

/// The plan file: `sas_plan`, or the last of `sas_plan.1`, `sas_plan.2`, ... (anytime configurations),
/// with the cost its cost line states.
fn read_plan(dir: &Path) -> Result<(super::plan_text::Plan, Option<StatedCost>), PlanFileError> {
    let mut best: Option<(usize, PathBuf)> = None;
    let single = dir.join("sas_plan");
    if single.exists() {
        best = Some((0, single));
    }
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(n) = name
                .strip_prefix("sas_plan.")
                .and_then(|n| n.parse::<usize>().ok())
            {
                if best.as_ref().is_none_or(|(b, _)| n > *b) {
                    best = Some((n, e.path()));
                }
            }
        }
    }
    let (_, path) = best.ok_or(PlanFileError::Missing)?;
    let text = std::fs::read_to_string(&path).map_err(PlanFileError::Read)?;
    let file = parse_plan_file(&text).map_err(PlanFileError::Parse)?;
    Ok((file.plan, file.stated_cost))
}

fn last_count(out: &str, prefix: &str) -> usize {
    out.lines()
        .rev()
        .filter_map(|l| {
            let i = l.find(prefix)?;
            l[i + prefix.len()..]
                .split_whitespace()
                .next()?
                .parse()
                .ok()
        })
        .next()
        .unwrap_or(0)
}

fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_operators_and_actions() {
        let sas = "begin_version\n3\nend_version\nbegin_operator\nmove rooma roomb\n0\n1\nend_operator\nbegin_operator\npick ball1 rooma left\n0\nend_operator\n";
        assert_eq!(
            sas_operator_names(sas),
            vec!["move rooma roomb", "pick ball1 rooma left"]
        );
        let d = "(define (domain d) ; (:action fake\n (:action Move :parameters ()) (:action pick-up\n:parameters (?x)))";
        assert_eq!(domain_action_names(d), vec!["move", "pick-up"]);
        assert!(exit_message(12).contains("no proof"));
        assert_eq!(
            last_count("Expanded 3 state(s).\nExpanded 7 state(s).", "Expanded "),
            7
        );
    }

    #[test]
    fn the_cost_line_is_stated_in_the_log() {
        use crate::plan::plan_text::CostKind;
        let stated = StatedCost {
            value: 42,
            kind: Some(CostKind::General),
            line: 9,
        };
        assert_eq!(
            cost_line_text(Some(stated)),
            format!("{COST_LINE}line 9: ; cost = 42 (general cost)")
        );
        assert_eq!(cost_line_text(None), format!("{COST_LINE}states no cost"));
    }

    #[test]
    fn limit_exit_codes_are_typed() {
        use crate::plan::outcome::Status;
        for (code, status) in [
            (20, Status::MemoryLimit),
            (21, Status::TimeLimit),
            (22, Status::MemoryLimit),
            (23, Status::TimeLimit),
            (24, Status::TimeLimit),
        ] {
            let o = limit_outcome(code);
            assert_eq!(o.status(), status, "exit code {code}");
            assert!(o.message().contains(&format!("exit code {code}")));
        }
    }

    #[test]
    fn the_driver_gets_its_own_time_and_memory_limits() {
        let limits = Limits::standard(Duration::from_millis(2500));
        let args = limit_args(&limits, Instant::now());
        assert_eq!(
            args,
            [
                "--overall-time-limit",
                "4s",
                "--overall-memory-limit",
                "2048M"
            ]
        );
        assert!(limit_args(&Limits::default(), Instant::now()).is_empty());
    }
}
