//! The limits of one run as it goes: the wall clock, the cancel flag and the memory bound. Memory is
//! checked two ways: the process's resident memory (`/proc/self/statm`, read at most once a
//! millisecond) above what it held when the run started, which is the truth, and estimates of the
//! bytes a phase stores, which stop a run before the allocation that would overshoot.

use super::limits::Limits;
use super::outcome::StopReason;
use std::cell::Cell;
use std::sync::atomic::Ordering;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The resident memory is read at most this often (a read costs a few microseconds).
const RSS_EVERY: Duration = Duration::from_millis(1);

const MIB: usize = 1 << 20;

/// How often [`Guard::check`] aims to read the clock.
const CHECK_EVERY: Duration = Duration::from_micros(500);
/// The most calls between two clock reads of [`Guard::check`].
const MAX_STRIDE: u32 = 16;

/// The process's resident memory in bytes (`None` where `/proc/self/statm` cannot be read).
pub fn resident_bytes() -> Option<usize> {
    static PAGE: OnceLock<usize> = OnceLock::new();
    let page = *PAGE.get_or_init(|| {
        // SAFETY: sysconf has no preconditions; a negative answer means "unknown".
        let p = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
        usize::try_from(p).ok().filter(|&p| p > 0).unwrap_or(4096)
    });
    let text = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: usize = text.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages.saturating_mul(page))
}

