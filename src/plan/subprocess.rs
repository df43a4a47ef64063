//! Running a planner process so that nothing it starts outlives the run: the child gets its own
//! process group, a marker in its environment that every descendant inherits (so one that leaves
//! the group with `setsid` is still found through `/proc`), and `PR_SET_PDEATHSIG` (it dies with
//! us). A guard kills the group and every marked process on every exit path (normal exit, limit,
//! cancel, error, panic). Its stdout and stderr are drained by threads that keep only the tail.
//! The child's environment holds no secret: the provider's API keys and anything named like a
//! credential are removed before it starts ([`is_secret_var`]).

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

/// The environment variable that marks a run's processes.
pub(crate) const MARKER: &str = "PDDL_FORGE_PLANNER_RUN";

/// Bytes of each output stream kept (the end of it).
pub(crate) const TAIL_BYTES: usize = 256 * 1024;

/// How long to wait for the output threads after every marked process is gone: a process that
/// cleared its environment and still holds the pipe must not hang the run.
const DRAIN_WAIT: Duration = Duration::from_secs(2);

/// The last [`TAIL_BYTES`] of a stream and how much was dropped before them.
#[derive(Default)]
struct Tail {
    buf: Vec<u8>,
    total: u64,
}

impl Tail {
    fn push(&mut self, bytes: &[u8]) {
        self.total += bytes.len() as u64;
        self.buf.extend_from_slice(bytes);
        if self.buf.len() > 2 * TAIL_BYTES {
            let cut = self.buf.len() - TAIL_BYTES;
            self.buf.drain(..cut);
        }
    }
    fn text(&self) -> String {
        let start = self.buf.len().saturating_sub(TAIL_BYTES);
        let kept = &self.buf[start..];
        let dropped = self.total - kept.len() as u64;
        if dropped == 0 {
            return String::from_utf8_lossy(kept).into_owned();
        }
        // Start at a line boundary; say what was left out.
        let from = kept.iter().position(|&b| b == b'\n').map_or(0, |i| i + 1);
        format!(
            "[{} earlier bytes of output not kept]\n{}",
            dropped + from as u64,
            String::from_utf8_lossy(&kept[from..])
        )
    }
}

type Stream = Box<dyn Read + Send>;

/// A started process: killed, with everything it started, when dropped.
pub(crate) struct Running {
    child: Child,
    token: String,
    out: Arc<Mutex<Tail>>,
    err: Arc<Mutex<Tail>>,
    drained: mpsc::Receiver<()>,
    reaped: bool,
}

/// True for an environment variable a planner must not see: our own settings (`PDDL_FORGE_*`, which
/// include `PDDL_FORGE_API_KEY`), the providers' (`OPENAI_*`, `ANTHROPIC_*`) and any name that says
/// it holds a credential (`KEY`, `TOKEN`, `SECRET`, `PASSWORD`, `CREDENTIAL`, `AUTH`, in any case).
/// A planner needs none of them; dropping a harmless one costs nothing, leaking a key costs a key.
pub(crate) fn is_secret_var(name: &str) -> bool {
    let upper = name.to_ascii_uppercase();
    if upper == MARKER {
        return false;
    }
    ["PDDL_FORGE_", "OPENAI_", "ANTHROPIC_"]
        .iter()
        .any(|p| upper.starts_with(p))
        || [
            "KEY",
            "TOKEN",
            "SECRET",
            "PASSWORD",
            "PASSWD",
            "CREDENTIAL",
            "AUTH",
        ]
        .iter()
        .any(|w| upper.contains(w))
}

/// Removes from `cmd`'s environment every variable of ours that [`is_secret_var`] names.
fn drop_secrets(cmd: &mut Command) {
    for (name, _) in std::env::vars_os() {
        if is_secret_var(&name.to_string_lossy()) {
            cmd.env_remove(&name);
        }
    }
}

/// Starts `cmd` in its own process group, marked, with null stdin and piped, drained output, and
/// without the secrets of our environment.
pub(crate) fn spawn(mut cmd: Command) -> std::io::Result<Running> {
    drop_secrets(&mut cmd);
    static RUNS: AtomicU64 = AtomicU64::new(0);
    let token = format!(
        "{}-{}",
        std::process::id(),
        RUNS.fetch_add(1, Ordering::Relaxed)
    );
    // SAFETY: getpid/getppid/prctl/_exit are async-signal-safe system calls, as `pre_exec` needs.
    let parent = unsafe { libc::getpid() };
    unsafe {
        cmd.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL, 0, 0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            // The parent died between fork and prctl: do not run orphaned.
            if libc::getppid() != parent {
                libc::_exit(1);
            }
            Ok(())
        });
    }
    cmd.env(MARKER, &token)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0);
    let mut child = cmd.spawn()?;
    let out = Arc::new(Mutex::new(Tail::default()));
    let err = Arc::new(Mutex::new(Tail::default()));
    let (tx, drained) = mpsc::channel();
    let streams: [(Option<Stream>, &Arc<Mutex<Tail>>); 2] = [
        (
            child
                .stdout
                .take()
                .map(|s| Box::new(s) as Box<dyn Read + Send>),
            &out,
        ),
        (
            child
                .stderr
                .take()
                .map(|s| Box::new(s) as Box<dyn Read + Send>),
            &err,
        ),
    ];
    for (stream, tail) in streams {
        let tail = Arc::clone(tail);
        let tx = tx.clone();
        std::thread::spawn(move || {
            if let Some(mut s) = stream {
                let mut buf = vec![0u8; 64 * 1024];
                while let Ok(n) = s.read(&mut buf) {
                    if n == 0 {
                        break;
                    }
                    if let Ok(mut t) = tail.lock() {
                        t.push(&buf[..n]);
                    }
                }
            }
            let _ = tx.send(());
        });
    }
    Ok(Running {
        child,
        token,
        out,
        err,
        drained,
        reaped: false,
    })
}

