//! The command line under hostile input: numbers at the flags (one duration rule, exit 2 naming the
//! flag, never a panic), terminal escape sequences in untrusted text (never written raw), flags that
//! conflict, and one verdict for one input.
#![allow(clippy::unwrap_used)]

use crate::util;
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

/// The sequences an attacker reaches for: ESC, BEL, OSC 52 (writes the clipboard), OSC 0 (window title),
/// a screen clear, and the C1 CSI.
const HOSTILE: [(&str, &str); 6] = [
    ("esc", "\u{1b}"),
    ("bel", "\u{7}"),
    ("osc52", "\u{1b}]52;c;aGVsbG8=\u{7}"),
    ("osc0", "\u{1b}]0;title\u{7}"),
    ("clear", "\u{1b}[2J"),
    ("c1", "\u{9b}31m"),
];

/// No control character but newline and tab, raw, in what the process wrote.
fn assert_clean(what: &str, bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    if let Some(c) = text
        .chars()
        .find(|&c| c != '\n' && c != '\t' && pddl_forge::text::is_control(c))
    {
        panic!("{what}: raw {c:?} reached the terminal:\n{text:?}");
    }
}

fn fixture_model() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json"),
    )
    .unwrap()
}

#[test]
fn check_plan_and_analyze_never_print_a_control_sequence_raw() {
    let dir = tempfile::tempdir().unwrap();
    for (label, seq) in HOSTILE {
        let json_seq = serde_json::to_string(seq).unwrap();
        let json_seq = json_seq.trim_matches('"');
        // Hostile names inside the model (refused by the reader) and in the file's own name.
        let bad = fixture_model()
            .replacen("\"gripper\"", &format!("\"grip{json_seq}per\""), 1)
            .replacen("\"move(", &format!("\"mo{json_seq}ve("), 1);
        let bad_path = dir.path().join(format!("bad-{label}{seq}.json"));
        std::fs::write(&bad_path, &bad).unwrap();
        // A clean model under a hostile file name: plans, and the name is printed.
        let good_path = dir.path().join(format!("good-{label}{seq}.json"));
        std::fs::write(&good_path, fixture_model()).unwrap();
        let missing = dir.path().join(format!("missing-{label}{seq}.json"));
        let (bad, good, missing) = (s(&bad_path), s(&good_path), s(&missing));

        let o = forge(&["check", &bad]);
        assert_eq!(o.status.code(), Some(1), "{label}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("without control characters"), "{label}: {out}");
        assert!(out.contains("/domain"), "{label}: {out}");
        assert!(out.contains("/actions/0/signature"), "{label}: {out}");
        assert!(
            out.contains('\u{241b}') || out.contains('\u{fffd}') || out.contains('\u{2407}'),
            "{label}: the file name's control is not shown visibly: {out}"
        );
        for (what, args) in [
            ("check", vec!["check", bad.as_str()]),
            ("check json", vec!["check", &bad, "--format", "json"]),
            ("check missing", vec!["check", &missing]),
            ("plan", vec!["plan", &bad]),
            ("plan json", vec!["plan", &bad, "--format", "json"]),
            ("plan good", vec!["plan", &good]),
            ("plan missing", vec!["plan", &missing]),
            ("analyze", vec!["analyze", &bad]),
            ("analyze json", vec!["analyze", &bad, "--format", "json"]),
            ("analyze good", vec!["analyze", &good]),
            ("compile", vec!["compile", &bad, "--out", &s(dir.path())]),
            ("import", vec!["import", &bad]),
        ] {
            let o = forge(&args);
            assert_clean(&format!("{label} {what} stdout"), &o.stdout);
            assert_clean(&format!("{label} {what} stderr"), &o.stderr);
            assert!(
                !stderr(&o).contains("panicked"),
                "{label} {what}: {}",
                stderr(&o)
            );
        }
        // JSON output stays valid and keeps the value (C1 escaped as \u009b, not dropped).
        let o = forge(&["plan", &bad, "--format", "json"]);
        assert_eq!(o.status.code(), Some(2));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(v["message"].as_str().unwrap().contains(seq), "{label}: {v}");
    }
}

#[test]
fn pddl_names_with_control_characters_are_refused_with_their_location() {
    let dir = tempfile::tempdir().unwrap();
    let domain = util::read(&util::bench("gripper/domain.pddl"));
    for (label, seq) in HOSTILE {
        let p = dir.path().join(format!("{label}.pddl"));
        std::fs::write(&p, domain.replacen("(define", &format!("(define{seq}"), 1)).unwrap();
        let o = forge(&["import", &s(&p)]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{label}: {err}");
        assert!(
            err.contains("expected a name without control characters, found U+"),
            "{label}: {err}"
        );
        assert!(err.contains(&format!("{}:", p.display())), "{label}: {err}");
        assert_clean(label, &o.stderr);
    }
}

#[test]
fn the_cli_prints_only_through_the_sanitizing_macros() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("src/cli"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.push(root.join("src/main.rs"));
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for (n, line) in text.lines().enumerate() {
            let prints = [
                "println!(",
                "print!(",
                "eprintln!(",
                "eprint!(",
                "write_stdout(&",
            ]
            .iter()
            .any(|m| line.contains(m));
            // The macros' own bodies sanitize on the line after.
            let in_macro = line.trim_start().starts_with("$crate::cli::write_stdout(")
                || line.contains("write_stdout(&format!(\"{}\\n\", pddl_forge::text::");
            if prints && !in_macro && !line.contains("pddl_forge::text::") {
                panic!(
                    "{}:{}: prints without pddl_forge::text (use out!/err!/print_json): {line}",
                    f.display(),
                    n + 1
                );
            }
        }
    }
}

#[test]
fn bench_refuses_bad_arguments_before_the_first_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    for (args, says) in [
        (vec!["--runs", "0"], "--runs"),
        (vec!["--scenarios", ""], "--scenarios"),
        (vec!["--scenarios", "gripper,"], "empty name"),
        (
            vec!["--scenarios", "gripper,nope"],
            "unknown scenario 'nope'",
        ),
        (vec!["--scenarios", "gripper,gripper"], "named twice"),
    ] {
        let mut a = vec!["bench", "--out", out.to_str().unwrap()];
        a.extend(&args);
        let o = forge(&a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("run 1/"), "{args:?} started a run: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

#[test]
fn plan_and_analyze_refuse_an_inconsistent_pair_as_check_would() {
    let (d, p) = (
        s(&util::bench("gripper/domain.pddl")),
        s(&util::bench("logistics/p01.pddl")),
    );
    for cmd in ["plan", "analyze", "validate"] {
        let dir = tempfile::tempdir().unwrap();
        let plan = dir.path().join("plan.txt");
        std::fs::write(&plan, "(move rooma roomb)\n").unwrap();
        let mut args = vec![cmd, d.as_str(), p.as_str()];
        let plan = s(&plan);
        if cmd == "validate" {
            args.push(&plan);
        }
        let o = forge(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(err.contains("error[undefined-type]"), "{cmd}: {err}");
        // 19 in the model, and the problem naming another domain (a fault of the files).
        assert!(err.contains("error[domain-mismatch]"), "{cmd}: {err}");
        assert!(err.contains("20 consistency error(s)"), "{cmd}: {err}");
        assert!(
            err.contains("the problem is for domain `logistics`"),
            "{cmd}: {err}"
        );
        assert!(
            !err.contains("unsolvable") && !err.contains("unreachable"),
            "{cmd}: {err}"
        );
    }
    // The consistent pair still plans.
    let p = s(&util::bench("gripper/p01.pddl"));
    assert_eq!(forge(&["plan", &d, &p]).status.code(), Some(0));
}

#[test]
fn conflicting_or_empty_flags_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json");
    let m = s(&m);
    let out = s(&dir.path().join("x"));
    for args in [
        vec!["--open", &m, "--scenario", "gripper"],
        vec!["--open", &m, "--goal", "carry balls"],
        vec!["--scenario", "gripper", "--resume", &out],
        vec!["--goal", "carry balls", "--resume", &out],
        vec!["--open", &m, "--resume", &out],
        vec!["tui", "--scenario", "gripper", "--resume", &out],
        vec!["check", &m, "--out", &out],
        vec!["run", "--goal", "", "--out", &out],
        vec!["run", "--goal", "   ", "--out", &out],
        vec!["--goal", ""],
        vec!["run", "--out", &out],
    ] {
        let o = forge(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.starts_with("error:"),
            "{args:?}: not refused by the parser: {err}"
        );
    }
    assert!(!dir.path().join("x").exists());
}

#[test]
fn help_describes_every_flag_and_shows_plain_usage() {
    for cmd in [
        "bench", "compile", "import", "check", "plan", "analyze", "validate", "run",
    ] {
        let o = forge(&[cmd, "--help"]);
        assert_eq!(o.status.code(), Some(0), "{cmd}");
        let help = String::from_utf8_lossy(&o.stdout).into_owned();
        // Every flag and argument line is followed by a description (clap's long help puts it on
        // the next line, indented).
        let lines: Vec<&str> = help.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let is_item = (t.starts_with("--") || t.starts_with('<') || t.starts_with("-h"))
                && l.starts_with("  ");
            if is_item && !t.contains("  ") {
                let next = lines.get(i + 1).map_or("", |n| n.trim());
                assert!(!next.is_empty(), "{cmd}: `{t}` has no description:\n{help}");
            }
        }
        let usage = lines.iter().find(|l| l.starts_with("Usage:")).unwrap();
        assert!(!usage.contains("| MODEL.json>"), "{cmd}: {usage}");
    }
    let run = String::from_utf8_lossy(&forge(&["run", "--help"]).stdout).into_owned();
    assert!(
        run.contains("(--scenario NAME | --goal TEXT) --out DIR"),
        "{run}"
    );
    assert!(run.contains("run --resume DIR"), "{run}");
    let plan = String::from_utf8_lossy(&forge(&["plan", "--help"]).stdout).into_owned();
    assert!(
        plan.contains("lama-first"),
        "builtin's help is outdated: {plan}"
    );
}

#[test]
fn errors_name_the_path_once_and_say_what_to_do() {
    let dir = tempfile::tempdir().unwrap();
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json");
    let domain = util::bench("gripper/domain.pddl");
    let nope = dir.path().join("nope");
    let once = |args: &[&str], path: &str, says: &str| {
        let o = forge(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(
            err.matches(path).count(),
            1,
            "{args:?}: path not named once: {err}"
        );
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(
            err.matches("os error").count() <= 1,
            "{args:?}: said twice: {err}"
        );
        assert!(
            !err.contains("Answer with"),
            "{args:?}: LLM wording shown: {err}"
        );
    };
    let nope_s = s(&nope);
    once(&["check", &nope_s], &nope_s, "cannot read");
    once(
        &["run", "--resume", &nope_s],
        &nope_s,
        "--resume takes the directory",
    );
    once(
        &["run", "--resume", &s(dir.path())],
        &s(dir.path()),
        "no journal.jsonl",
    );
    once(
        &["import", &s(&model)],
        &s(&model),
        "this is a JSON model, not PDDL",
    );
    once(
        &["check", &s(&domain)],
        &s(&domain),
        "this is PDDL, not a JSON model",
    );
    let out = s(&dir.path().join("r"));
    once(
        &[
            "run",
            "--scenario",
            "gripper",
            "--out",
            &out,
            "--prompts",
            &nope_s,
        ],
        &nope_s,
        "--prompts",
    );
    once(&["--theme", "neon"], "neon", "dark, light, high-contrast");
    // FAST_DOWNWARD naming a directory: said so, not "Permission denied".
    let p = s(&util::bench("gripper/p01.pddl"));
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(["plan", &s(&domain), &p, "--planner", "fast-downward"])
        .env("FAST_DOWNWARD", dir.path())
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is a directory; it must name the driver script"),
        "{err}"
    );
    assert!(!err.contains("Permission denied"), "{err}");
}

#[test]
fn import_messages_have_one_prefix_and_a_form_before_define_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let o = forge(&[
        "import",
        &s(&util::bench("tyreworld/domain.pddl")),
        &s(&util::bench("tyreworld/p01.pddl")),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains(": warning: object `wrench`"), "{err}");
    assert!(
        !err.lines().any(|l| l.starts_with("warning: ")),
        "double prefix: {err}"
    );
    let p = dir.path().join("old.pddl");
    let domain = util::read(&util::bench("gripper/domain.pddl"));
    std::fs::write(&p, format!("(in-package \"PDDL\")\n{domain}")).unwrap();
    let o = forge(&["import", &s(&p)]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(&format!("{}:1:1: expected `(define ...)`", p.display())),
        "{err}"
    );
    assert!(err.contains("found `(in-package ...)`"), "{err}");
    assert!(err.contains("remove what comes before it"), "{err}");
}

#[test]
fn run_progress_speaks_plainly() {
    let dir = tempfile::tempdir().unwrap();
    let out = s(&dir.path().join("run"));
    let o = forge(&["run", "--scenario", "gripper", "--out", &out]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("model from the LLM"), "{err}");
    assert!(!err.contains("Llm"), "{err}");
    // A resume that asks for another provider names the recorded one plainly.
    let o = forge(&["run", "--resume", &out, "--provider", "openai"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("made with the demo provider (a scripted replay)"),
        "{err}"
    );
    assert!(!err.contains("(scripted replay (not"), "{err}");
}

/// A reader that goes away (`pddl-forge validate … | head`) ends the command quietly: no panic,
/// no backtrace, exit 0.
#[test]
fn a_closed_stdout_ends_the_command_quietly() {
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.json");
    std::fs::write(&model, fixture_model()).unwrap();
    let plan = forge(&["plan", &s(&model)]);
    assert!(plan.status.success(), "{}", stderr(&plan));
    let plan_file = dir.path().join("plan.txt");
    std::fs::write(&plan_file, &plan.stdout).unwrap();
    for args in [
        vec!["validate", &s(&model), &s(&plan_file), "--format", "json"][..].to_vec(),
        vec!["check", &s(&model)],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Close the read end before the command writes anything.
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
    }
}

/// A planner child process sees none of the provider's secrets: the API keys (and anything named
/// like a credential) in our environment are removed before Fast Downward starts, while what a
/// planner needs (PATH) is kept.
#[test]
fn the_planner_process_gets_no_provider_secrets() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let env_file = dir.path().join("env.txt");
    let driver = dir.path().join("fast-downward");
    std::fs::write(
        &driver,
        format!(
            "#!/bin/sh\nenv > '{}'\nprintf '(pick ball1 rooma left)\\n; cost = 1 (unit cost)\\n' > sas_plan\n",
            env_file.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&driver, std::fs::Permissions::from_mode(0o755)).unwrap();
    let (d, p) = (
        s(&util::bench("gripper/domain.pddl")),
        s(&util::bench("gripper/p01.pddl")),
    );
    let secrets = [
        ("OPENAI_API_KEY", "sk-openai-secret-1"),
        ("ANTHROPIC_API_KEY", "sk-ant-secret-2"),
        ("PDDL_FORGE_API_KEY", "sk-forge-secret-3"),
        ("MY_SERVICE_TOKEN", "tok-secret-4"),
    ];
    let out = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args([
            "plan",
            &d,
            &p,
            "--planner",
            "fast-downward",
            "--timeout",
            "30",
        ])
        .env("FAST_DOWNWARD", &driver)
        .envs(secrets)
        .output()
        .unwrap();
    let seen = std::fs::read_to_string(&env_file)
        .unwrap_or_else(|e| panic!("the fake driver did not run ({e}): {}", stderr(&out)));
    for (name, value) in secrets {
        assert!(
            !seen.contains(value),
            "{name} reached the planner process:\n{seen}"
        );
    }
    assert!(seen.lines().any(|l| l.starts_with("PATH=")), "{seen}");
}

/// Bidirectional and zero-width controls in LLM text (an action's description, the goal) reach
/// neither `domain.pddl`'s comments nor `report.md` raw: each is written as `\u{XXXX}`.
#[test]
fn files_a_person_reads_show_bidi_and_zero_width_controls_as_escapes() {
    const TRICKS: [char; 8] = [
        '\u{202e}', '\u{2066}', '\u{2069}', '\u{200e}', '\u{200f}', '\u{200b}', '\u{1b}', '\u{9b}',
    ];
    let tricky: String = TRICKS.iter().map(|c| format!("x{c}")).collect();
    let mut model: serde_json::Value = serde_json::from_str(&fixture_model()).unwrap();
    model["actions"][0]["description"] = serde_json::json!(format!("moves {tricky} safely"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    std::fs::write(&path, model.to_string()).unwrap();
    let out = dir.path().join("pddl");
    let o = forge(&["compile", &s(&path), "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let domain = std::fs::read_to_string(out.join("domain.pddl")).unwrap();
    assert_clean("domain.pddl", domain.as_bytes());
    assert!(
        domain.contains("; moves x\\u{202e}x\\u{2066}x\\u{2069}x\\u{200e}x\\u{200f}x\\u{200b}"),
        "{domain}"
    );

    let run = dir.path().join("run");
    let goal = format!("a robot carries {tricky} balls");
    let o = forge(&["run", "--goal", &goal, "--out", &s(&run)]);
    let report = std::fs::read_to_string(run.join("report.md"))
        .unwrap_or_else(|e| panic!("no report.md ({e}): {}", stderr(&o)));
    assert_clean("report.md", report.as_bytes());
    assert!(report.contains("x\\u{202e}x\\u{2066}"), "{report}");
}

/// The count flags and variables have bounds that mean something: `--max-iterations 0` (a run
/// that cannot correct anything), `--max-tokens 0` (no reply at all) and a retry count in the
/// billions are refused naming the flag or variable (exit 2), before anything runs.
#[test]
fn count_flags_and_variables_refuse_values_without_meaning() {
    let dir = tempfile::tempdir().unwrap();
    let out = s(&dir.path().join("run"));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["run", "--goal", "x", "--out", &out, "--max-iterations", "0"],
            "--max-iterations",
        ),
        (
            vec![
                "run",
                "--goal",
                "x",
                "--out",
                &out,
                "--max-iterations",
                "1001",
            ],
            "--max-iterations",
        ),
        (
            vec!["run", "--goal", "x", "--out", &out, "--max-tokens", "0"],
            "--max-tokens",
        ),
        (
            vec![
                "run",
                "--goal",
                "x",
                "--out",
                &out,
                "--max-retries",
                "4000000000",
            ],
            "--max-retries",
        ),
        (vec!["tui", "--max-iterations", "0"], "--max-iterations"),
    ];
    for (args, flag) in cases {
        let o = forge(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag), "{args:?}: {}", stderr(&o));
        assert!(!Path::new(&out).exists(), "{args:?} started a run");
    }
    for (var, value) in [
        ("PDDL_FORGE_MAX_TOKENS", "0"),
        ("PDDL_FORGE_MAX_RETRIES", "101"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
            .args([
                "run",
                "--goal",
                "x",
                "--out",
                &out,
                "--base-url",
                "http://127.0.0.1:9/v1",
            ])
            .env(var, value)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{var}={value}: {}", stderr(&o));
        let name = var.trim_start_matches("PDDL_FORGE_").to_ascii_lowercase();
        assert!(stderr(&o).contains(&name), "{var}: {}", stderr(&o));
    }
}

/// A file where an output directory must be is named, once: `File exists (os error 17)` named no
/// file (`compile --out FILE`) or said it twice (`run --out FILE`).
#[test]
fn a_file_in_the_way_of_an_output_directory_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("taken");
    std::fs::write(&file, "x").unwrap();
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json");
    let f = s(&file);
    let under = s(&file.join("sub"));
    for args in [
        vec!["compile", model.to_str().unwrap(), "--out", &f],
        vec!["compile", model.to_str().unwrap(), "--out", &under],
        vec!["run", "--goal", "x", "--out", &f],
        vec!["run", "--goal", "x", "--out", &under],
    ] {
        let o = forge(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(&format!("{f} is a file, not a directory")),
            "{args:?}: {err}"
        );
        assert!(!err.contains("os error 17"), "{args:?}: {err}");
    }
}
