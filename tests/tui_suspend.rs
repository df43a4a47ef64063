//! Ctrl-Z in the TUI as a user meets it: the real binary in a real pseudo-terminal under an
//! interactive bash (job control on). Ctrl-Z leaves the alternate screen and stops the process
//! (bash reports it stopped); `fg` brings it back into the alternate screen, redrawn; `q` quits.
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used)]

use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

const ENTER_ALT: &str = "\x1b[?1049h";
const LEAVE_ALT: &str = "\x1b[?1049l";

/// The terminal as the test sees it: everything the pty printed so far, read by a thread.
struct Pty {
    master: File,
    rx: Receiver<Vec<u8>>,
    seen: String,
    child: Child,
}

impl Pty {
    fn bash(home: &std::path::Path) -> Pty {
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
        let mut cmd = Command::new("bash");
        cmd.args(["--norc", "--noprofile", "-i"])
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
            .env("PS1", "test$ ")
            .current_dir(home);
        // SAFETY: only async-signal-safe calls between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                // A session of its own with the pty as controlling terminal, so bash has job control.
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
        Pty {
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

    /// Waits until `what` appears after byte offset `from`; returns the offset just past it.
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
}

impl Drop for Pty {
    fn drop(&mut self) {
        // SAFETY: signalling our own child's process group (bash is its session and group leader).
        unsafe {
            libc::kill(-(self.child.id() as i32), libc::SIGKILL);
        }
        let _ = self.child.wait();
    }
}

/// The scheduler state (`R`, `S`, `T` stopped, ...) of bash's `pddl-forge` child, from /proc.
fn tui_state(bash: u32) -> Option<char> {
    let children = std::fs::read_to_string(format!("/proc/{bash}/task/{bash}/children")).ok()?;
    children.split_whitespace().find_map(|pid| {
        let comm = std::fs::read_to_string(format!("/proc/{pid}/comm")).ok()?;
        if comm.trim() != "pddl-forge" {
            return None;
        }
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
        // The state follows the parenthesised command name.
        stat.rsplit_once(") ")?.1.chars().next()
    })
}

#[test]
fn ctrl_z_suspends_to_the_shell_and_fg_redraws() {
    let home = tempfile::tempdir().unwrap();
    let mut t = Pty::bash(home.path());
    let at = t.wait_for("test$ ", 0);
    t.send(&format!("{}\n", env!("CARGO_BIN_EXE_pddl-forge")));
    let at = t.wait_for(ENTER_ALT, at);
    let at = t.wait_for("Choose a scenario", at);

    t.send("\x1a"); // Ctrl-Z, as the terminal sends it in raw mode
    let left = t.wait_for(LEAVE_ALT, at);
    let at = t.wait_for("Stopped", left);
    let at = t.wait_for("test$ ", at);
    assert_eq!(
        tui_state(t.child.id()),
        Some('T'),
        "the TUI process is stopped"
    );

    t.send("fg\n");
    let back = t.wait_for(ENTER_ALT, at);
    let at = t.wait_for("Choose a scenario", back);
    assert_ne!(tui_state(t.child.id()), Some('T'), "running again after fg");

    t.send("q");
    let at = t.wait_for(LEAVE_ALT, at);
    t.wait_for("test$ ", at);
    t.send("exit\n");
    let deadline = Instant::now() + Duration::from_secs(30);
    while t.child.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "bash did not exit");
        std::thread::sleep(Duration::from_millis(50));
    }
}
