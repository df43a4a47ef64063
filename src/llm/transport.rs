//! The HTTP side shared by all providers: one POST with retries and backoff, idle-read timeouts
//! (SSE keep-alive comments do not reset them), an overall per-call deadline, the reply size cap,
//! cancellation, and reading either a whole JSON body or an SSE stream.
//! Each wire protocol plugs in through [`Dialect`] (body parsing, stream events, error bodies).

use std::time::{Duration, Instant, SystemTime};

use reqwest::header::{HeaderMap, HeaderValue};
use serde_json::Value;
use tokio_util::sync::CancellationToken;

use super::chat::{ChatRequest, ChatResponse, FinishReason, Usage};
use super::config::ProviderSettings;
use super::error::LlmError;
use super::retry;
use super::secret::Secret;
use super::sse::{SseDecoder, SseEvent};

/// An error body is read only this far: enough for any provider's message.
const ERROR_BODY_CAP: usize = 64 * 1024;
/// Room for the JSON envelope around the text in a non-streamed body or an SSE line.
const ENVELOPE: usize = 64 * 1024;

/// A whole reply, parsed from a non-streamed body.
#[derive(Debug, Default)]
pub(crate) struct Reply {
    pub text: String,
    pub usage: Usage,
    pub finish_reason: Option<FinishReason>,
    pub model: Option<String>,
}

/// What a stream has said so far besides text.
#[derive(Debug, Default)]
pub(crate) struct StreamState {
    pub usage: Usage,
    pub finish_reason: Option<FinishReason>,
    pub model: Option<String>,
    /// The provider's end marker (`[DONE]`, `message_stop`) was seen.
    pub done: bool,
}

/// One provider wire protocol.
pub(crate) trait Dialect: Sync {
    /// Name for error messages.
    const NAME: &'static str;
    fn parse_body(&self, body: &Value) -> Result<Reply, LlmError>;
    /// Handles one stream event; returns the text it adds, if any.
    fn on_event(&self, ev: &SseEvent, st: &mut StreamState) -> Result<Option<String>, LlmError>;
}

/// A provider's side of a call: its client and settings, where a request goes with which headers
/// and body, and the wire format the reply is read in. [`complete`] is the rest, for every provider.
pub(crate) trait Endpoint: Sync {
    type Wire: Dialect;
    const WIRE: Self::Wire;
    fn parts(&self) -> (&reqwest::Client, &ProviderSettings);
    /// The endpoint requests go to.
    fn url(&self) -> String;
    fn headers(&self) -> Result<HeaderMap, LlmError>;
    /// The JSON body for `req`.
    fn body(&self, req: &ChatRequest) -> Value;
}

/// One completion through `endpoint`, with retries ([`execute`]).
pub(crate) async fn complete<E: Endpoint>(
    endpoint: &E,
    req: &ChatRequest,
    on_delta: &mut (dyn FnMut(&str) + Send),
    cancel: &CancellationToken,
) -> Result<ChatResponse, LlmError> {
    let (http, settings) = endpoint.parts();
    let call = Call {
        http,
        url: endpoint.url(),
        headers: endpoint.headers()?,
        body: endpoint.body(req),
        stream: req.stream,
        settings,
    };
    execute(&E::WIRE, &call, on_delta, cancel).await
}

/// The settings' API key as a sensitive header value, written as `value(key)` (`None`: no key).
pub(crate) fn key_header(
    settings: &ProviderSettings,
    value: impl FnOnce(&str) -> String,
) -> Result<Option<HeaderValue>, LlmError> {
    let Some(key) = settings.api_key.as_ref().filter(|k| !k.is_empty()) else {
        return Ok(None);
    };
    let mut v = HeaderValue::from_str(&value(key.expose())).map_err(|_| {
        LlmError::Config("the API key contains characters not allowed in a header".into())
    })?;
    v.set_sensitive(true);
    Ok(Some(v))
}

/// One prepared request.
pub(crate) struct Call<'a> {
    pub http: &'a reqwest::Client,
    pub url: String,
    pub headers: HeaderMap,
    pub body: Value,
    pub stream: bool,
    pub settings: &'a ProviderSettings,
}

/// A failed attempt and the server's wait hint.
struct Failure {
    error: LlmError,
    retry_after: Option<Duration>,
}

impl From<LlmError> for Failure {
    fn from(error: LlmError) -> Self {
        Failure {
            error,
            retry_after: None,
        }
    }
}

/// Builds the HTTP client for a provider (connection pool, connect timeout).
pub(crate) fn client(settings: &ProviderSettings) -> Result<reqwest::Client, LlmError> {
    reqwest::Client::builder()
        .connect_timeout(settings.connect_timeout)
        .user_agent(concat!("pddl-forge/", env!("CARGO_PKG_VERSION")))
        .build()
        .map_err(|e| LlmError::Config(format!("cannot build the HTTP client: {}", chain(&e))))
}

