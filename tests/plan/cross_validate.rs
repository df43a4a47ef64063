//! The built-in planner's plans and our validator's verdicts, checked against an independent
//! validator: unified-planning (PyPI, pure Python: its PDDL reader and SequentialPlanValidator),
//! run by `scripts/cross_validate.py` with the Python that `scripts/install-cross-validator.sh`
//! installs when it is not there. Every plan the planner finds is valid to both validators, at the
//! same cost where the task has a metric; without its last step it is invalid to both; with two
//! steps swapped, an argument replaced by another object of the plan, or an object that does not
//! exist, both give the same verdict. The domains the independent validator cannot read are in
//! `UNREAD`, with why, and a test checks that it still cannot; psr-middle among them is judged by
//! Fast Downward itself instead (`scripts/fd_validate.py`).
#![allow(clippy::unwrap_used)]

use crate::util;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Where a domain lies.
#[derive(Clone, Copy)]
enum Set {
    /// `../shared/benchmarks`
    Strips,
    /// `../shared/benchmarks-adl`
    Adl,
}

impl Set {
    fn dir(self) -> PathBuf {
        match self {
            Set::Strips => util::benchmarks_dir(),
            Set::Adl => util::benchmarks_adl_dir(),
        }
    }
}

/// The domains the independent validator reads, what they use beyond STRIPS, and the problems
/// planned on each: p01–p03, fewer where the built-in planner takes seconds in a debug build. The
/// slowest to plan come first (see `in_two`).
const READ: &[(Set, &str, &[&str])] = &[
    // Conditional effects and action costs; p01 alone: the planner needs over 30 s for p02, p03.
    (Set::Adl, "spider-sat18", &["p01"]),
    // Action costs given by functions; p02 alone: p01 and p03 take the planner 10–20 s (debug).
    (Set::Adl, "data-network-sat18", &["p02"]),
    // Conditional effects under forall.
    (Set::Adl, "briefcaseworld", &["p01", "p02", "p03"]),
    (Set::Adl, "miconic-simpleadl", &["p01", "p02", "p03"]),
    (Set::Adl, "nurikabe-sat18", &["p01", "p02", "p03"]),
    (Set::Adl, "caldera-sat18", &["p01", "p02", "p03"]),
    // exists, forall and imply in preconditions.
    (Set::Adl, "fridge", &["p01", "p02", "p03"]),
    (Set::Strips, "gripper", &["p01", "p02", "p03"]),
    // p01's goal holds at the start (no step to drop): the next three problems there are.
    (Set::Strips, "blocksworld", &["p05", "p10", "p15"]),
    (Set::Strips, "logistics", &["p01", "p02", "p03"]),
    // Action costs given by functions, some of them left undefined.
    (Set::Strips, "elevators", &["p01", "p02", "p03"]),
];

/// The domains the independent validator cannot read: domain, why, and what its error says.
const UNREAD: &[(Set, &str, &str, &str)] = &[(
    Set::Adl,
    "psr-middle",
    "derived predicates: unified-planning's PDDL reader has no `:derived`",
    "ParseException",
)];

/// What both validators must say about a plan.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    Valid,
    Invalid,
    /// The same verdict, whichever it is.
    Agree,
}

/// One plan to judge: what it is, its file, and what both must say.
struct Case {
    what: String,
    file: PathBuf,
    expect: Expect,
}

/// A verdict: valid or not, the cost when known, whether the task has action costs (ours only),
/// and the validator's words.
#[derive(Debug)]
struct Verdict {
    valid: bool,
    cost: Option<f64>,
    general_cost: bool,
    text: String,
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
}

