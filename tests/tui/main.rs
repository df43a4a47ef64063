//! The terminal UI: the app state, snapshots of every screen, feedback, open, quit and suspend.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../pty/mod.rs"]
mod pty;
#[path = "../tui_support/mod.rs"]
mod tui_support;
#[path = "../util/mod.rs"]
mod util;

mod alignment_editor;
mod app;
mod apply_fix;
mod behaviour_stage;
mod cancel_call;
mod editor;
mod feedback;
mod feedback_marks;
mod final_check;
mod hints_taken;
mod open;
mod quit;
mod resume_clock;
mod snapshots;
mod stage_commands;
mod step4_findings;
mod step4_improve;
mod suspend;
mod unreadable_review;
