//! Shared helpers for integration tests: where the benchmarks are, the real Fast Downward, and the
//! independent plan validator.
#![allow(dead_code)]

pub mod behaviour;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// `../shared/benchmarks` next to the repository, or `$PDDL_FORGE_BENCHMARKS`.
pub fn benchmarks_dir() -> PathBuf {
    if let Ok(d) = std::env::var("PDDL_FORGE_BENCHMARKS") {
        return PathBuf::from(d);
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks")
}

/// `../shared/benchmarks-adl` next to the repository (beside the STRIPS benchmarks), or
/// `$PDDL_FORGE_BENCHMARKS_ADL`; like the STRIPS set, a required test input.
pub fn benchmarks_adl_dir() -> PathBuf {
    if let Ok(d) = std::env::var("PDDL_FORGE_BENCHMARKS_ADL") {
        return PathBuf::from(d);
    }
    benchmarks_dir().with_file_name("benchmarks-adl")
}

/// A file under the benchmarks directory, e.g. `bench("gripper/domain.pddl")`. Panics (test failure)
/// with a clear message when it is missing: the benchmarks are a required test input.
pub fn bench(rel: &str) -> PathBuf {
    let p = benchmarks_dir().join(rel);
    assert!(
        p.exists(),
        "benchmark file {} is missing (set PDDL_FORGE_BENCHMARKS)",
        p.display()
    );
    p
}

/// Writes, in `dir`, a STRIPS task whose grounding cannot end in a short time (one action with five
/// parameters over 20 objects: 3.2e6 instances, under the memory bound so not refused before
/// grounding); returns the domain and problem paths.
pub fn blowup_task(dir: &Path) -> (PathBuf, PathBuf) {
    let d = dir.join("blowup-domain.pddl");
    let p = dir.join("blowup-problem.pddl");
    std::fs::write(
        &d,
        "(define (domain blowup) (:requirements :strips :typing) (:types thing)
  (:predicates (ready) (done ?a - thing))
  (:action six :parameters (?a ?b ?c ?d ?e - thing) :precondition (ready) :effect (done ?a)))",
    )
    .unwrap();
    let objects: Vec<String> = (1..=20).map(|i| format!("o{i}")).collect();
    std::fs::write(
        &p,
        format!(
            "(define (problem p) (:domain blowup) (:objects {} - thing) (:init (ready)) (:goal (done o1)))",
            objects.join(" ")
        ),
    )
    .unwrap();
    (d, p)
}

/// Runs `pddl-forge ARGS` with the demo provider and no provider keys.
pub fn forge_demo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .env("PDDL_FORGE_PROVIDER", "demo")
        .env_remove("OPENAI_API_KEY")
        .env_remove("ANTHROPIC_API_KEY")
        .output()
        .unwrap()
}

/// `pddl-forge run --scenario gripper --out OUT` with the demo provider, which must complete.
pub fn demo_gripper_run(out: &Path) {
    let o = forge_demo(&[
        "run",
        "--scenario",
        "gripper",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()))
}

/// The real Fast Downward driver: `$FAST_DOWNWARD`, else installed once (PyPI `up-fast-downward`)
/// into `target/fd-venv` by `scripts/install-fast-downward.sh`. A test that needs it fails, loudly,
/// if it cannot be installed: it is never skipped.
pub fn fast_downward() -> PathBuf {
    static DRIVER: OnceLock<PathBuf> = OnceLock::new();
    DRIVER
        .get_or_init(|| installed("FAST_DOWNWARD", "install-fast-downward.sh", "Fast Downward"))
        .clone()
}

/// What one run of the real Fast Downward (`--alias lama-first`) on a domain and problem gave.
pub struct FdRun {
    pub exit: Option<i32>,
    /// Its standard output and error, one after the other.
    pub output: String,
    /// The `sas_plan` it wrote, if any.
    pub plan: Option<String>,
}

