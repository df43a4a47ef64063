//! Telling the caller that a call waits to be tried again (a rate limit, a server error), while it
//! waits: the one who started the call installs an observer around it, and the retry loop reports
//! each wait to it. Without an observer a wait is silent, as before.

use super::error::LlmError;
use super::retry::describe_wait;
use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

/// A wait before another attempt.
#[derive(Clone, Debug, PartialEq)]
pub struct Retrying {
    pub provider: &'static str,
    /// The attempt about to be made after the wait (2 for the first retry), of `attempts`.
    pub next_attempt: u32,
    pub attempts: u32,
    pub wait: Duration,
    /// The HTTP status that failed, when the failure was one.
    pub status: Option<u16>,
}

impl Retrying {
    pub(crate) fn after(
        error: &LlmError,
        provider: &'static str,
        next_attempt: u32,
        attempts: u32,
        wait: Duration,
    ) -> Retrying {
        let status = match error {
            LlmError::Http { status, .. } => Some(*status),
            _ => None,
        };
        Retrying {
            provider,
            next_attempt,
            attempts,
            wait,
            status,
        }
    }
}

impl std::fmt::Display for Retrying {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let why = match self.status {
            Some(429) => "rate limited".to_string(),
            Some(s) => format!("HTTP {s}"),
            None => "no reply".to_string(),
        };
        write!(
            f,
            "{}: {why}, retrying in {} (attempt {}/{})",
            self.provider,
            describe_wait(self.wait),
            self.next_attempt,
            self.attempts
        )
    }
}

/// Who hears of the waits of the calls made inside [`observe_retries`].
pub type RetryObserver = Arc<dyn Fn(&Retrying) + Send + Sync>;

tokio::task_local! {
    static OBSERVER: RetryObserver;
}

/// Runs `call` (a provider call, or what makes one) with `observer` hearing of each wait before
/// another attempt.
pub async fn observe_retries<F: Future>(observer: RetryObserver, call: F) -> F::Output {
    OBSERVER.scope(observer, call).await
}

/// Reports a wait to the observer of the current call, if there is one.
pub(crate) fn report(r: &Retrying) {
    let _ = OBSERVER.try_with(|o| o(r));
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn a_wait_says_why_how_long_and_which_attempt() {
        let r = Retrying {
            provider: "openai",
            next_attempt: 2,
            attempts: 4,
            wait: Duration::from_secs(20),
            status: Some(429),
        };
        assert_eq!(
            r.to_string(),
            "openai: rate limited, retrying in 20 s (attempt 2/4)"
        );
        let r = Retrying {
            status: Some(503),
            ..r
        };
        assert_eq!(
            r.to_string(),
            "openai: HTTP 503, retrying in 20 s (attempt 2/4)"
        );
    }

    #[tokio::test]
    async fn only_calls_inside_the_scope_are_observed() {
        let heard = Arc::new(Mutex::new(Vec::new()));
        let h = heard.clone();
        let observer: RetryObserver =
            Arc::new(move |r: &Retrying| h.lock().unwrap().push(r.to_string()));
        let r = Retrying {
            provider: "openai",
            next_attempt: 2,
            attempts: 2,
            wait: Duration::from_secs(1),
            status: None,
        };
        report(&r); // outside: nobody hears it
        observe_retries(observer, async { report(&r) }).await;
        assert_eq!(heard.lock().unwrap().len(), 1);
    }
}
