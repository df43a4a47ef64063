//! The resource limits of one run (time, memory bound, cancel flag) as the front ends set them.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// Resource limits of one planner run. `None` everywhere = unlimited.
#[derive(Clone, Debug, Default)]
pub struct Limits {
    /// Wall-clock limit for the whole run (grounding and search; with [`super::step4`] also the plan's
    /// validation and the analysis).
    pub timeout: Option<Duration>,
    /// Bound on the memory a run may take: for the built-in planner, the analysis and the plan
    /// validation, the growth of the process's resident memory during the run (plus estimates that
    /// refuse early, e.g. an action schema with too many ground instances); for Fast Downward its
    /// `--overall-memory-limit`.
    pub max_memory_bytes: Option<usize>,
    /// Set to `true` from another thread to stop the run as soon as possible.
    pub cancel: Option<Arc<AtomicBool>>,
}

/// The memory bound every front end uses by default (see [`Limits::max_memory_bytes`]).
pub const DEFAULT_MEMORY_LIMIT: usize = 2 << 30;

impl Limits {
    pub fn with_timeout(timeout: Duration) -> Limits {
        Limits {
            timeout: Some(timeout),
            ..Limits::default()
        }
    }

    /// A time limit with the default memory bound: what the command line, the engine and the TUI use.
    pub fn standard(timeout: Duration) -> Limits {
        Limits {
            max_memory_bytes: Some(DEFAULT_MEMORY_LIMIT),
            ..Limits::with_timeout(timeout)
        }
    }

    /// The cancel flag is set.
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}