/// Runs the real Fast Downward (`--alias lama-first`) on the domain and problem, in a directory of
/// its own.
pub fn run_fast_downward(domain: &Path, problem: &Path) -> FdRun {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = Command::new("python3")
        .arg(fast_downward())
        .args(["--alias", "lama-first"])
        .arg(domain)
        .arg(problem)
        .current_dir(dir.path())
        .output()
        .expect("cannot run python3");
    FdRun {
        exit: out.status.code(),
        output: format!(
            "{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
        plan: std::fs::read_to_string(dir.path().join("sas_plan")).ok(),
    }
}

/// [`run_fast_downward`] on PDDL text.
pub fn run_fast_downward_on(domain: &str, problem: &str) -> FdRun {
    let dir = tempfile::tempdir().expect("temporary directory");
    let (d, p) = (
        dir.path().join("domain.pddl"),
        dir.path().join("problem.pddl"),
    );
    std::fs::write(&d, domain).expect("write domain.pddl");
    std::fs::write(&p, problem).expect("write problem.pddl");
    run_fast_downward(&d, &p)
}

/// `$var` when set, else what `scripts/SCRIPT` prints on installing `what` (a failed install
/// fails the test that needs it, with the script's error output).
fn installed(var: &str, script: &str, what: &str) -> PathBuf {
    if let Ok(p) = std::env::var(var) {
        return PathBuf::from(p);
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("bash")
        .arg(root.join("scripts").join(script))
        .output()
        .unwrap_or_else(|e| panic!("cannot run scripts/{script}: {e}"));
    assert!(
        out.status.success(),
        "installing {what} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The events of the session journal in `dir`, decoded.
pub fn journal_events(dir: &Path) -> Vec<pddl_forge::pipeline::Event> {
    pddl_forge::pipeline::journal::replay(dir)
        .expect("the journal replays")
        .events
        .into_iter()
        .map(|v| serde_json::from_value(v).expect("a journaled event"))
        .collect()
}

/// The clean gripper model with one more action over five balls and 17 more balls (3.2e6 ground
/// instances, under the memory bound's estimate): a grounding that takes long, so step 4 is still
/// running when a test cancels it.
pub fn heavy_gripper() -> String {
    let clean = include_str!("../fixtures/models/gripper.json");
    let mut m: serde_json::Value = serde_json::from_str(clean).expect("the fixture is JSON");
    if let Some(p) = m["predicates"].as_array_mut() {
        p.push("linked(a: BALL, b: BALL, c: BALL, d: BALL, e: BALL)".into());
    }
    if let Some(a) = m["actions"].as_array_mut() {
        a.push(serde_json::json!({
            "signature": "link(a: BALL, b: BALL, c: BALL, d: BALL, e: BALL)",
            "description": "five balls",
            "preconditions": [],
            "effects": ["linked(a, b, c, d, e)"]
        }));
    }
    if let Some(o) = m["problem"]["objects"].as_array_mut() {
        for i in 0..17 {
            o.push(format!("extra{i}: BALL").into());
        }
    }
    m.to_string()
}

/// The Python of the independent plan validator (PyPI `unified-planning`, run by
/// `scripts/cross_validate.py`): `$CROSS_VALIDATOR_PYTHON`, else installed once into
/// `target/xval-venv` by `scripts/install-cross-validator.sh`. A test that needs it fails, loudly,
/// if it cannot be installed: it is never skipped.
pub fn cross_validator_python() -> PathBuf {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON
        .get_or_init(|| {
            installed(
                "CROSS_VALIDATOR_PYTHON",
                "install-cross-validator.sh",
                "the cross validator (unified-planning)",
            )
        })
        .clone()
}

/// A file of the published LLM-written PDDL (`../shared/llm-outputs`, beside the benchmarks), e.g.
/// `llm_output("tyrel2024/golden/blocks.pddl")`; a required test input like the benchmarks.
pub fn llm_output(rel: &str) -> PathBuf {
    let p = benchmarks_dir().with_file_name("llm-outputs").join(rel);
    assert!(p.exists(), "LLM output file {} is missing", p.display());
    p
}

/// The model of a PDDL domain and problem, imported (the paths name them in any message).
pub fn import_pddl(domain: &Path, problem: &Path) -> pddl_forge::model::Model {
    use pddl_forge::pddl::{import, Source};
    let src = |p: &Path| Source::new(p.display().to_string(), read(p));
    import(&src(domain), Some(&src(problem))).unwrap().model
}

/// Solves `m` with the built-in planner (60 s at most) and validates the plan; returns (steps,
/// states expanded).
pub fn planned(m: &pddl_forge::model::Model) -> (usize, usize) {
    use pddl_forge::plan::{solve, validate, Limits, Outcome};
    let r = solve(m, &Limits::standard(std::time::Duration::from_secs(60)));
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("{:?}", r.outcome);
    };
    let v = validate(m, plan);
    assert!(v.valid, "{}", v.summary());
    (plan.steps.len(), r.expanded)
}