/// Runs the call with retries. See [`super::provider::Provider::complete`] for the contract.
pub(crate) async fn execute<D: Dialect>(
    dialect: &D,
    call: &Call<'_>,
    on_delta: &mut (dyn FnMut(&str) + Send),
    cancel: &CancellationToken,
) -> Result<ChatResponse, LlmError> {
    let started = Instant::now();
    let policy = &call.settings.retry;
    let max_attempts = policy.max_attempts.max(1);
    // The overall deadline: a duration too large for the clock never fires.
    let limit = call.settings.call_timeout;
    let deadline = async move {
        match tokio::time::Instant::now().checked_add(limit) {
            Some(at) => tokio::time::sleep_until(at).await,
            None => std::future::pending().await,
        }
    };
    tokio::pin!(deadline);
    let overdue = || LlmError::CallTimeout {
        provider: D::NAME,
        after: limit,
    };
    let mut attempt = 0;
    loop {
        attempt += 1;
        let mut delivered = false;
        let outcome = tokio::select! {
            biased;
            _ = cancel.cancelled() => return Err(LlmError::Cancelled),
            _ = &mut deadline => return Err(overdue()),
            r = attempt_once(dialect, call, on_delta, &mut delivered) => r,
        };
        let failure = match outcome {
            Ok(reply) => {
                return Ok(ChatResponse {
                    text: reply.text,
                    usage: reply.usage,
                    duration: started.elapsed(),
                    finish_reason: reply.finish_reason,
                    model: reply.model.unwrap_or_else(|| call.settings.model.clone()),
                    attempts: attempt,
                })
            }
            Err(f) => f,
        };
        let error = redact(failure.error, call.settings.api_key.as_ref()).after_attempts(attempt);
        if delivered || !error.is_retryable() || attempt >= max_attempts {
            return Err(error);
        }
        let Some(wait) = policy.delay(attempt, failure.retry_after) else {
            return Err(too_long_a_wait(
                error,
                failure.retry_after,
                policy.wait_limit(),
            ));
        };
        super::retrying::report(&super::retrying::Retrying::after(
            &error,
            D::NAME,
            attempt + 1,
            max_attempts,
            wait,
        ));
        tokio::select! {
            biased;
            _ = cancel.cancelled() => return Err(LlmError::Cancelled),
            _ = &mut deadline => return Err(overdue()),
            _ = tokio::time::sleep(wait) => {}
        }
    }
}

async fn attempt_once<D: Dialect>(
    dialect: &D,
    call: &Call<'_>,
    on_delta: &mut (dyn FnMut(&str) + Send),
    delivered: &mut bool,
) -> Result<Reply, Failure> {
    let settings = call.settings;
    let request = call
        .http
        .post(&call.url)
        .headers(call.headers.clone())
        .json(&call.body)
        .send();
    let mut resp = match tokio::time::timeout(settings.read_timeout, request).await {
        Err(_) => return Err(timeout::<D>(settings).into()),
        Ok(Err(e)) => {
            return Err(LlmError::Connect {
                provider: D::NAME,
                url: call.url.clone(),
                message: chain(&e),
            }
            .into())
        }
        Ok(Ok(r)) => r,
    };
    let status = resp.status();
    if !status.is_success() {
        let retry_after = retry::retry_after(resp.headers(), SystemTime::now());
        let mut body = Vec::new();
        // A broken error body still gives a status; keep what arrived.
        let _ = read_body::<D>(&mut resp, settings, ERROR_BODY_CAP, &mut body).await;
        return Err(Failure {
            error: LlmError::Http {
                provider: D::NAME,
                status: status.as_u16(),
                message: error_message(&body, status.canonical_reason()),
            },
            retry_after,
        });
    }
    let is_sse = resp
        .headers()
        .get(reqwest::header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.contains("text/event-stream"));
    if call.stream && is_sse {
        return read_stream(dialect, &mut resp, settings, on_delta, delivered).await;
    }
    let mut body = Vec::new();
    if read_body::<D>(
        &mut resp,
        settings,
        settings.max_reply_bytes + ENVELOPE,
        &mut body,
    )
    .await?
    {
        // Cut off before its usage could be read: no token counts are known.
        return Err(
            too_large::<D>(settings.max_reply_bytes, String::new(), Usage::default()).into(),
        );
    }
    let json: Value = serde_json::from_slice(&body).map_err(|e| LlmError::BadResponse {
        provider: D::NAME,
        message: format!("reply body is not JSON ({e}): {}", snippet(&body)),
    })?;
    if let Some(message) = embedded_error(&json) {
        return Err(LlmError::Provider {
            provider: D::NAME,
            message,
        }
        .into());
    }
    let reply = dialect.parse_body(&json)?;
    if reply.text.len() > settings.max_reply_bytes {
        let partial = truncate(&reply.text, settings.max_reply_bytes).to_string();
        return Err(too_large::<D>(settings.max_reply_bytes, partial, reply.usage).into());
    }
    if !reply.text.is_empty() {
        on_delta(&reply.text);
        *delivered = true;
    }
    Ok(reply)
}

