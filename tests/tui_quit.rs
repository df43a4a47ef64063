//! Quitting never waits for a planner: the real binary in a real pseudo-terminal opens a task the
//! built-in planner cannot solve fast (sokoban p05), starts step 4 with `p`, and quits with `q` while
//! it plans. The process must be gone within seconds, not at the 60 s plan timeout. And `r` after an
//! LLM failure resumes the session in the same process.
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used)]

mod util;
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

const ENTER_ALT: &str = "\x1b[?1049h";
const LEAVE_ALT: &str = "\x1b[?1049l";

struct Tui {
    master: File,
    rx: Receiver<Vec<u8>>,
    seen: String,
    child: Child,
}

impl Tui {
    /// The TUI in a pseudo-terminal of its own (its controlling terminal), with `args`.
    fn spawn(home: &Path, args: &[&str]) -> Tui {
        let (mut master, mut slave) = (0, 0);
        let size = libc::winsize {
            ws_row: 30,
            ws_col: 100,
            ws_xpixel: 0,
            ws_ypixel: 0,
        };
        // SAFETY: valid out-pointers; a null name and termios are allowed.
        let r = unsafe {
            libc::openpty(
                &mut master,
                &mut slave,
                std::ptr::null_mut(),
                std::ptr::null(),
                &size,
            )
        };
        assert_eq!(r, 0, "openpty: {}", std::io::Error::last_os_error());
        // SAFETY: openpty returned two fresh descriptors that nothing else owns.
        let (master, slave) =
            unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_pddl-forge"));
        cmd.args(args)
            .stdin(Stdio::from(slave.try_clone().unwrap()))
            .stdout(Stdio::from(slave.try_clone().unwrap()))
            .stderr(Stdio::from(slave))
            .env_clear()
            .env("PATH", std::env::var("PATH").unwrap_or_default())
            .env("HOME", home)
            .env("XDG_CONFIG_HOME", home.join("config"))
            .env("XDG_DATA_HOME", home.join("data"))
            .env("XDG_STATE_HOME", home.join("state"))
            .env("TERM", "xterm-256color")
            .current_dir(home);
        // SAFETY: only async-signal-safe calls between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY, 0) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = cmd.spawn().unwrap();
        let master = File::from(master);
        let mut reader = master.try_clone().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = reader.read(&mut buf) {
                if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                    break;
                }
            }
        });
        Tui {
            master,
            rx,
            seen: String::new(),
            child,
        }
    }

    fn send(&mut self, bytes: &str) {
        self.master.write_all(bytes.as_bytes()).unwrap();
        self.master.flush().unwrap();
    }

    fn wait_for(&mut self, what: &str, from: usize) -> usize {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            if let Some(i) = self.seen[from.min(self.seen.len())..].find(what) {
                return from + i + what.len();
            }
            let left = deadline.saturating_duration_since(Instant::now());
            assert!(
                !left.is_zero(),
                "{what:?} not seen after offset {from}; the terminal showed:\n{}",
                self.seen[from.min(self.seen.len())..].escape_debug()
            );
            if let Ok(chunk) = self.rx.recv_timeout(left.min(Duration::from_millis(200))) {
                self.seen.push_str(&String::from_utf8_lossy(&chunk));
            }
        }
    }

    /// The process's CPU time so far (user + system), from /proc.
    fn cpu_time(&self) -> Duration {
        let stat = std::fs::read_to_string(format!("/proc/{}/stat", self.child.id())).unwrap();
        let fields: Vec<&str> = stat.rsplit_once(") ").unwrap().1.split(' ').collect();
        // After the name: state is field 3, utime 14 and stime 15 (1-based, of the whole line).
        let ticks: u64 = fields[11].parse::<u64>().unwrap() + fields[12].parse::<u64>().unwrap();
        // SAFETY: sysconf has no preconditions.
        let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as u64;
        Duration::from_millis(ticks * 1000 / hz)
    }
}

impl Drop for Tui {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn q_while_step_4_plans_exits_at_once() {
    // The benchmarks are a required input: a missing file fails the test, never skips it.
    let (domain, problem) = (
        util::bench("sokoban/domain.pddl"),
        util::bench("sokoban/p05.pddl"),
    );
    let home = tempfile::tempdir().unwrap();
    let mut t = Tui::spawn(
        home.path(),
        &[
            "--open",
            &domain.display().to_string(),
            &problem.display().to_string(),
            "--plan-timeout",
            "60",
        ],
    );
    let at = t.wait_for(ENTER_ALT, 0);
    let at = t.wait_for("plan and reachability", at);

    let before = t.cpu_time();
    t.send("p");
    std::thread::sleep(Duration::from_millis(1500));
    let planned = t.cpu_time().saturating_sub(before);
    assert!(
        planned >= Duration::from_millis(500),
        "the planner does not seem to run: {planned:?} of CPU in 1.5 s"
    );

    let quit = Instant::now();
    t.send("q");
    t.wait_for(LEAVE_ALT, at);
    let deadline = quit + Duration::from_secs(5);
    while t.child.try_wait().unwrap().is_none() {
        assert!(
            Instant::now() < deadline,
            "still running {:?} after q: quitting waits for the planner",
            quit.elapsed()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!("exited {:?} after q", quit.elapsed());
}

/// An LLM failure is on screen with `r`; `r` stops the engine and resumes its session (the lock is
/// free by then): the journal shows the failed call, `resumed`, and the same step asked again.
#[test]
fn r_after_an_llm_failure_resumes_the_session() {
    let home = tempfile::tempdir().unwrap();
    let sessions = home.path().join("s");
    let mut t = Tui::spawn(
        home.path(),
        &[
            "--sessions",
            &sessions.display().to_string(),
            "--base-url",
            "http://127.0.0.1:9/v1",
            "--model",
            "m",
            "--max-retries",
            "0",
            "--scenario",
            "gripper",
        ],
    );
    let at = t.wait_for(ENTER_ALT, 0);
    let at = t.wait_for("r retries", at);
    t.send("r");
    let journal = || -> String {
        std::fs::read_dir(&sessions)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|d| std::fs::read_to_string(d.path().join("journal.jsonl")).ok())
            .collect()
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while journal().matches("\"llm_failed\"").count() < 2 {
        assert!(
            Instant::now() < deadline,
            "no second attempt after r:\n{}",
            journal()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let j = journal();
    assert_eq!(j.matches("\"resumed\"").count(), 1, "{j}");
    assert!(
        !t.seen.contains("locked"),
        "the resume found the session locked"
    );
    t.send("q");
    t.wait_for(LEAVE_ALT, at);
}