/// Checks the limits cheaply; shared by grounding, search, validation and analysis.
pub(crate) struct Guard<'a> {
    limits: &'a Limits,
    started: Instant,
    ticks: u32,
    /// [`Guard::check`] reads the clock every `stride` calls: 1 at first, doubled (up to
    /// [`MAX_STRIDE`]) while calls come faster than [`CHECK_EVERY`], halved when they come slower,
    /// so a phase whose steps are slow is checked at every step.
    stride: u32,
    /// When [`Guard::check`] last read the clock.
    checked: Instant,
    /// The first limit a check found reached ([`Guard::stopped`]).
    stop: Cell<Option<StopReason>>,
    /// Resident bytes when the run started: memory held by anything else in the process (another
    /// job still unwinding, the TUI) is not charged to this run.
    rss_base: Option<usize>,
    /// When the resident memory was last read.
    rss_read: Cell<Option<Instant>>,
    /// Estimated bytes of structures an earlier phase built and a later one keeps (the grounding
    /// during the search), added to every estimate given to [`Guard::memory`].
    held: usize,
    /// The cancel flag of the run a [`Guard::narrowed`] guard is part of: it stops this one too.
    outer_cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl<'a> Guard<'a> {
    pub(crate) fn new(limits: &'a Limits, started: Instant) -> Guard<'a> {
        Guard {
            limits,
            started,
            ticks: 0,
            stride: 1,
            checked: Instant::now(),
            stop: Cell::new(None),
            rss_base: limits.max_memory_bytes.and_then(|_| resident_bytes()),
            rss_read: Cell::new(None),
            held: 0,
            outer_cancel: None,
        }
    }
    /// A guard under other `limits` (a shorter time limit, another cancel flag) for a part of the
    /// same run: its time counts from the run's start, its memory from what the process held when
    /// the run started plus what this run's earlier phases hold, as this guard's does, and this
    /// guard's cancel flag stops it too.
    pub(crate) fn narrowed<'b>(&self, limits: &'b Limits) -> Guard<'b> {
        Guard {
            limits,
            started: self.started,
            ticks: 0,
            stride: 1,
            checked: Instant::now(),
            stop: Cell::new(None),
            rss_base: self.rss_base,
            rss_read: Cell::new(None),
            held: self.held,
            outer_cancel: self.limits.cancel.clone().or(self.outer_cancel.clone()),
        }
    }
    /// When the time limit is reached (`None`: no limit).
    pub(crate) fn deadline(&self) -> Option<Instant> {
        self.limits.timeout.map(|t| self.started + t)
    }
    /// The cancel flag, if any.
    pub(crate) fn cancel_flag(&self) -> Option<std::sync::Arc<std::sync::atomic::AtomicBool>> {
        self.limits.cancel.clone()
    }
    /// The memory bound in bytes, if any.
    pub(crate) fn memory_limit(&self) -> Option<usize> {
        self.limits.max_memory_bytes
    }
    /// `Some(reason)` when a limit is reached. Reads the clock only every `stride` calls (at most
    /// [`MAX_STRIDE`]), the stride adapted so that reads come about every [`CHECK_EVERY`].
    pub(crate) fn check(&mut self) -> Option<StopReason> {
        self.ticks += 1;
        if self.ticks < self.stride {
            return None;
        }
        self.ticks = 0;
        let now = Instant::now();
        let since = now.duration_since(self.checked);
        self.checked = now;
        if since < CHECK_EVERY / 4 {
            self.stride = (self.stride * 2).min(MAX_STRIDE);
        } else if since > CHECK_EVERY {
            self.stride = (self.stride / 2).max(1);
        }
        self.check_now()
    }
    /// The first limit a check of this guard found reached, if any: what a phase that reports
    /// its stop as a message of its own (the compilation) returns instead.
    pub(crate) fn stopped(&self) -> Option<StopReason> {
        let s = self.stop.take();
        self.stop.set(s.clone());
        s
    }
    /// Cancel, time and resident memory (the latter at most once a millisecond).
    pub(crate) fn check_now(&self) -> Option<StopReason> {
        let s = self.check_limits();
        if let (Some(stop), None) = (&s, self.stopped()) {
            self.stop.set(Some(stop.clone()));
        }
        s
    }
    fn check_limits(&self) -> Option<StopReason> {
        for c in [&self.limits.cancel, &self.outer_cancel]
            .into_iter()
            .flatten()
        {
            if c.load(Ordering::Relaxed) {
                return Some(StopReason::Cancelled);
            }
        }
        if let Some(t) = self.limits.timeout {
            if self.started.elapsed() >= t {
                return Some(StopReason::TimeLimit(format!(
                    "time limit of {:.3} s reached",
                    t.as_secs_f64()
                )));
            }
        }
        let due = self
            .rss_read
            .get()
            .is_none_or(|at| at.elapsed() >= RSS_EVERY);
        if due {
            return self.check_resident();
        }
        None
    }
    /// Reads the resident memory now: `Some(memory limit)` when the process grew by more than the
    /// bound since the run started. Called by [`Guard::check_now`] and after a large allocation.
    pub(crate) fn check_resident(&self) -> Option<StopReason> {
        let (Some(limit), Some(base)) = (self.limits.max_memory_bytes, self.rss_base) else {
            return None;
        };
        self.rss_read.set(Some(Instant::now()));
        let now = resident_bytes()?;
        let grown = now.saturating_sub(base);
        (grown > limit).then(|| {
            StopReason::MemoryLimit(format!(
                "memory limit of {} reached: the process's resident memory grew by {} during the run",
                human(limit),
                human(grown)
            ))
        })
    }
    /// `Some(memory limit)` when the resident memory (read now), grown by `extra` bytes a step is
    /// about to allocate at once (a hash table or vector doubling), would exceed the bound: what
    /// keeps the peak under the bound, where reading after the allocation would be too late.
    pub(crate) fn room(&self, extra: usize) -> Option<StopReason> {
        let (Some(limit), Some(base)) = (self.limits.max_memory_bytes, self.rss_base) else {
            return None;
        };
        self.rss_read.set(Some(Instant::now()));
        let grown = resident_bytes()?.saturating_sub(base);
        let stop = (grown.saturating_add(extra) > limit).then(|| {
            StopReason::MemoryLimit(format!(
                "memory limit of {} reached: the process's resident memory grew by {} during the run, and the next step would allocate {} more at once",
                human(limit),
                human(grown),
                human(extra)
            ))
        });
        if let (Some(s), None) = (&stop, self.stopped()) {
            self.stop.set(Some(s.clone()));
        }
        stop
    }
    /// `Some(memory limit)` when `bytes` (an estimate of what the current phase stores) plus what
    /// earlier phases hold exceed the bound.
    pub(crate) fn memory(&self, bytes: usize) -> Option<StopReason> {
        let total = bytes.saturating_add(self.held);
        match self.limits.max_memory_bytes {
            Some(m) if total > m => Some(StopReason::MemoryLimit(format!(
                "memory limit of {} reached (about {} of states and actions stored)",
                human(m),
                human(total)
            ))),
            _ => None,
        }
    }
    /// Records that `bytes` (an estimate) stay allocated for the rest of the run.
    pub(crate) fn hold(&mut self, bytes: usize) {
        self.held = self.held.saturating_add(bytes);
    }
    /// The wall-clock limit, counted from the run's start (`None`: no limit).
    pub(crate) fn limit(&self) -> Option<Duration> {
        self.limits.timeout
    }
    /// The time left of the wall-clock limit (`None`: no limit).
    pub(crate) fn remaining(&self) -> Option<Duration> {
        self.limits
            .timeout
            .map(|t| t.saturating_sub(self.started.elapsed()))
    }
}

