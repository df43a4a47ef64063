//! The LLM providers over their real wire formats (mock servers, and a real local llama.cpp when asked).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../llm_mock/mod.rs"]
mod llm_mock;
#[path = "../util/mod.rs"]
mod util;

mod config;
mod hardening;
mod local;
mod providers;
