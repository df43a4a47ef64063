//! Provider settings resolution: flags over environment over config file over defaults, with an
//! injected environment and config path (the real ones are never read).
#![allow(clippy::unwrap_used)]

use std::collections::HashMap;
use std::time::Duration;

use pddl_forge::llm::config::{default_config_path, resolve, DEFAULT_READ_TIMEOUT};
use pddl_forge::llm::{LlmError, Overrides, ProviderKind, Secret};

fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
    let map: HashMap<String, String> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    move |k: &str| map.get(k).cloned()
}

fn write_config(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("config.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

#[test]
fn nothing_configured_means_demo() {
    let s = resolve(&Overrides::default(), &env(&[]), None).unwrap();
    assert_eq!(s.kind, ProviderKind::Demo);
    assert!(s.api_key.is_none());
    let missing = std::path::Path::new("/nonexistent/pddl-forge/config.toml");
    let s = resolve(
        &Overrides::default(),
        &env(&[("HOME", "/x")]),
        Some(missing),
    )
    .unwrap();
    assert_eq!(s.kind, ProviderKind::Demo);
}

#[test]
fn a_key_in_the_environment_selects_its_provider() {
    let s = resolve(
        &Overrides::default(),
        &env(&[("OPENAI_API_KEY", "sk-o")]),
        None,
    )
    .unwrap();
    assert_eq!(s.kind, ProviderKind::OpenAi);
    assert_eq!(s.base_url, "https://api.openai.com/v1");
    assert_eq!(s.api_key.as_ref().map(Secret::expose), Some("sk-o"));

    let s = resolve(
        &Overrides::default(),
        &env(&[("ANTHROPIC_API_KEY", "sk-a")]),
        None,
    )
    .unwrap();
    assert_eq!(s.kind, ProviderKind::Anthropic);
    assert_eq!(s.base_url, "https://api.anthropic.com");
    assert_eq!(s.model, "claude-sonnet-4-5");
    assert_eq!(s.api_key.as_ref().map(Secret::expose), Some("sk-a"));

    // A local server needs no key; the provider-specific variables follow the provider.
    let e = env(&[
        ("OPENAI_BASE_URL", "http://127.0.0.1:8089/v1"),
        ("ANTHROPIC_API_KEY", "sk-a"),
    ]);
    let s = resolve(&Overrides::default(), &e, None).unwrap();
    assert_eq!(s.kind, ProviderKind::OpenAi);
    assert_eq!(s.base_url, "http://127.0.0.1:8089/v1");
    assert!(
        s.api_key.is_none(),
        "the Anthropic key is not sent to OpenAI"
    );
}

#[test]
fn flags_beat_environment_beat_file() {
    let (_dir, path) = write_config(
        r#"
        [tui]
        theme = "dark"   # other tables belong to other parts of the program

        [llm]
        provider = "anthropic"
        model = "file-model"
        base_url = "http://file.example:1/"
        api_key = "file-key"
        connect_timeout = 3
        read_timeout = 2.5
        max_retries = 7
        max_reply_bytes = 1000
        max_tokens = 100
        "#,
    );
    let none = Overrides::default();
    let s = resolve(&none, &env(&[]), Some(&path)).unwrap();
    assert_eq!(s.kind, ProviderKind::Anthropic);
    assert_eq!(s.model, "file-model");
    assert_eq!(s.base_url, "http://file.example:1/");
    assert_eq!(s.api_key.as_ref().map(Secret::expose), Some("file-key"));
    assert_eq!(s.connect_timeout, Duration::from_secs(3));
    assert_eq!(s.read_timeout, Duration::from_millis(2500));
    assert_eq!(s.retry.max_attempts, 8);
    assert_eq!(s.max_reply_bytes, 1000);
    assert_eq!(s.max_tokens, Some(100));

    let e = env(&[
        ("PDDL_FORGE_PROVIDER", "openai"),
        ("PDDL_FORGE_MODEL", "env-model"),
        ("PDDL_FORGE_BASE_URL", "http://env.example:2/v1"),
        ("OPENAI_API_KEY", "env-key"),
        ("PDDL_FORGE_CONNECT_TIMEOUT", "4"),
        ("PDDL_FORGE_READ_TIMEOUT", "600"),
        ("PDDL_FORGE_MAX_RETRIES", "0"),
        ("PDDL_FORGE_MODEL_UNUSED", "x"),
    ]);
    let s = resolve(&none, &e, Some(&path)).unwrap();
    assert_eq!(s.kind, ProviderKind::OpenAi);
    assert_eq!(s.model, "env-model");
    assert_eq!(s.base_url, "http://env.example:2/v1");
    assert_eq!(s.api_key.as_ref().map(Secret::expose), Some("env-key"));
    assert_eq!(s.connect_timeout, Duration::from_secs(4));
    assert_eq!(s.read_timeout, Duration::from_secs(600));
    assert_eq!(s.retry.max_attempts, 1);
    assert_eq!(
        s.max_reply_bytes, 1000,
        "not in the environment: from the file"
    );

    let flags = Overrides {
        provider: Some("anthropic".into()),
        model: Some("flag-model".into()),
        base_url: Some("http://flag.example:3".into()),
        api_key: Some(Secret::new("flag-key")),
        read_timeout: Some(Duration::from_secs(9)),
        max_retries: Some(2),
        ..Overrides::default()
    };
    let s = resolve(&flags, &e, Some(&path)).unwrap();
    assert_eq!(s.kind, ProviderKind::Anthropic);
    assert_eq!(s.model, "flag-model");
    assert_eq!(s.base_url, "http://flag.example:3");
    assert_eq!(s.api_key.as_ref().map(Secret::expose), Some("flag-key"));
    assert_eq!(s.read_timeout, Duration::from_secs(9));
    assert_eq!(s.connect_timeout, Duration::from_secs(4));
    assert_eq!(s.retry.max_attempts, 3);
    assert!(!format!("{s:?}").contains("flag-key"));
}

#[test]
fn bad_values_are_clear_errors() {
    let bad = |e: &[(&str, &str)]| match resolve(&Overrides::default(), &env(e), None) {
        Err(LlmError::Config(m)) => m,
        other => panic!("expected a config error for {e:?}, got {other:?}"),
    };
    assert!(bad(&[("PDDL_FORGE_PROVIDER", "gemini")]).contains("unknown provider 'gemini'"));
    let m = bad(&[("OPENAI_API_KEY", "k"), ("PDDL_FORGE_READ_TIMEOUT", "soon")]);
    assert!(
        m.contains("PDDL_FORGE_READ_TIMEOUT") && m.contains("'soon'"),
        "{m}"
    );
    let m = bad(&[
        ("OPENAI_API_KEY", "k"),
        ("PDDL_FORGE_CONNECT_TIMEOUT", "-1"),
    ]);
    assert!(m.contains("PDDL_FORGE_CONNECT_TIMEOUT"), "{m}");
    let m = bad(&[("OPENAI_API_KEY", "k"), ("PDDL_FORGE_MAX_RETRIES", "many")]);
    assert!(m.contains("PDDL_FORGE_MAX_RETRIES"), "{m}");
    let m = bad(&[("PDDL_FORGE_BASE_URL", "ftp://x")]);
    assert!(m.contains("only http and https"), "{m}");
    let m = bad(&[("PDDL_FORGE_PROVIDER", "openai")]);
    assert!(
        m.contains("needs an API key") && m.contains("OPENAI_API_KEY"),
        "{m}"
    );
    let m = bad(&[("PDDL_FORGE_PROVIDER", "anthropic")]);
    assert!(m.contains("ANTHROPIC_API_KEY"), "{m}");
    // Empty variables count as unset.
    let s = resolve(
        &Overrides::default(),
        &env(&[("OPENAI_API_KEY", ""), ("PDDL_FORGE_PROVIDER", " ")]),
        None,
    )
    .unwrap();
    assert_eq!(s.kind, ProviderKind::Demo);
    assert_eq!(s.read_timeout, DEFAULT_READ_TIMEOUT);
}

#[test]
fn config_file_errors_name_the_file_and_line() {
    let (_dir, path) = write_config("[llm]\nprovider = \"openai\"\nmodle = \"typo\"\n");
    match resolve(&Overrides::default(), &env(&[]), Some(&path)) {
        Err(LlmError::Config(m)) => {
            assert!(m.contains("config.toml") && m.contains("modle"), "{m}");
            assert!(m.contains("config.toml:3:1: unknown field `modle`"), "{m}");
        }
        other => panic!("expected a config error, got {other:?}"),
    }
    let (_dir, path) = write_config("[llm]\nread_timeout = 0\napi_key = \"k\"\n");
    match resolve(&Overrides::default(), &env(&[]), Some(&path)) {
        Err(LlmError::Config(m)) => assert!(m.contains("[llm].read_timeout"), "{m}"),
        other => panic!("expected a config error, got {other:?}"),
    }
    // The offending line is not quoted back: it could be the one holding the key.
    let (_dir, path) = write_config("[llm]\napi_key = \"sk-unterminated\n");
    match resolve(&Overrides::default(), &env(&[]), Some(&path)) {
        Err(LlmError::Config(m)) => assert!(m.contains(":2:") && !m.contains("sk-"), "{m}"),
        other => panic!("expected a config error, got {other:?}"),
    }
    let (_dir, path) = write_config("[llm\n");
    assert!(matches!(
        resolve(&Overrides::default(), &env(&[]), Some(&path)),
        Err(LlmError::Config(_))
    ));
}

#[test]
fn config_path_follows_xdg() {
    let p = default_config_path(&env(&[("XDG_CONFIG_HOME", "/cfg"), ("HOME", "/home/u")]));
    assert_eq!(
        p.unwrap(),
        std::path::Path::new("/cfg/pddl-forge/config.toml")
    );
    let p = default_config_path(&env(&[("XDG_CONFIG_HOME", ""), ("HOME", "/home/u")]));
    assert_eq!(
        p.unwrap(),
        std::path::Path::new("/home/u/.config/pddl-forge/config.toml")
    );
    assert_eq!(default_config_path(&env(&[])), None);
}
