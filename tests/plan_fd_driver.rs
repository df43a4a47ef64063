//! The Fast Downward runner against fake drivers (shell and Python scripts): a driver runs as the
//! file says; a driver that fails is reported with its error output, not as a limit; its output is
//! kept only at the end; nothing it starts survives the run, also a child that left its process
//! group with `setsid`, on a normal exit, a time limit and a cancel.
#![allow(clippy::unwrap_used)]

use pddl_forge::plan::fast_downward::run;
use pddl_forge::plan::{Limits, Outcome, Status};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Only so that a broken test cannot hang.
const GENEROUS: Duration = Duration::from_secs(60);

const PLAN: &str = "(pick ball1 rooma left)\n; cost = 1 (unit cost)\n";

struct Fake {
    dir: tempfile::TempDir,
    driver: PathBuf,
}

impl Fake {
    /// A driver file `name` with `text`, executable or not.
    fn new(name: &str, text: &str, executable: bool) -> Fake {
        let dir = tempfile::tempdir().unwrap();
        let driver = dir.path().join(name);
        std::fs::write(&driver, text).unwrap();
        let mode = if executable { 0o755 } else { 0o644 };
        std::fs::set_permissions(&driver, std::fs::Permissions::from_mode(mode)).unwrap();
        std::fs::write(dir.path().join("domain.pddl"), "(define (domain d))").unwrap();
        std::fs::write(dir.path().join("problem.pddl"), "(define (problem p))").unwrap();
        Fake { dir, driver }
    }
    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
    fn run(&self, limits: &Limits) -> pddl_forge::plan::PlanReport {
        run(
            &self.driver,
            &self.path("domain.pddl"),
            &self.path("problem.pddl"),
            limits,
        )
    }
}

fn limits() -> Limits {
    Limits::standard(GENEROUS)
}

/// Whether a process is alive (a zombie counts as gone).
fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| {
        let state = s
            .rfind(')')
            .and_then(|i| s[i + 1..].split_whitespace().next());
        !matches!(state, Some("Z" | "X") | None)
    })
}

