//! The real Fast Downward planner as a subprocess: runs its driver on PDDL files in a temporary
//! directory and its own process group (the whole group is killed on timeout or cancel), maps its
//! documented exit codes to outcomes, reads the plan from `sas_plan`, and finds the action schemas
//! its translator drops as unreachable (absent from the operators of `output.sas`).

use super::{parse_plan, Limits, Outcome, PlanReport, StopReason};
use serde::Serialize;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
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
        (Err(e), _) | (_, Err(e)) => return fail(Outcome::Error(e)),
    };
    let dir = match tempfile::Builder::new().prefix("pddl-forge-fd-").tempdir() {
        Ok(d) => d,
        Err(e) => {
            return fail(Outcome::Error(format!(
                "cannot create a temporary directory: {e}"
            )))
        }
    };
    let mut args: Vec<String> = Vec::new();
    if let Some(m) = limits.max_memory_bytes {
        args.push("--overall-memory-limit".into());
        args.push(format!("{}M", (m / (1024 * 1024)).max(1)));
    }
    args.extend(["--alias".into(), alias.to_string()]);
    args.push(domain.display().to_string());
    args.push(problem.display().to_string());
    let run = match execute(driver, &args, dir.path(), limits, started) {
        Ok(r) => r,
        Err(e) => return fail(Outcome::Error(e)),
    };
    let mut report = fail(Outcome::Error(String::new()));
    report.log = tail(&format!("{}\n{}", run.stdout, run.stderr), 40);
    report.expanded = last_count(&run.stdout, "Expanded ");
    report.generated = last_count(&run.stdout, "Generated ");
    report.outcome = match run.end {
        End::Limit(m) => m.into_outcome(),
        End::Exited(status) => match status.code() {
            Some(code @ 0..=3) => match read_plan(dir.path()) {
                Ok(p) => Outcome::Solved(p),
                Err(e) if code == 0 => {
                    Outcome::Error(format!("Fast Downward reported success but {e}"))
                }
                Err(_) => limit_outcome(code),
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
            None => Outcome::Error(format!("Fast Downward was killed by a signal ({status})")),
        },
    };
    report.seconds = started.elapsed().as_secs_f64();
    report
}

