//! Ctrl-Z in the TUI as a user meets it: the real binary in a real pseudo-terminal under an
//! interactive bash (job control on). Ctrl-Z leaves the alternate screen and stops the process
//! (bash reports it stopped); `fg` brings it back into the alternate screen, redrawn; `q` quits.
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used)]

use crate::pty;
use pty::{Pty, ENTER_ALT, LEAVE_ALT};
use std::time::{Duration, Instant};

/// An interactive bash (job control on) in a pseudo-terminal.
fn bash(home: &std::path::Path) -> Pty {
    Pty::spawn(
        "bash",
        &["--norc", "--noprofile", "-i"],
        home,
        &[("PS1", "test$ ")],
    )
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
    let mut t = bash(home.path());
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
