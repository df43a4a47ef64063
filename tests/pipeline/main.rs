//! The pipeline engine: runs, sessions and their journal, resume, export, cancel, the demo scripts.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../llm_mock/mod.rs"]
mod llm_mock;
#[path = "../util/mod.rs"]
mod util;

mod alignment_commands;
mod behaviour_commands;
mod behaviour_run;
mod behaviour_steps;
mod cancel;
mod cancel_call;
mod cli;
mod demo_scripts;
mod engine;
mod export;
mod feedback_items;
mod resume;
mod resume_verify;
mod session;
mod session_files;
mod step4_improve;
mod unreadable_review;
