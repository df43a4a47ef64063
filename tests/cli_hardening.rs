//! The command line under hostile input: numbers at the flags (one duration rule, exit 2 naming the
//! flag, never a panic), terminal escape sequences in untrusted text (never written raw), flags that
//! conflict, and one verdict for one input.
#![allow(clippy::unwrap_used)]

mod util;

use std::path::Path;
use std::process::{Command, Output};

fn forge(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .env("FAST_DOWNWARD", util::fast_downward())
        .env("PDDL_FORGE_PROVIDER", "demo")
        .env_remove("OPENAI_API_KEY")
        .env_remove("ANTHROPIC_API_KEY")
        .output()
        .unwrap()
}
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn every_seconds_flag_refuses_bad_numbers_with_exit_2_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let out = s(&dir.path().join("run"));
    let (d, p) = (
        s(&util::bench("gripper/domain.pddl")),
        s(&util::bench("gripper/p01.pddl")),
    );
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["plan", &d, &p, "--timeout"], "--timeout"),
        (vec!["analyze", &d, &p, "--timeout"], "--timeout"),
        (
            vec![
                "run",
                "--scenario",
                "gripper",
                "--out",
                &out,
                "--plan-timeout",
            ],
            "--plan-timeout",
        ),
        (
            vec![
                "run",
                "--scenario",
                "gripper",
                "--out",
                &out,
                "--read-timeout",
            ],
            "--read-timeout",
        ),
        (
            vec![
                "run",
                "--scenario",
                "gripper",
                "--out",
                &out,
                "--connect-timeout",
            ],
            "--connect-timeout",
        ),
        (
            vec!["bench", "--out", &out, "--plan-timeout"],
            "--plan-timeout",
        ),
    ];
    for (args, flag) in &cases {
        for bad in ["1e20", "inf", "nan", "0", "-1", "86401", "soon"] {
            let mut a = args.clone();
            a.push(bad);
            let o = forge(&a);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
            assert!(err.contains(flag), "{a:?} does not name {flag}: {err}");
            assert!(err.contains("seconds"), "{a:?}: {err}");
            assert!(!err.contains("panicked"), "{a:?}: {err}");
        }
    }
    assert!(
        !dir.path().join("run").exists(),
        "a refused flag started a run"
    );
}

#[test]
fn a_valid_fractional_timeout_is_accepted() {
    let (d, p) = (
        s(&util::bench("gripper/domain.pddl")),
        s(&util::bench("gripper/p01.pddl")),
    );
    let o = forge(&["plan", &d, &p, "--timeout", "86400"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = forge(&["plan", &d, &p, "--timeout", "2.5"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