/// The built-in planner's plan as `plan` prints it: `(action a b)` lines, then the cost line.
fn plan(domain: &Path, problem: &Path) -> String {
    let o = bin()
        .arg("plan")
        .args([domain, problem])
        .args(["--timeout", "120"])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}: the built-in planner found no plan (exit {:?}):\n{}",
        problem.display(),
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// Our validator's verdict, through `pddl-forge validate --format json`.
fn ours(domain: &Path, problem: &Path, plan: &Path) -> Verdict {
    let o = bin()
        .arg("validate")
        .args([domain, problem, plan])
        .args(["--format", "json"])
        .output()
        .unwrap();
    let code = o.status.code();
    assert!(
        matches!(code, Some(0 | 1)),
        "{}: pddl-forge validate gave no verdict (exit {code:?}):\n{}",
        plan.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let valid = v["valid"].as_bool().unwrap();
    assert_eq!(valid, code == Some(0), "the exit code is the verdict");
    let cost = v["cost"]["value"].as_f64();
    let general_cost = v["cost"]["kind"] == "general";
    let mut brief = v.clone();
    if let Some(o) = brief.as_object_mut() {
        o.remove("trace");
    }
    let text = format!("{} {brief}", if valid { "valid" } else { "invalid" });
    Verdict {
        valid,
        cost,
        general_cost,
        text,
    }
}

/// A domain, a problem and the plans to judge on it.
type Task = (PathBuf, PathBuf, Vec<PathBuf>);

/// The independent validator's verdicts on many tasks at once (one start of Python), the list of
/// them written to `list`: one line per plan, in order.
fn theirs(list: &Path, tasks: &[&Task]) -> Vec<String> {
    let rows: Vec<String> = tasks
        .iter()
        .map(|(d, p, plans)| {
            let mut row = vec![d.display().to_string(), p.display().to_string()];
            row.extend(plans.iter().map(|f| f.display().to_string()));
            row.join("\t")
        })
        .collect();
    std::fs::write(list, rows.join("\n") + "\n").unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/cross_validate.py");
    let o = Command::new(util::cross_validator_python())
        .arg(script)
        .arg("--tasks")
        .arg(list)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<String> = stdout.lines().map(str::to_string).collect();
    let plans: usize = tasks.iter().map(|t| t.2.len()).sum();
    assert_eq!(
        lines.len(),
        plans,
        "one line per plan from cross_validate.py (exit {:?}):\n{stdout}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    lines
}

/// Reads a line of cross_validate.py: None when it gave no verdict (`error: ...`).
fn their_verdict(line: &str) -> Option<Verdict> {
    if line.starts_with("error:") {
        return None;
    }
    let valid = line.starts_with("valid");
    assert!(valid || line.starts_with("invalid:"), "{line}");
    let cost = line
        .split_once(", cost ")
        .map(|(_, c)| c.trim_end_matches(')').parse::<f64>().unwrap());
    Some(Verdict {
        valid,
        cost,
        general_cost: false,
        text: line.to_string(),
    })
}

/// The plan's `(action ...)` lines, as tokens.
fn steps(plan: &str) -> Vec<Vec<String>> {
    plan.lines()
        .filter(|l| l.trim_start().starts_with('('))
        .map(|l| {
            l.trim()
                .trim_matches(['(', ')'])
                .split_whitespace()
                .map(str::to_string)
                .collect()
        })
        .collect()
}

fn text(steps: &[Vec<String>]) -> String {
    steps
        .iter()
        .map(|s| format!("({})\n", s.join(" ")))
        .collect()
}

/// Another object for argument `k` of step `i`: one that the same action takes at the same place
/// elsewhere in the plan (so of a fitting type), else any other argument of the plan.
fn other_object(steps: &[Vec<String>], i: usize, k: usize) -> Option<String> {
    let now = &steps[i][k];
    let same_place = steps
        .iter()
        .filter(|s| s[0] == steps[i][0] && s.len() > k)
        .map(|s| &s[k]);
    let anywhere = steps.iter().flat_map(|s| s.iter().skip(1));
    same_place.chain(anywhere).find(|o| *o != now).cloned()
}

/// The plan, and its broken copies, with what both validators must say of each.
fn variants(plan: &str) -> Vec<(String, String, Expect)> {
    let s = steps(plan);
    let n = s.len();
    assert!(n > 0, "a problem whose plan has steps:\n{plan}");
    let mut v = vec![
        ("as planned".to_string(), plan.to_string(), Expect::Valid),
        (
            "without its last step".to_string(),
            text(&s[..n - 1]),
            Expect::Invalid,
        ),
    ];
    let mut at: Vec<usize> = vec![0, n / 2, n.saturating_sub(2)];
    at.sort_unstable();
    at.dedup();
    for &i in at.iter().filter(|&&i| i + 1 < n) {
        let mut t = s.clone();
        t.swap(i, i + 1);
        v.push((
            format!("steps {} and {} swapped", i + 1, i + 2),
            text(&t),
            Expect::Agree,
        ));
    }
    for &i in &at {
        let Some(k) = (1..s[i].len()).last() else {
            continue;
        };
        if let Some(o) = other_object(&s, i, k) {
            let mut t = s.clone();
            t[i][k] = o.clone();
            v.push((
                format!("step {}'s argument {k} replaced by {o}", i + 1),
                text(&t),
                Expect::Agree,
            ));
        }
    }
    if let Some(i) = (0..n).find(|&i| s[i].len() > 1) {
        let mut t = s.clone();
        t[i][1] = "no-such-object".to_string();
        v.push((
            format!("step {} names an object that does not exist", i + 1),
            text(&t),
            Expect::Invalid,
        ));
    }
    v
}

/// What is wrong with two verdicts on one plan, if anything.
fn disagreement(expect: Expect, ours: &Verdict, theirs: &Verdict) -> Option<String> {
    let wanted = match expect {
        Expect::Valid => ours.valid && theirs.valid,
        Expect::Invalid => !ours.valid && !theirs.valid,
        Expect::Agree => ours.valid == theirs.valid,
    };
    if !wanted {
        return Some(format!("expected {expect:?}"));
    }
    match (ours.valid, ours.cost, theirs.cost) {
        (true, Some(a), Some(b)) if (a - b).abs() > 1e-9 => Some(format!("costs {a} and {b}")),
        (true, _, None) if ours.general_cost => Some("no cost from unified-planning".into()),
        _ => None,
    }
}

/// `f` on every item, in two threads (the machine has two cores) that each take the next item
/// left, the results in order: put the slow items first.
fn in_two<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(item) = items.get(i) else {
                return done;
            };
            done.push((i, f(item)));
        }
    };
    let mut all = std::thread::scope(|s| {
        let other = s.spawn(work);
        let mut all = work();
        all.extend(other.join().unwrap());
        all
    });
    all.sort_by_key(|(i, _)| *i);
    all.into_iter().map(|(_, r)| r).collect()
}

