//! One time budget shared by the parts of a behaviour check (a suite's cases, a run's suite and
//! comparisons): each part gets what is left of it, so `--timeout` bounds the whole, not each part.
//! A part that gets no time is `unknown` (a limit is never a finding).

use crate::plan::Limits;
use std::time::{Duration, Instant};

/// The time left of one limit, from when the budget was made.
#[derive(Clone, Debug)]
pub struct Budget {
    started: Instant,
    base: Limits,
}

impl Budget {
    /// A budget of `base`'s timeout (none: unbounded), starting now; every part gets `base`'s
    /// memory bound and cancel flag.
    pub fn new(base: &Limits) -> Budget {
        Budget {
            started: Instant::now(),
            base: base.clone(),
        }
    }

    /// The time left (`None`: unbounded).
    pub fn left(&self) -> Option<Duration> {
        self.base
            .timeout
            .map(|t| t.saturating_sub(self.started.elapsed()))
    }

    /// Nothing is left of the time, or the work was cancelled.
    pub fn spent(&self) -> bool {
        self.left().is_some_and(|t| t.is_zero()) || self.base.cancelled()
    }

    /// The limits of the next part: what is left of the time (zero once spent).
    pub fn limits(&self) -> Limits {
        Limits {
            timeout: self.left(),
            ..self.base.clone()
        }
    }

    /// Why a part did not run: the budget was spent (or cancelled) before it.
    pub fn spent_message(&self, what: &str) -> String {
        if self.base.cancelled() {
            return format!("cancelled before {what} ran");
        }
        match self.base.timeout {
            Some(t) => format!(
                "the time budget of {} s was spent before {what} ran",
                t.as_secs_f64()
            ),
            None => format!("{what} did not run"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_budget_shrinks_as_time_passes_and_is_spent_at_zero() {
        let b = Budget::new(&Limits::standard(Duration::from_millis(30)));
        assert!(!b.spent());
        assert!(b.limits().timeout.unwrap() <= Duration::from_millis(30));
        std::thread::sleep(Duration::from_millis(40));
        assert!(b.spent());
        assert_eq!(b.limits().timeout, Some(Duration::ZERO));
        assert_eq!(
            b.spent_message("this case"),
            "the time budget of 0.03 s was spent before this case ran"
        );
        let unbounded = Budget::new(&Limits::default());
        assert!(!unbounded.spent());
        assert_eq!(unbounded.limits().timeout, None);
    }
}
