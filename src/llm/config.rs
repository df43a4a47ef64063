//! Provider settings and where they come from: explicit values (command-line flags, passed in as
//! [`Overrides`]) win over the environment, which wins over the config file, which wins over defaults.
//!
//! The config file is `$XDG_CONFIG_HOME/pddl-forge/config.toml`, else `~/.config/pddl-forge/config.toml`
//! ([`default_config_path`]); a missing file is fine. Its `[llm]` table takes these keys (other tables
//! are left to the rest of the program; an unknown key inside `[llm]` is an error):
//!
//! | key               | environment                                    | meaning                                   |
//! |-------------------|------------------------------------------------|-------------------------------------------|
//! | `provider`        | `PDDL_FORGE_PROVIDER`                          | `openai` (any compatible server), `anthropic`, `demo` |
//! | `model`           | `PDDL_FORGE_MODEL`                             | model name (default `gpt-4o-mini` / `claude-sonnet-4-5`) |
//! | `base_url`        | `PDDL_FORGE_BASE_URL`, `OPENAI_BASE_URL`, `ANTHROPIC_BASE_URL` | API root, e.g. `http://127.0.0.1:8089/v1` |
//! | `api_key`         | `PDDL_FORGE_API_KEY`, `OPENAI_API_KEY`, `ANTHROPIC_API_KEY` | the key (prefer the environment)     |
//! | `connect_timeout` | `PDDL_FORGE_CONNECT_TIMEOUT`                   | seconds to connect (default 10)           |
//! | `read_timeout`    | `PDDL_FORGE_READ_TIMEOUT`                      | seconds without any data (keep-alives do not count) before giving up (default 300) |
//! | `call_timeout`    | `PDDL_FORGE_CALL_TIMEOUT`                      | seconds for a whole call, retries included (default 600) |
//! | `max_retries`     | `PDDL_FORGE_MAX_RETRIES`                       | retries after the first attempt (default 3) |
//! | `max_reply_bytes` | `PDDL_FORGE_MAX_REPLY_BYTES`                   | reply text cap (default 4 MiB)            |
//! | `max_tokens`      | `PDDL_FORGE_MAX_TOKENS`                        | default reply token limit                 |
//!
//! `OPENAI_*` variables apply only to the `openai` provider and `ANTHROPIC_*` only to `anthropic`.
//! With no provider named anywhere, it is inferred: an OpenAI key or any base URL means `openai`, an
//! Anthropic key means `anthropic`, and nothing at all means `demo` (the scripted offline provider).
//! The environment and the file path are parameters of [`resolve`], so tests never read the real ones.
//! A config file holding `api_key` that its group or others can read is used, with a warning in
//! [`ProviderSettings::warnings`] for the caller to show (stderr, or the TUI's screen).

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Duration;

use serde::Deserialize;

use super::error::LlmError;
use super::retry::RetryPolicy;
use super::secret::Secret;

pub const DEFAULT_OPENAI_URL: &str = "https://api.openai.com/v1";
pub const DEFAULT_ANTHROPIC_URL: &str = "https://api.anthropic.com";
pub const DEFAULT_OPENAI_MODEL: &str = "gpt-4o-mini";
pub const DEFAULT_ANTHROPIC_MODEL: &str = "claude-sonnet-4-5";
pub const DEFAULT_CONNECT_TIMEOUT: Duration = Duration::from_secs(10);
pub const DEFAULT_READ_TIMEOUT: Duration = Duration::from_secs(300);
pub const DEFAULT_CALL_TIMEOUT: Duration = Duration::from_secs(600);
pub const DEFAULT_MAX_RETRIES: u32 = 3;
pub const DEFAULT_MAX_REPLY_BYTES: usize = 4 * 1024 * 1024;

/// Which backend (journals name it `openai`, `anthropic` or `demo`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProviderKind {
    /// Any OpenAI-compatible chat-completions server.
    OpenAi,
    Anthropic,
    /// The scripted offline provider (built by the pipeline, not here).
    Demo,
}