/// Plans one problem with the built-in planner and writes the plan and its broken copies.
fn prepare(dir: &Path, (set, domain, p): (Set, &str, &str)) -> (Task, Vec<Case>) {
    let d = set.dir().join(domain);
    let (df, pf) = (d.join("domain.pddl"), d.join(format!("{p}.pddl")));
    let planned = plan(&df, &pf);
    let mut cases = Vec::new();
    for (i, (what, text, expect)) in variants(&planned).into_iter().enumerate() {
        let file = dir.join(format!("{domain}-{p}-{i}.plan"));
        std::fs::write(&file, text).unwrap();
        cases.push(Case {
            what: format!("{domain}/{p}: the plan {what}"),
            file,
            expect,
        });
    }
    let files = cases.iter().map(|c| c.file.clone()).collect();
    ((df, pf, files), cases)
}

#[test]
fn the_planners_plans_and_our_verdicts_agree_with_an_independent_validator() {
    let dir = tempfile::tempdir().unwrap();
    let start = Instant::now();
    let problems: Vec<(Set, &str, &str)> = READ
        .iter()
        .flat_map(|&(set, domain, ps)| ps.iter().map(move |&p| (set, domain, p)))
        .collect();
    let prepared = in_two(&problems, |&p| prepare(dir.path(), p));
    let planned = start.elapsed();
    // The independent validator in two processes, while ours runs here.
    let tasks: Vec<&Task> = prepared.iter().map(|(t, _)| t).collect();
    let even: Vec<&Task> = tasks.iter().step_by(2).copied().collect();
    let odd: Vec<&Task> = tasks.iter().skip(1).step_by(2).copied().collect();
    let (lines_even, lines_odd, ours_all) = std::thread::scope(|s| {
        let a = s.spawn(|| theirs(&dir.path().join("even.tsv"), &even));
        let b = s.spawn(|| theirs(&dir.path().join("odd.tsv"), &odd));
        let mine: Vec<Vec<Verdict>> = prepared
            .iter()
            .map(|((df, pf, _), cases)| cases.iter().map(|c| ours(df, pf, &c.file)).collect())
            .collect();
        (a.join().unwrap(), b.join().unwrap(), mine)
    });
    let elapsed = start.elapsed();
    // Each task's lines, back in the order of `prepared`.
    let mut by_task: Vec<Vec<String>> = Vec::new();
    let (mut le, mut lo) = (lines_even.into_iter(), lines_odd.into_iter());
    for (i, (_, cases)) in prepared.iter().enumerate() {
        let half = if i % 2 == 0 { &mut le } else { &mut lo };
        by_task.push(half.by_ref().take(cases.len()).collect());
    }
    let mut failures = Vec::new();
    let (mut judged, mut broken_but_valid) = (0, 0);
    for (((_, cases), lines), mine) in prepared.iter().zip(&by_task).zip(&ours_all) {
        for ((c, line), our) in cases.iter().zip(lines).zip(mine) {
            let Some(their) = their_verdict(line) else {
                failures.push(format!(
                    "{}: no verdict from unified-planning: {line}",
                    c.what
                ));
                continue;
            };
            judged += 1;
            broken_but_valid += usize::from(c.expect == Expect::Agree && their.valid);
            if let Some(why) = disagreement(c.expect, our, &their) {
                let plan = std::fs::read_to_string(&c.file).unwrap();
                failures.push(format!(
                    "{} ({}): {why}\n  ours:   {}\n  theirs: {}\n  plan:\n{plan}",
                    c.what,
                    c.file.display(),
                    our.text,
                    their.text
                ));
            }
        }
    }
    println!(
        "{judged} plans of {} problems judged ({broken_but_valid} broken copies still valid): \
         planned in {planned:.1?}, validated in {:.1?}",
        problems.len(),
        elapsed - planned
    );
    if !failures.is_empty() {
        let kept = dir.keep();
        panic!(
            "{} of {judged} plans (the files kept in {}):\n{}",
            failures.len(),
            kept.display(),
            failures.join("\n")
        );
    }
    assert!(judged >= 5 * problems.len(), "{judged} plans judged");
}

