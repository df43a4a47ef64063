//! `LlmError`: every way a provider call can fail, with the provider's own message where it gave one.
//! No variant ever holds an API key: messages taken from replies are redacted before they land here.

use std::time::Duration;

use super::chat::Usage;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LlmError {
    /// The server answered with an error status. `message` is the provider's own explanation
    /// (from its JSON error body when it sent one).
    #[error("{provider} returned HTTP {status}: {message}{}", structured_output_hint(.status, .message))]
    Http {
        provider: &'static str,
        status: u16,
        message: String,
    },
    /// No connection could be made, or it broke before any reply byte arrived.
    #[error("cannot reach {provider} at {url}: {message}")]
    Connect {
        provider: &'static str,
        url: String,
        message: String,
    },
    /// Nothing arrived for the configured idle-read time (before the reply headers, or within the
    /// body; SSE keep-alive comments do not count as something).
    #[error("{provider} sent no data for {:.1} s (read timeout; raise it for slow local models)", .after.as_secs_f64())]
    Timeout {
        provider: &'static str,
        after: Duration,
    },
    /// The whole call (every attempt, the waits between them and the reply) outlasted the overall
    /// per-call deadline, however steadily bytes were arriving.
    #[error("{provider} did not finish within {:.1} s (call timeout; raise it for slow models)", .after.as_secs_f64())]
    CallTimeout {
        provider: &'static str,
        after: Duration,
    },
    /// The reply stream broke off or ended before the provider said it was complete.
    /// `partial` holds the text received until then.
    #[error("{provider} stream broke off after {} bytes of text: {message}", .partial.len())]
    Stream {
        provider: &'static str,
        message: String,
        partial: String,
    },
    /// The provider reported an error inside a successful (200) reply, e.g. an `error` stream event.
    #[error("{provider} reported an error: {message}")]
    Provider {
        provider: &'static str,
        message: String,
    },
    /// The reply was not in the provider's wire format (garbage JSON, missing fields).
    #[error("{provider} sent a malformed reply: {message}")]
    BadResponse {
        provider: &'static str,
        message: String,
    },
    /// The reply exceeded the configured size cap and was cut off; `partial` is the text kept.
    #[error("{provider} reply exceeded the {limit}-byte cap and was cut off")]
    TooLarge {
        provider: &'static str,
        limit: usize,
        partial: String,
        /// Token counts as far as the provider reported them before the cut (a count it had not
        /// sent yet is 0, as in [`Usage`]).
        usage: Usage,
        /// Attempts made, the oversized one included (set by the retry loop).
        attempts: u32,
    },
    /// The caller cancelled the call.
    #[error("cancelled")]
    Cancelled,
    /// The provider settings cannot be used (bad URL, missing key, unknown provider name, ...).
    #[error("LLM configuration: {0}")]
    Config(String),
}

/// What to do when a server refuses the JSON schema pddl-forge asks its reply to follow (servers
/// that do not know `response_format` answer 400 or 422 naming it): the flag that stops asking.
fn structured_output_hint(status: &u16, message: &str) -> &'static str {
    let m = message.to_ascii_lowercase();
    let about_schema = ["response_format", "json_schema", "structured output"]
        .iter()
        .any(|k| m.contains(k));
    if matches!(status, 400 | 422) && about_schema {
        " (the server does not take a JSON schema for its reply: run again with --no-structured-output)"
    } else {
        ""
    }
}

impl LlmError {
    /// Whether another attempt could succeed (the retry loop also refuses once text was delivered).
    pub fn is_retryable(&self) -> bool {
        match self {
            LlmError::Http { status, .. } => super::retry::is_retryable_status(*status),
            LlmError::Connect { .. } | LlmError::Timeout { .. } | LlmError::Stream { .. } => true,
            LlmError::Provider { .. }
            | LlmError::CallTimeout { .. }
            | LlmError::BadResponse { .. }
            | LlmError::TooLarge { .. }
            | LlmError::Cancelled
            | LlmError::Config(_) => false,
        }
    }

    /// The error as the retry loop returns it after `n` attempts: an oversized reply is recorded as
    /// output, so it carries the count (other failures do not).
    pub(crate) fn after_attempts(self, n: u32) -> Self {
        match self {
            LlmError::TooLarge {
                provider,
                limit,
                partial,
                usage,
                ..
            } => LlmError::TooLarge {
                provider,
                limit,
                partial,
                usage,
                attempts: n,
            },
            other => other,
        }
    }

    /// The provider refused the credentials (HTTP 401 or 403): no retry or resume helps until the
    /// API key is fixed.
    pub fn is_auth(&self) -> bool {
        matches!(
            self,
            LlmError::Http {
                status: 401 | 403,
                ..
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_response_format_names_the_flag_that_stops_asking() {
        let e = |status, message: &str| {
            LlmError::Http {
                provider: "openai",
                status,
                message: message.into(),
            }
            .to_string()
        };
        let refused = e(
            400,
            "Unrecognized request argument supplied: response_format",
        );
        assert!(
            refused.ends_with("run again with --no-structured-output)"),
            "{refused}"
        );
        assert!(e(422, "json_schema is not supported").contains("--no-structured-output"));
        assert!(!e(400, "max_tokens is too large").contains("--no-structured-output"));
        assert!(!e(500, "response_format crashed us").contains("--no-structured-output"));
    }
}
