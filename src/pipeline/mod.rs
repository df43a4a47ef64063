//! The pipeline engine (issue 4): steps 1–4 as a state machine, iteration history, metrics, sessions.
//!
//! So far: `journal` (the crash-safe append-only session journal) and `scenario` (the five ready goals).

pub mod journal;
pub mod scenario;
