//! The gripper the behaviour tests share: the clean model, a copy that checks clean and plans but
//! drops a ball nobody carries, the suite that catches it, and a model written as PDDL files to
//! serve as a reference.

use std::path::{Path, PathBuf};

/// The clean gripper model (tests/fixtures/models/gripper.json).
pub const GRIPPER: &str = include_str!("../fixtures/models/gripper.json");

/// Consistent, solvable, and wrong: `drop` no longer needs the ball to be carried.
pub fn drops_anything() -> String {
    let faulty = GRIPPER.replace(
        "\"preconditions\": [\"carry(ball, gripper)\", \"at_robby(room)\"]",
        "\"preconditions\": [\"at_robby(room)\"]",
    );
    assert_ne!(faulty, GRIPPER);
    faulty
}

/// The two cases every gripper suite starts with: the balls can be delivered, and a ball nobody
/// carries is not dropped (`drop-first.plan`, step 1 must fail).
pub const GRIPPER_CASES: &str = r#"
    {"label": "the balls can be delivered", "expect": "solvable"},
    {"label": "a ball nobody carries is not dropped", "expect": "invalid",
     "plan": "drop-first.plan", "failsAt": 1}"#;

/// Writes `gripper.ptest.json` in `dir` with [`GRIPPER_CASES`] and then `more` (further cases,
/// each starting with a comma), its `drop-first.plan`, and each of `plans` as (file name, text);
/// returns the manifest's path.
pub fn write_gripper_suite(dir: &Path, more: &str, plans: &[(&str, &str)]) -> PathBuf {
    std::fs::write(dir.join("drop-first.plan"), "(drop ball1 rooma left)\n").unwrap();
    for (name, text) in plans {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let path = dir.join("gripper.ptest.json");
    std::fs::write(&path, format!("{{\"cases\": [{GRIPPER_CASES}{more}\n]}}")).unwrap();
    path
}

/// The model `json` written as `{stem}domain.pddl` and `{stem}problem.pddl` in `dir` (a reference
/// for `compare`, or a candidate given as PDDL); returns both paths.
pub fn write_pddl(dir: &Path, stem: &str, json: &str) -> (PathBuf, PathBuf) {
    let m = pddl_forge::model::read_model(json).model.unwrap();
    let (d, p) = (
        dir.join(format!("{stem}domain.pddl")),
        dir.join(format!("{stem}problem.pddl")),
    );
    std::fs::write(&d, pddl_forge::pddl::compile_domain(&m)).unwrap();
    std::fs::write(&p, pddl_forge::pddl::compile_problem(&m)).unwrap();
    (d, p)
}