/// Reads the body into `out`, at most `cap` bytes; `Ok(true)` when there was more (cut off).
async fn read_body<D: Dialect>(
    resp: &mut reqwest::Response,
    settings: &ProviderSettings,
    cap: usize,
    out: &mut Vec<u8>,
) -> Result<bool, LlmError> {
    while let Some(chunk) = next_chunk::<D>(resp, settings, settings.read_timeout).await? {
        let room = cap.saturating_sub(out.len());
        if chunk.len() > room {
            out.extend_from_slice(&chunk[..room]);
            return Ok(true);
        }
        out.extend_from_slice(&chunk);
    }
    Ok(false)
}

/// The next body chunk, waiting at most `wait` for it.
async fn next_chunk<D: Dialect>(
    resp: &mut reqwest::Response,
    settings: &ProviderSettings,
    wait: Duration,
) -> Result<Option<Vec<u8>>, LlmError> {
    match tokio::time::timeout(wait, resp.chunk()).await {
        Err(_) => Err(timeout::<D>(settings)),
        Ok(Err(e)) => Err(LlmError::Stream {
            provider: D::NAME,
            message: chain(&e),
            partial: String::new(),
        }),
        Ok(Ok(c)) => Ok(c.map(|b| b.to_vec())),
    }
}

async fn read_stream<D: Dialect>(
    dialect: &D,
    resp: &mut reqwest::Response,
    settings: &ProviderSettings,
    on_delta: &mut (dyn FnMut(&str) + Send),
    delivered: &mut bool,
) -> Result<Reply, Failure> {
    let cap = settings.max_reply_bytes;
    let mut decoder = SseDecoder::new(cap + ENVELOPE);
    let mut st = StreamState::default();
    let mut text = String::new();
    let mut handle = |ev: SseEvent, st: &mut StreamState, text: &mut String| {
        if let Some(delta) = dialect.on_event(&ev, st)? {
            if text.len() + delta.len() > cap {
                let keep = truncate(&delta, cap - text.len());
                text.push_str(keep);
                // The usage the stream has reported so far (Anthropic: input tokens at its start).
                return Err(too_large::<D>(cap, std::mem::take(text), st.usage));
            }
            if !delta.is_empty() {
                text.push_str(&delta);
                on_delta(&delta);
                *delivered = true;
            }
        }
        Ok::<(), LlmError>(())
    };
    let with_partial = |e: LlmError, text: &str| match e {
        LlmError::Stream {
            provider, message, ..
        } => LlmError::Stream {
            provider,
            message,
            partial: text.to_string(),
        },
        other => other,
    };
    // The idle timer runs from the last data: keep-alive comments arrive but do not reset it.
    let mut last_data = Instant::now();
    'read: loop {
        let wait = settings.read_timeout.saturating_sub(last_data.elapsed());
        let chunk = match next_chunk::<D>(resp, settings, wait).await {
            Ok(Some(c)) => c,
            Ok(None) => break,
            Err(e) => return Err(with_partial(e, &text).into()),
        };
        let events = decoder.feed(&chunk).map_err(|e| LlmError::BadResponse {
            provider: D::NAME,
            message: e.to_string(),
        })?;
        if decoder.take_data_seen() {
            last_data = Instant::now();
        }
        for ev in events {
            handle(ev, &mut st, &mut text)?;
            if st.done {
                break 'read;
            }
        }
    }
    if !st.done {
        if let Some(ev) = decoder.finish() {
            handle(ev, &mut st, &mut text)?;
        }
    }
    // Some servers close without the end marker; a stated finish reason is as good.
    if !st.done && st.finish_reason.is_none() {
        return Err(LlmError::Stream {
            provider: D::NAME,
            message: "the stream ended before the reply was complete".into(),
            partial: text,
        }
        .into());
    }
    Ok(Reply {
        text,
        usage: st.usage,
        finish_reason: st.finish_reason,
        model: st.model,
    })
}

/// The error of a call the server asked to retry only after longer than the policy allows.
fn too_long_a_wait(e: LlmError, wait: Option<Duration>, policy_limit: Duration) -> LlmError {
    match (e, wait) {
        (
            LlmError::Http {
                provider,
                status,
                message,
            },
            Some(w),
        ) => LlmError::Http {
            provider,
            status,
            message: format!(
                "{message} (the server asks to retry in {}; waits are capped at {}, so not retrying)",
                retry::describe_wait(w),
                retry::describe_wait(policy_limit)
            ),
        },
        (e, _) => e,
    }
}