impl ProviderKind {
    pub fn name(self) -> &'static str {
        match self {
            ProviderKind::OpenAi => "openai",
            ProviderKind::Anthropic => "anthropic",
            ProviderKind::Demo => "demo",
        }
    }
}

impl std::fmt::Display for ProviderKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ProviderKind {
    type Err = LlmError;
    fn from_str(s: &str) -> Result<Self, LlmError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "openai" | "openai-compatible" => Ok(ProviderKind::OpenAi),
            "anthropic" => Ok(ProviderKind::Anthropic),
            "demo" => Ok(ProviderKind::Demo),
            other => Err(LlmError::Config(format!(
                "unknown provider '{other}' (expected openai, anthropic or demo)"
            ))),
        }
    }
}

/// Everything a provider needs. Debug shows the key as `***`; there is deliberately no Serialize.
#[derive(Clone, Debug)]
pub struct ProviderSettings {
    pub kind: ProviderKind,
    pub model: String,
    /// API root: `…/v1` for OpenAI-compatible servers, the host root for Anthropic.
    pub base_url: String,
    pub api_key: Option<Secret>,
    pub connect_timeout: Duration,
    /// Longest wait without any byte: before the reply headers and between body chunks. A non-streamed
    /// reply sends nothing until the whole text is generated, so this bounds its generation time too.
    /// SSE keep-alive comments do not reset it.
    pub read_timeout: Duration,
    /// Deadline of a whole call: every attempt, the waits between them, and the reply.
    pub call_timeout: Duration,
    pub retry: RetryPolicy,
    /// Cap on the reply text (and, with a little room for JSON, on a non-streamed body).
    pub max_reply_bytes: usize,
    /// Default reply token limit for requests that give none.
    pub max_tokens: Option<u32>,
    /// Problems worth telling the user that do not stop the run (a key file others can read).
    pub warnings: Vec<String>,
}

impl ProviderSettings {
    /// Settings with every default, for `kind` at `base_url` with `model`.
    pub fn new(kind: ProviderKind, base_url: impl Into<String>, model: impl Into<String>) -> Self {
        ProviderSettings {
            kind,
            model: model.into(),
            base_url: base_url.into(),
            api_key: None,
            connect_timeout: DEFAULT_CONNECT_TIMEOUT,
            read_timeout: DEFAULT_READ_TIMEOUT,
            call_timeout: DEFAULT_CALL_TIMEOUT,
            retry: RetryPolicy {
                max_attempts: DEFAULT_MAX_RETRIES + 1,
                ..RetryPolicy::default()
            },
            max_reply_bytes: DEFAULT_MAX_REPLY_BYTES,
            max_tokens: None,
            warnings: Vec::new(),
        }
    }
}

/// Values given explicitly (command-line flags); `None` = not given.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    pub provider: Option<String>,
    pub model: Option<String>,
    pub base_url: Option<String>,
    pub api_key: Option<Secret>,
    pub connect_timeout: Option<Duration>,
    pub read_timeout: Option<Duration>,
    pub call_timeout: Option<Duration>,
    pub max_retries: Option<u32>,
    pub max_reply_bytes: Option<usize>,
    pub max_tokens: Option<u32>,
}

/// The `[llm]` table of the config file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileLlm {
    provider: Option<String>,
    model: Option<String>,
    base_url: Option<String>,
    api_key: Option<Secret>,
    connect_timeout: Option<f64>,
    read_timeout: Option<f64>,
    call_timeout: Option<f64>,
    max_retries: Option<u32>,
    max_reply_bytes: Option<usize>,
    max_tokens: Option<u32>,
}

#[derive(Debug, Default, Deserialize)]
struct FileConfig {
    #[serde(default)]
    llm: FileLlm,
}

