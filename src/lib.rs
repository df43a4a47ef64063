//! pddl-forge: from a natural-language goal to a consistent PDDL domain and problem, with an LLM and a
//! human in the loop (Smirnov et al., 2024, "Generating consistent PDDL domains with Large Language Models").
//!
//! Module map, in pipeline order:
//! - [`model`]: the JSON domain model (actions as function signatures), its reader and canonical writer.
//! - [`diagnostic`]: findings as data (code, Table I kind, severity, JSON pointer, message, suggestion).
//! - [`check`]: consistency checks (every Table I row, plus checks of our own) and deterministic repairs.
//! - [`pddl`]: PDDL in and out: imports domain/problem files into the model, compiles a model to PDDL.
//! - [`plan`]: step 4: grounding, the built-in planner, plan validation, reachability analysis, and
//!   Fast Downward as a subprocess backend.
//! - [`llm`]: providers (OpenAI-compatible, Anthropic) with streaming, retries and configuration; prompt
//!   templates; the model's JSON Schema for constrained output.
//! - [`pipeline`]: the engine; so far its crash-safe session journal and the five scenarios.
//! - [`tui`]: the interactive terminal UI (the only module that uses ratatui, crossterm, tui-textarea).
//! - [`patch`]: JSON Patch (RFC 6902) as data and its application, the form of every fix.
//! - [`text`]: untrusted text made safe for a terminal (control characters replaced).
//! - [`planner_kind`]: which planner runs (built-in or Fast Downward), as flags, reports and
//!   journals name it.
//! - [`atomic`]: atomic file saves (temporary file, fsync, rename); [`digest`]: SHA-256 content
//!   hashes and model fingerprints.
//!
//! The core modules never touch the terminal: nothing outside `src/tui/` and `src/main.rs` imports
//! `ratatui`, `crossterm` or `tui_textarea` (checked by `tests/project/architecture.rs`).
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod atomic;
pub mod behaviour;
pub mod check;
pub mod diagnostic;
pub mod digest;
pub mod llm;
pub mod model;
pub mod patch;
pub mod pddl;
pub mod pipeline;
pub mod plan;
pub mod planner_kind;
pub mod text;
pub mod tui;