/// A reply over the `limit`-byte cap, of one attempt (the retry loop sets the real count).
fn too_large<D: Dialect>(limit: usize, partial: String, usage: Usage) -> LlmError {
    LlmError::TooLarge {
        provider: D::NAME,
        limit,
        partial,
        usage,
        attempts: 1,
    }
}

fn timeout<D: Dialect>(settings: &ProviderSettings) -> LlmError {
    LlmError::Timeout {
        provider: D::NAME,
        after: settings.read_timeout,
    }
}

/// The message of an `{"error": ...}` object inside a 200 reply or stream event, if there is one.
pub(crate) fn embedded_error(v: &Value) -> Option<String> {
    let e = v.get("error")?;
    if e.is_null() {
        return None;
    }
    Some(describe_error(e))
}

fn describe_error(e: &Value) -> String {
    match e {
        Value::String(s) => s.clone(),
        Value::Object(o) => {
            let message = o
                .get("message")
                .and_then(Value::as_str)
                .map(str::to_string)
                .unwrap_or_else(|| e.to_string());
            match o.get("type").and_then(Value::as_str) {
                Some(t) if !message.contains(t) => format!("{message} ({t})"),
                _ => message,
            }
        }
        other => other.to_string(),
    }
}

/// The provider's explanation in an error body: `error.message` (OpenAI, Anthropic, llama.cpp),
/// `error` as a string (Ollama), `message` or `detail` (proxies), else the start of the body.
fn error_message(body: &[u8], reason: Option<&str>) -> String {
    if let Ok(v) = serde_json::from_slice::<Value>(body) {
        if let Some(m) = embedded_error(&v) {
            return m;
        }
        for key in ["message", "detail"] {
            if let Some(m) = v.get(key).and_then(Value::as_str) {
                return m.to_string();
            }
        }
    }
    let text = snippet(body);
    if text.is_empty() {
        reason.unwrap_or("no error message").to_string()
    } else {
        text
    }
}

/// The first 300 characters of a body, for messages.
fn snippet(body: &[u8]) -> String {
    let text = String::from_utf8_lossy(body);
    let text = text.trim();
    match text.char_indices().nth(300) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text.to_string(),
    }
}

/// The longest prefix of `s` of at most `max` bytes that ends on a character boundary.
fn truncate(s: &str, max: usize) -> &str {
    if s.len() <= max {
        return s;
    }
    let mut end = max;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    &s[..end]
}

/// An error with its causes ("error sending request: connection refused").
fn chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut cur = e.source();
    while let Some(s) = cur {
        let s_text = s.to_string();
        if !out.contains(&s_text) {
            out.push_str(": ");
            out.push_str(&s_text);
        }
        cur = s.source();
    }
    out
}

/// Removes the API key from every message an error carries (providers echo bad keys back).
fn redact(e: LlmError, key: Option<&Secret>) -> LlmError {
    let Some(key) = key else { return e };
    match e {
        LlmError::Http {
            provider,
            status,
            message,
        } => LlmError::Http {
            provider,
            status,
            message: key.redact(&message),
        },
        LlmError::Connect {
            provider,
            url,
            message,
        } => LlmError::Connect {
            provider,
            url: key.redact(&url),
            message: key.redact(&message),
        },
        LlmError::Stream {
            provider,
            message,
            partial,
        } => LlmError::Stream {
            provider,
            message: key.redact(&message),
            partial,
        },
        LlmError::Provider { provider, message } => LlmError::Provider {
            provider,
            message: key.redact(&message),
        },
        LlmError::BadResponse { provider, message } => LlmError::BadResponse {
            provider,
            message: key.redact(&message),
        },
        LlmError::Config(m) => LlmError::Config(key.redact(&m)),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_messages_from_bodies() {
        let openai = br#"{"error":{"message":"Incorrect API key","type":"invalid_request_error"}}"#;
        assert_eq!(
            error_message(openai, None),
            "Incorrect API key (invalid_request_error)"
        );
        let anthropic =
            br#"{"type":"error","error":{"type":"not_found_error","message":"model: x"}}"#;
        assert_eq!(error_message(anthropic, None), "model: x (not_found_error)");
        assert_eq!(
            error_message(br#"{"error":"model not found"}"#, None),
            "model not found"
        );
        assert_eq!(
            error_message(b"<html>Bad Gateway</html>", None),
            "<html>Bad Gateway</html>"
        );
        assert_eq!(error_message(b"", Some("Not Found")), "Not Found");
        assert_eq!(truncate("h\u{e9}llo", 2), "h");
    }
}