/// `$XDG_CONFIG_HOME/pddl-forge/config.toml`, else `$HOME/.config/pddl-forge/config.toml`.
pub fn default_config_path(env: &dyn Fn(&str) -> Option<String>) -> Option<PathBuf> {
    let nonempty = |k: &str| env(k).filter(|v| !v.is_empty());
    let base = match nonempty("XDG_CONFIG_HOME") {
        Some(x) => PathBuf::from(x),
        None => PathBuf::from(nonempty("HOME")?).join(".config"),
    };
    Some(base.join("pddl-forge").join("config.toml"))
}

/// Resolves from the real process environment and the default config file.
pub fn resolve_from_environment(explicit: &Overrides) -> Result<ProviderSettings, LlmError> {
    let env = |k: &str| std::env::var(k).ok();
    let path = default_config_path(&env);
    resolve(explicit, &env, path.as_deref())
}

fn read_file(path: &Path) -> Result<FileLlm, LlmError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(FileLlm::default()),
        Err(e) => {
            return Err(LlmError::Config(format!(
                "cannot read {}: {e}",
                path.display()
            )))
        }
    };
    // Only the position and the message: toml's own rendering quotes the line, which may hold the key.
    let parsed: FileConfig = toml::from_str(&text).map_err(|e| {
        let (line, col) = match e.span() {
            Some(span) => line_col(&text, span.start),
            None => (1, 1),
        };
        LlmError::Config(format!(
            "{}:{line}:{col}: {}",
            path.display(),
            e.message().trim()
        ))
    })?;
    Ok(parsed.llm)
}

/// 1-based line and column (in characters) of byte offset `at`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut end = at.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The longest duration any seconds setting accepts (24 h): flags and environment share this rule.
pub const MAX_SECONDS: f64 = 86_400.0;

/// A number of seconds that breaks the rule of [`checked_seconds`]; the message says what was
/// expected (the caller names the setting).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SecondsError {
    #[error("expected a number of seconds, got '{0}'")]
    NotANumber(String),
    #[error("expected a number of seconds above 0 and at most {max} (24 h), got {0}", max = MAX_SECONDS)]
    OutOfRange(f64),
}

/// The one rule for a number of seconds, from a flag, a variable or the config file: finite, above
/// zero, at most [`MAX_SECONDS`].
pub fn checked_seconds(v: f64) -> Result<Duration, SecondsError> {
    if v.is_finite() && v > 0.0 && v <= MAX_SECONDS {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(SecondsError::OutOfRange(v))
    }
}

fn seconds(what: &str, v: f64) -> Result<Duration, LlmError> {
    checked_seconds(v).map_err(|e| LlmError::Config(format!("{what}: {e}")))
}

/// The warning for a config file holding `api_key` that its group or others can read (Unix).
#[cfg(unix)]
fn key_file_warning(path: &Path) -> Option<String> {
    use std::os::unix::fs::PermissionsExt;
    let mode = std::fs::metadata(path).ok()?.permissions().mode();
    (mode & 0o044 != 0).then(|| {
        format!(
            "warning: {0} holds an API key and can be read by other users (mode {1:03o}); \
             protect it with: chmod 600 {0}",
            path.display(),
            mode & 0o777
        )
    })
}

#[cfg(not(unix))]
fn key_file_warning(_path: &Path) -> Option<String> {
    None
}

fn parse_env<T: FromStr>(name: &str, value: &str, expected: &str) -> Result<T, LlmError> {
    value
        .trim()
        .parse()
        .map_err(|_| LlmError::Config(format!("{name}: expected {expected}, got '{value}'")))
}

/// The most retries after a failed call accepted (`max_retries`).
pub const MAX_RETRIES_LIMIT: u32 = 100;

/// The largest reply token limit accepted (`max_tokens`; at least 1).
pub const MAX_TOKENS_LIMIT: u32 = 1_000_000;

/// Variables that, set without a provider name, select the OpenAI-compatible provider.
const OPENAI_HINTS: [&str; 4] = [
    "OPENAI_API_KEY",
    "OPENAI_BASE_URL",
    "PDDL_FORGE_BASE_URL",
    "PDDL_FORGE_API_KEY",
];