impl Running {
    /// The exit status if the process has ended. The rest of its group is killed before it is
    /// reaped, while its pid (the group's id) cannot yet be reused.
    pub(crate) fn try_wait(&mut self) -> std::io::Result<Option<ExitStatus>> {
        if self.reaped {
            return self.child.try_wait();
        }
        // SAFETY: a zeroed siginfo_t is a valid out-parameter; WNOWAIT leaves the child waitable.
        let mut info: libc::siginfo_t = unsafe { std::mem::zeroed() };
        let r = unsafe {
            libc::waitid(
                libc::P_PID,
                self.child.id() as libc::id_t,
                &mut info,
                libc::WEXITED | libc::WNOHANG | libc::WNOWAIT,
            )
        };
        if r != 0 {
            return Err(std::io::Error::last_os_error());
        }
        // SAFETY: filled by waitid; 0 when the child has not exited.
        if unsafe { info.si_pid() } == 0 {
            return Ok(None);
        }
        self.kill_group();
        let status = self.child.wait()?;
        self.reaped = true;
        Ok(Some(status))
    }
    fn kill_group(&self) {
        // SAFETY: kill has no memory-safety preconditions; a negative pid names the group.
        unsafe {
            libc::kill(-(self.child.id() as libc::pid_t), libc::SIGKILL);
        }
    }
    /// Kills everything the run started, waits for the output to drain (bounded) and returns the
    /// tails of stdout and stderr.
    pub(crate) fn finish(mut self) -> (String, String) {
        self.kill_all();
        for _ in 0..2 {
            if self.drained.recv_timeout(DRAIN_WAIT).is_err() {
                break;
            }
        }
        let text = |t: &Arc<Mutex<Tail>>| t.lock().map(|t| t.text()).unwrap_or_default();
        (text(&self.out), text(&self.err))
    }
    fn kill_all(&mut self) {
        if !self.reaped {
            self.kill_group();
            let _ = self.child.kill();
            let _ = self.child.wait();
            self.reaped = true;
        }
        kill_marked(&self.token);
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.kill_all();
    }
}

/// Kills every live process whose environment carries `MARKER=token` (until none is left: one may
/// fork while the scan runs). Returns how many were killed.
pub(crate) fn kill_marked(token: &str) -> usize {
    let needle = format!("{MARKER}={token}");
    let mut killed = 0;
    for _ in 0..20 {
        let found = marked(&needle);
        if found.is_empty() {
            break;
        }
        for pid in found {
            // SAFETY: as above.
            if unsafe { libc::kill(pid, libc::SIGKILL) } == 0 {
                killed += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    killed
}

/// Live (not zombie) processes whose environment holds `needle` as one entry.
fn marked(needle: &str) -> Vec<libc::pid_t> {
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let me = std::process::id() as libc::pid_t;
    let mut out = Vec::new();
    for e in dir.flatten() {
        let Some(pid) = e
            .file_name()
            .to_str()
            .and_then(|n| n.parse::<libc::pid_t>().ok())
        else {
            continue;
        };
        if pid == me {
            continue;
        }
        let Ok(env) = std::fs::read(e.path().join("environ")) else {
            continue;
        };
        if env.split(|&b| b == 0).any(|v| v == needle.as_bytes()) && !is_zombie(pid) {
            out.push(pid);
        }
    }
    out
}

fn is_zombie(pid: libc::pid_t) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| {
        s.rfind(')')
            .and_then(|i| s[i + 1..].split_whitespace().next())
            .is_some_and(|state| state == "Z" || state == "X")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tail_keeps_the_end_from_a_line_start() {
        let mut t = Tail::default();
        for i in 0..200_000 {
            t.push(format!("line {i}\n").as_bytes());
        }
        assert!(t.buf.len() <= 2 * TAIL_BYTES);
        let text = t.text();
        assert!(text.len() <= TAIL_BYTES + 64, "{}", text.len());
        assert!(text.starts_with('['), "{}", &text[..40]);
        assert!(text.ends_with("line 199999\n"));
        let second = text.lines().nth(1).unwrap_or("");
        assert!(second.starts_with("line "), "{second}");
        let mut small = Tail::default();
        small.push(b"all of it");
        assert_eq!(small.text(), "all of it");
    }
}