/// The limit outcome of an exit code that reports one: 1, 20 and 22 are memory; 2, 3, 21, 23 and 24
/// (time and memory: the time limit is named first) are time.
fn limit_outcome(code: i32) -> Outcome {
    match code {
        1 | 20 | 22 => Outcome::MemoryLimit(exit_message(code)),
        _ => Outcome::TimeLimit(exit_message(code)),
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
) -> Result<TranslatorReachability, String> {
    let started = Instant::now();
    let domain = absolute(domain)?;
    let problem = absolute(problem)?;
    let text = std::fs::read_to_string(&domain)
        .map_err(|e| format!("cannot read {}: {e}", domain.display()))?;
    let actions = domain_action_names(&text);
    let dir = tempfile::Builder::new()
        .prefix("pddl-forge-fd-")
        .tempdir()
        .map_err(|e| format!("cannot create a temporary directory: {e}"))?;
    let args = vec![
        "--translate".to_string(),
        domain.display().to_string(),
        problem.display().to_string(),
        "--translate-options".to_string(),
        "--keep-unimportant-variables".to_string(),
    ];
    let run = execute(driver, &args, dir.path(), limits, started)?;
    let code = match run.end {
        End::Limit(m) => return Err(m.message()),
        End::Exited(s) => s.code(),
    };
    let goal_unreachable = code == Some(10);
    if !matches!(code, Some(0) | Some(10)) {
        let msg = code
            .map(exit_message)
            .unwrap_or_else(|| "killed by a signal".into());
        return Err(format!(
            "the translator failed: {msg}; last output: {}",
            tail(&format!("{}\n{}", run.stdout, run.stderr), 8)
        ));
    }
    let sas = std::fs::read_to_string(dir.path().join("output.sas"))
        .map_err(|e| format!("the translator wrote no output.sas: {e}"))?;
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

fn absolute(p: &Path) -> Result<PathBuf, String> {
    std::fs::canonicalize(p).map_err(|e| format!("cannot open {}: {e}", p.display()))
}

/// Runs the driver in `dir`, in its own process group; kills the group on timeout or cancel.
fn execute(
    driver: &Path,
    args: &[String],
    dir: &Path,
    limits: &Limits,
    started: Instant,
) -> Result<Run, String> {
    let driver = absolute(driver).map_err(|e| format!("Fast Downward driver: {e}"))?;
    let out_path = dir.join("planner.stdout");
    let err_path = dir.join("planner.stderr");
    let stdout = std::fs::File::create(&out_path).map_err(|e| e.to_string())?;
    let stderr = std::fs::File::create(&err_path).map_err(|e| e.to_string())?;
    let mut cmd = if driver.extension().is_some_and(|e| e == "py") {
        let mut c = Command::new(std::env::var_os("PYTHON").unwrap_or_else(|| "python3".into()));
        c.arg(&driver);
        c
    } else {
        Command::new(&driver)
    };
    cmd.args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .process_group(0);
    let mut child = cmd
        .spawn()
        .map_err(|e| format!("cannot start Fast Downward ({}): {e}", driver.display()))?;
    let end = loop {
        match child.try_wait() {
            Ok(Some(status)) => break End::Exited(status),
            Ok(None) => {}
            Err(e) => {
                kill_group(&mut child);
                return Err(format!("cannot wait for Fast Downward: {e}"));
            }
        }
        let cancelled = limits
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed));
        if cancelled {
            kill_group(&mut child);
            break End::Limit(StopReason::Cancelled);
        }
        if let Some(t) = limits.timeout {
            if started.elapsed() >= t {
                kill_group(&mut child);
                break End::Limit(StopReason::TimeLimit(format!(
                    "time limit of {:.3} s reached",
                    t.as_secs_f64()
                )));
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let read = |p: &Path| {
        std::fs::read(p)
            .map(|b| String::from_utf8_lossy(&b).into_owned())
            .unwrap_or_default()
    };
    Ok(Run {
        end,
        stdout: read(&out_path),
        stderr: read(&err_path),
    })
}

/// Kills the child's whole process group (the driver starts translator and search as children).
fn kill_group(child: &mut Child) {
    let pgid = child.id();
    let killed = Command::new("kill")
        .args(["-KILL", "--", &format!("-{pgid}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !killed {
        let _ = child.kill();
    }
    let _ = child.wait();
}

/// The plan file: `sas_plan`, or the last of `sas_plan.1`, `sas_plan.2`, ... (anytime configurations).
fn read_plan(dir: &Path) -> Result<super::Plan, String> {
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
    let (_, path) = best.ok_or("no plan file (sas_plan) was written")?;
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read the plan: {e}"))?;
    parse_plan(&text).map_err(|e| format!("cannot parse the plan: {e}"))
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
    fn limit_exit_codes_are_typed() {
        use crate::plan::Status;
        for (code, status) in [
            (1, Status::MemoryLimit),
            (2, Status::TimeLimit),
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

    /// Live (non-zombie) processes of a process group, from /proc.
    fn live_in_group(pgid: u32) -> usize {
        let mut n = 0;
        for e in std::fs::read_dir("/proc").unwrap().flatten() {
            let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
                continue;
            };
            let Some(close) = stat.rfind(')') else {
                continue;
            };
            let f: Vec<&str> = stat[close + 1..].split_whitespace().collect();
            if f.len() > 2 && f[2] == pgid.to_string() && f[0] != "Z" {
                n += 1;
            }
        }
        n
    }

    #[test]
    fn kill_group_kills_grandchildren() {
        let mut child = Command::new("sh")
            .args(["-c", "sleep 30 & sleep 30 & wait"])
            .process_group(0)
            .spawn()
            .unwrap();
        let pgid = child.id();
        std::thread::sleep(Duration::from_millis(200));
        assert!(live_in_group(pgid) >= 3, "shell and two sleeps");
        kill_group(&mut child);
        std::thread::sleep(Duration::from_millis(200));
        assert_eq!(live_in_group(pgid), 0);
    }
}