/// Resolves the settings. `env` looks up a variable (empty values count as unset); `config_file` is
/// the TOML file to read (`None`: none).
pub fn resolve(
    explicit: &Overrides,
    env: &dyn Fn(&str) -> Option<String>,
    config_file: Option<&Path>,
) -> Result<ProviderSettings, LlmError> {
    let var = |k: &str| env(k).filter(|v| !v.trim().is_empty());
    let file = match config_file {
        Some(p) => read_file(p)?,
        None => FileLlm::default(),
    };
    let file_where = |key: &str| match config_file {
        Some(p) => format!("{} [llm].{key}", p.display()),
        None => key.to_string(),
    };

    let named = |p: &str, source: &str| {
        p.parse::<ProviderKind>().map_err(|e| match e {
            LlmError::Config(m) => LlmError::Config(format!("{source}: {m}")),
            other => other,
        })
    };
    let kind = if let Some(p) = &explicit.provider {
        p.parse()?
    } else if let Some(p) = var("PDDL_FORGE_PROVIDER") {
        named(&p, "PDDL_FORGE_PROVIDER")?
    } else if let Some(p) = &file.provider {
        named(p, &file_where("provider"))?
    } else if explicit.api_key.is_some()
        || explicit.base_url.is_some()
        || OPENAI_HINTS.iter().any(|k| var(k).is_some())
    {
        ProviderKind::OpenAi
    } else if var("ANTHROPIC_API_KEY").is_some() || var("ANTHROPIC_BASE_URL").is_some() {
        ProviderKind::Anthropic
    } else if file.api_key.is_some() || file.base_url.is_some() {
        ProviderKind::OpenAi
    } else {
        ProviderKind::Demo
    };

    let (key_var, url_var, default_url, default_model) = match kind {
        ProviderKind::OpenAi => (
            "OPENAI_API_KEY",
            "OPENAI_BASE_URL",
            DEFAULT_OPENAI_URL,
            DEFAULT_OPENAI_MODEL,
        ),
        ProviderKind::Anthropic => (
            "ANTHROPIC_API_KEY",
            "ANTHROPIC_BASE_URL",
            DEFAULT_ANTHROPIC_URL,
            DEFAULT_ANTHROPIC_MODEL,
        ),
        ProviderKind::Demo => ("", "", "", "demo"),
    };
    let pick = |flag: &Option<String>, vars: &[&str], file: &Option<String>| {
        flag.clone()
            .or_else(|| vars.iter().filter(|v| !v.is_empty()).find_map(|v| var(v)))
            .or_else(|| file.clone())
    };
    let model = pick(&explicit.model, &["PDDL_FORGE_MODEL"], &file.model)
        .unwrap_or_else(|| default_model.to_string());
    let base_url = pick(
        &explicit.base_url,
        &["PDDL_FORGE_BASE_URL", url_var],
        &file.base_url,
    )
    .unwrap_or_else(|| default_url.to_string());
    let api_key = explicit
        .api_key
        .clone()
        .or_else(|| {
            ["PDDL_FORGE_API_KEY", key_var]
                .iter()
                .filter(|v| !v.is_empty())
                .find_map(|v| var(v))
                .map(Secret::new)
        })
        .or_else(|| file.api_key.clone())
        .filter(|k| !k.is_empty());

    let mut s = ProviderSettings::new(kind, base_url, model);
    s.api_key = api_key;

    let duration = |flag: Option<Duration>, name: &str, file_v: Option<f64>, key: &str| {
        if let Some(d) = flag {
            return Ok(Some(d));
        }
        if let Some(v) = var(name) {
            let secs: f64 = parse_env(name, &v, "a number of seconds")?;
            return seconds(name, secs).map(Some);
        }
        file_v.map(|v| seconds(&file_where(key), v)).transpose()
    };
    if let Some(d) = duration(
        explicit.connect_timeout,
        "PDDL_FORGE_CONNECT_TIMEOUT",
        file.connect_timeout,
        "connect_timeout",
    )? {
        s.connect_timeout = d;
    }
    if let Some(d) = duration(
        explicit.read_timeout,
        "PDDL_FORGE_READ_TIMEOUT",
        file.read_timeout,
        "read_timeout",
    )? {
        s.read_timeout = d;
    }
    if let Some(d) = duration(
        explicit.call_timeout,
        "PDDL_FORGE_CALL_TIMEOUT",
        file.call_timeout,
        "call_timeout",
    )? {
        s.call_timeout = d;
    }
    let max_retries = match (explicit.max_retries, var("PDDL_FORGE_MAX_RETRIES")) {
        (Some(n), _) => Some(n),
        (None, Some(v)) => Some(parse_env("PDDL_FORGE_MAX_RETRIES", &v, "a whole number")?),
        (None, None) => file.max_retries,
    };
    if let Some(n) = max_retries {
        if n > MAX_RETRIES_LIMIT {
            return Err(LlmError::Config(format!(
                "max_retries: expected a whole number from 0 to {MAX_RETRIES_LIMIT}, got {n}"
            )));
        }
        s.retry.max_attempts = n.saturating_add(1);
    }
    let cap = match (explicit.max_reply_bytes, var("PDDL_FORGE_MAX_REPLY_BYTES")) {
        (Some(n), _) => Some(n),
        (None, Some(v)) => Some(parse_env("PDDL_FORGE_MAX_REPLY_BYTES", &v, "a byte count")?),
        (None, None) => file.max_reply_bytes,
    };
    if let Some(n) = cap {
        if n == 0 {
            return Err(LlmError::Config("max_reply_bytes must be positive".into()));
        }
        s.max_reply_bytes = n;
    }
    s.max_tokens = match (explicit.max_tokens, var("PDDL_FORGE_MAX_TOKENS")) {
        (Some(n), _) => Some(n),
        (None, Some(v)) => Some(parse_env("PDDL_FORGE_MAX_TOKENS", &v, "a whole number")?),
        (None, None) => file.max_tokens,
    };
    if let Some(n) = s.max_tokens.filter(|n| !(1..=MAX_TOKENS_LIMIT).contains(n)) {
        return Err(LlmError::Config(format!(
            "max_tokens: expected a whole number from 1 to {MAX_TOKENS_LIMIT}, got {n}"
        )));
    }

    if let (Some(path), Some(_)) = (config_file, &file.api_key) {
        s.warnings.extend(key_file_warning(path));
    }
    validate(&s)?;
    Ok(s)
}

fn validate(s: &ProviderSettings) -> Result<(), LlmError> {
    if s.kind == ProviderKind::Demo {
        return Ok(());
    }
    let url = reqwest::Url::parse(&s.base_url)
        .map_err(|e| LlmError::Config(format!("base URL '{}': {e}", s.base_url)))?;
    if url.scheme() != "http" && url.scheme() != "https" {
        return Err(LlmError::Config(format!(
            "base URL '{}': only http and https are supported",
            s.base_url
        )));
    }
    if s.model.trim().is_empty() {
        return Err(LlmError::Config("the model name is empty".into()));
    }
    if s.api_key.is_none() {
        let hosted = match s.kind {
            ProviderKind::OpenAi => url.host_str() == Some("api.openai.com"),
            ProviderKind::Anthropic => url.host_str() == Some("api.anthropic.com"),
            ProviderKind::Demo => false,
        };
        if hosted {
            let var = match s.kind {
                ProviderKind::Anthropic => "ANTHROPIC_API_KEY",
                _ => "OPENAI_API_KEY",
            };
            return Err(LlmError::Config(format!(
                "{} needs an API key: set {var} (or PDDL_FORGE_API_KEY)",
                url.host_str().unwrap_or_default()
            )));
        }
    }
    Ok(())
}