/// The bytes a vector of `len` entries of `size` bytes with room for `cap` allocates at once when
/// one more is pushed (0 while it has room): its doubled buffer.
pub(crate) fn vec_growth(len: usize, cap: usize, size: usize) -> usize {
    if len < cap {
        0
    } else {
        cap.max(4).saturating_mul(2).saturating_mul(size)
    }
}

/// As [`vec_growth`] for a hash table (its buckets: entry and control byte, at most 7/8 full).
pub(crate) fn table_growth(len: usize, cap: usize, size: usize) -> usize {
    if len < cap {
        0
    } else {
        (cap.max(4).saturating_mul(2).saturating_mul(size + 1) / 7).saturating_mul(8)
    }
}

/// Drops `x` on a thread of its own, then hands the freed memory back to the system: freeing the
/// tables of a run a limit stopped (millions of small allocations) takes the better part of a
/// second, which the run's caller should not wait for. Dropped here when no thread can start.
pub(crate) fn drop_later<T: Send + 'static>(x: T) {
    let _ = std::thread::Builder::new()
        .name("pddl-forge-free".into())
        .spawn(move || {
            drop(x);
            trim();
        });
}

/// Hands the memory the allocator holds free back to the system (glibc keeps a thread's freed
/// pages otherwise).
pub(crate) fn trim() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free memory to the system; it has no preconditions.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// A value that [`drop_later`] drops when it goes out of scope.
pub(crate) struct Later<T: Send + 'static>(Option<T>);

impl<T: Send + 'static> Later<T> {
    pub(crate) fn new(x: T) -> Later<T> {
        Later(Some(x))
    }
}

impl<T: Send + 'static> std::ops::Deref for Later<T> {
    type Target = T;
    fn deref(&self) -> &T {
        // Always `Some` until dropped.
        self.0.as_ref().unwrap_or_else(|| unreachable!())
    }
}

impl<T: Send + 'static> Drop for Later<T> {
    fn drop(&mut self) {
        if let Some(x) = self.0.take() {
            drop_later(x);
        }
    }
}

/// Bytes for a message: `2048 MiB`, `312.5 KiB`, `17 bytes`.
pub(crate) fn human(bytes: usize) -> String {
    if bytes >= MIB {
        format!("{} MiB", bytes / MIB)
    } else if bytes >= 1024 {
        format!("{:.1} KiB", bytes as f64 / 1024.0)
    } else {
        format!("{bytes} bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resident_memory_is_read() {
        let r = resident_bytes().expect("/proc/self/statm on Linux");
        assert!(r > 0);
    }

    #[test]
    fn resident_growth_above_the_bound_stops_the_run() {
        let limits = Limits {
            max_memory_bytes: Some(32 * MIB),
            ..Limits::default()
        };
        let guard = Guard::new(&limits, Instant::now());
        assert_eq!(guard.check_resident(), None, "nothing allocated yet");
        // 256 MiB, every page touched, so it is resident.
        let big = vec![1u8; 256 * MIB];
        let stop = guard.check_resident();
        assert_eq!(big.iter().map(|&b| b as usize).sum::<usize>(), 256 * MIB);
        match stop {
            Some(StopReason::MemoryLimit(m)) => {
                assert!(m.contains("32 MiB") && m.contains("resident"), "{m}")
            }
            other => panic!("expected a memory limit, got {other:?}"),
        }
    }

    #[test]
    fn memory_held_before_the_run_is_not_charged_to_it() {
        let now = resident_bytes().expect("/proc/self/statm on Linux");
        // A bound below what the process already holds: only growth counts.
        let limits = Limits {
            max_memory_bytes: Some(now / 2),
            ..Limits::default()
        };
        let guard = Guard::new(&limits, Instant::now());
        assert_eq!(guard.check_resident(), None);
    }

    #[test]
    fn held_bytes_count_in_later_estimates() {
        let limits = Limits {
            max_memory_bytes: Some(1000),
            ..Limits::default()
        };
        let mut guard = Guard::new(&limits, Instant::now());
        assert_eq!(guard.memory(600), None);
        guard.hold(600);
        assert!(matches!(
            guard.memory(600),
            Some(StopReason::MemoryLimit(_))
        ));
    }
}