#[test]
fn the_domains_it_cannot_read_are_listed_with_why() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.plan");
    std::fs::write(&empty, "").unwrap();
    let tasks: Vec<_> = UNREAD
        .iter()
        .map(|&(set, domain, _, _)| {
            let d = set.dir().join(domain);
            (
                d.join("domain.pddl"),
                d.join("p01.pddl"),
                vec![empty.clone()],
            )
        })
        .collect();
    let tasks: Vec<&Task> = tasks.iter().collect();
    let lines = theirs(&dir.path().join("tasks.tsv"), &tasks);
    for (line, (_, domain, why, says)) in lines.iter().zip(UNREAD) {
        assert!(
            line.starts_with("error: cannot read the task") && line.contains(says),
            "{domain} ({why}): unified-planning now says `{line}`; if it reads the domain, move it to READ"
        );
    }
}

/// Fast Downward as the validator (`scripts/fd_validate.py`): the plan becomes a task whose only
/// solution it is, and Fast Downward's own translator and search decide, derived predicates and
/// all. `None` when it gave no verdict.
fn fast_downward_verdict(domain: &Path, problem: &Path, plan: &Path) -> Option<Verdict> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/fd_validate.py");
    let o = Command::new(std::env::var_os("PYTHON").unwrap_or_else(|| "python3".into()))
        .arg(script)
        .arg(util::fast_downward())
        .args([domain, problem, plan])
        .output()
        .unwrap();
    assert!(
        matches!(o.status.code(), Some(0 | 2)),
        "fd_validate.py: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    if o.status.code() != Some(0) {
        return None;
    }
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    Some(Verdict {
        valid: v["valid"].as_bool().unwrap(),
        cost: v["cost"].as_f64(),
        general_cost: false,
        text: v.to_string(),
    })
}

/// psr-middle, which unified-planning cannot read (`UNREAD`), is judged by Fast Downward itself:
/// every plan of p01–p06 is valid to it and to us at the same cost, without its last step invalid
/// to both, and each other broken copy gets the same verdict from both. miconic-simpleadl and
/// briefcaseworld (quantifiers, conditional effects) check the method on domains both read
/// (fridge's original domain Fast Downward's parser rejects).
#[test]
fn derived_predicate_plans_agree_with_fast_downward_as_validator() {
    let dir = tempfile::tempdir().unwrap();
    let mut problems: Vec<(&str, &str)> = ["p01", "p02", "p03", "p04", "p05", "p06"]
        .iter()
        .map(|&p| ("psr-middle", p))
        .collect();
    problems.extend([("miconic-simpleadl", "p01"), ("briefcaseworld", "p01")]);
    let mut judged = 0;
    for (domain, problem) in problems {
        let d = util::benchmarks_adl_dir().join(domain);
        let (dom, prob) = (d.join("domain.pddl"), d.join(format!("{problem}.pddl")));
        let planned = plan(&dom, &prob);
        for (i, (what, text, expect)) in variants(&planned).into_iter().enumerate() {
            let file = dir.path().join(format!("{domain}-{problem}-{i}.plan"));
            std::fs::write(&file, &text).unwrap();
            let us = ours(&dom, &prob, &file);
            let Some(fd) = fast_downward_verdict(&dom, &prob, &file) else {
                // Fast Downward refuses a step naming an object the problem lacks: ours too.
                assert!(!us.valid, "{domain} {problem} {what}: {}", us.text);
                continue;
            };
            let case = format!(
                "{domain} {problem}, {what}:\n ours {}\n fd   {}",
                us.text, fd.text
            );
            assert_eq!(us.valid, fd.valid, "{case}");
            match expect {
                Expect::Valid => assert!(us.valid && us.cost == fd.cost, "{case}"),
                Expect::Invalid => assert!(!us.valid, "{case}"),
                Expect::Agree => {}
            }
            judged += 1;
        }
    }
    assert!(judged >= 8 * 4, "only {judged} plans judged");
}