/// The pid a fake driver wrote to `file` (waits for it, bounded).
fn read_pid(file: &Path) -> u32 {
    let t = Instant::now();
    loop {
        if let Some(pid) = std::fs::read_to_string(file)
            .ok()
            .and_then(|s| s.trim().parse().ok())
        {
            return pid;
        }
        assert!(t.elapsed() < GENEROUS, "no pid in {}", file.display());
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn an_executable_with_a_shebang_runs_as_the_file_says() {
    // Named .py but a shell script: running it through Python would be a syntax error.
    let fake = Fake::new(
        "fast-downward.py",
        &format!(
            "#!/bin/sh\nprintf '{}' > sas_plan\necho 'Expanded 7 state(s).'\n",
            PLAN.replace('\n', "\\n")
        ),
        true,
    );
    let r = fake.run(&limits());
    assert_eq!(r.outcome.status(), Status::Solved, "{:?}", r.outcome);
    assert_eq!(r.expanded, 7);
}

#[test]
fn a_non_executable_py_goes_through_python() {
    let fake = Fake::new(
        "fast-downward.py",
        &format!("open('sas_plan', 'w').write({PLAN:?})\n"),
        false,
    );
    let r = fake.run(&limits());
    assert_eq!(r.outcome.status(), Status::Solved, "{:?}", r.outcome);
}

#[test]
fn a_driver_that_cannot_start_is_reported_as_that() {
    let fake = Fake::new("fast-downward", "#!/bin/sh\nexit 0\n", false);
    let r = fake.run(&limits());
    assert!(
        matches!(&r.outcome, Outcome::Error(m) if m.contains("not executable")),
        "{:?}",
        r.outcome
    );
    let fake = Fake::new("fast-downward", "#!/no/such/python3\n", true);
    let r = fake.run(&limits());
    assert!(
        matches!(&r.outcome, Outcome::Error(m) if m.contains("cannot start") && m.contains("#!/no/such/python3")),
        "{:?}",
        r.outcome
    );
}

#[test]
fn exit_1_with_a_traceback_and_no_plan_is_a_driver_failure() {
    let fake = Fake::new(
        "fast-downward.py",
        "import sys\nprint('translating', flush=True)\nraise RuntimeError('driver broke here')\n",
        false,
    );
    let r = fake.run(&limits());
    let Outcome::Error(m) = &r.outcome else {
        panic!("expected an error, got {:?}", r.outcome)
    };
    assert!(m.contains("code 1"), "{m}");
    assert!(
        m.contains("Traceback") && m.contains("driver broke here"),
        "{m}"
    );
    assert!(m.contains("not the documented"), "{m}");
    assert!(r.log.contains("driver broke here"));
}

#[test]
fn exit_1_with_a_plan_is_a_plan() {
    let fake = Fake::new(
        "fast-downward.py",
        &format!("import sys\nopen('sas_plan', 'w').write({PLAN:?})\nsys.exit(1)\n"),
        false,
    );
    let r = fake.run(&limits());
    assert_eq!(r.outcome.status(), Status::Solved, "{:?}", r.outcome);
}

#[test]
fn the_driver_is_given_its_own_time_and_memory_limits() {
    let fake = Fake::new(
        "fd",
        "#!/bin/sh\necho \"$@\" > \"$0.args\"\nexit 12\n",
        true,
    );
    let r = fake.run(&Limits::standard(Duration::from_secs(30)));
    assert_eq!(r.outcome.status(), Status::Unsolvable, "{:?}", r.outcome);
    let args = std::fs::read_to_string(fake.path("fd.args")).unwrap();
    assert!(args.starts_with("--overall-time-limit "), "{args}");
    assert!(
        args.contains("--overall-memory-limit 2048M --alias lama-first"),
        "{args}"
    );
}

/// Peak resident memory of this process (VmHWM), bytes.
fn peak_rss() -> usize {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = s.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    line.split_whitespace()
        .nth(1)
        .unwrap()
        .parse::<usize>()
        .unwrap()
        * 1024
}

#[test]
fn huge_output_is_kept_only_at_its_end() {
    // 300 MB on stdout, then a last line; the plan file as usual.
    let fake = Fake::new(
        "fd",
        &format!(
            "#!/bin/sh\nhead -c 300000000 /dev/zero | tr '\\0' x\necho\necho 'the last line'\nprintf '{}' > sas_plan\n",
            PLAN.replace('\n', "\\n")
        ),
        true,
    );
    let before = peak_rss();
    let r = fake.run(&limits());
    assert_eq!(r.outcome.status(), Status::Solved, "{:?}", r.outcome);
    assert!(
        r.log.contains("the last line"),
        "{}",
        &r.log[r.log.len().saturating_sub(200)..]
    );
    assert!(r.log.len() < 2 << 20, "log of {} bytes", r.log.len());
    let grown = peak_rss().saturating_sub(before);
    assert!(grown < 100 << 20, "peak memory grew by {grown} bytes");
}

/// A driver that starts `setsid sleep 300 &` (leaving the process group), writes its pid to
/// `escaped.pid`, then does `then`.
fn escaping(then: &str) -> Fake {
    let fake = Fake::new("fd", "", true);
    let pid_file = fake.path("escaped.pid");
    let text = format!(
        "#!/bin/sh\nsetsid sleep 300 &\necho $! > '{}'\n{then}\n",
        pid_file.display()
    );
    std::fs::write(&fake.driver, text).unwrap();
    fake
}

#[test]
fn a_child_that_left_the_group_dies_when_the_driver_exits() {
    let fake = escaping(&format!(
        "printf '{}' > sas_plan\nexit 0",
        PLAN.replace('\n', "\\n")
    ));
    let r = fake.run(&limits());
    assert_eq!(r.outcome.status(), Status::Solved, "{:?}", r.outcome);
    let pid = read_pid(&fake.path("escaped.pid"));
    assert!(!alive(pid), "the setsid child {pid} survived the run");
}

#[test]
fn a_child_that_left_the_group_dies_at_the_time_limit() {
    let fake = escaping("sleep 300");
    let r = fake.run(&Limits::standard(Duration::from_millis(500)));
    assert_eq!(r.outcome.status(), Status::TimeLimit, "{:?}", r.outcome);
    let pid = read_pid(&fake.path("escaped.pid"));
    assert!(!alive(pid), "the setsid child {pid} survived the run");
}

#[test]
fn a_child_that_left_the_group_dies_on_cancel() {
    let fake = escaping("sleep 300");
    let cancel = Arc::new(AtomicBool::new(false));
    let limits = Limits {
        cancel: Some(cancel.clone()),
        ..limits()
    };
    let pid_file = fake.path("escaped.pid");
    let stopper = std::thread::spawn(move || {
        let pid = read_pid(&pid_file);
        cancel.store(true, Ordering::Relaxed);
        pid
    });
    let r = fake.run(&limits);
    let pid = stopper.join().unwrap();
    assert_eq!(r.outcome, Outcome::Cancelled);
    assert!(!alive(pid), "the setsid child {pid} survived the run");
}
