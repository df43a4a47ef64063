//! Step 4 of the pipeline: planning, plan validation and reachability analysis over the core `Model`.
//!
//! - [`solve`]: the built-in satisficing planner (grounding by relaxed reachability, greedy best-first
//!   search with the FF heuristic and preferred operators). The search ignores action costs and plan
//!   length optimality: it returns *a* plan, not a cheapest or shortest one. [`solve_improving`]
//!   goes on after it with weighted A* searches bounded by the best cost (`improve`, `anytime`).
//! - [`validate`]: simulates a plan step by step on the lifted model, with a state trace;
//!   [`plan_cost`] is a plan's cost as Fast Downward counts it.
//! - [`analyze`]: the paper's reachability analysis (unreachable actions with reasons, unreachable
//!   goals, never produced / never required predicates, unused actions of a plan) as `Diagnostic`s;
//!   beyond STRIPS on the normalised task (`analysis_adl`, `relaxed`), with conditional effects
//!   that never fire.
//! - [`fast_downward`]: the real Fast Downward planner as a subprocess on PDDL files.
//! - [`space`]: a model's ground state space to explore step by step (the behavioural comparison).
//! - [`step4`]: planning (either planner) and the analysis over one grounding, under one set of
//!   [`Limits`]: what the command line, the engine and the TUI run.
//!
//! Every front end classifies the model once (`model::Features`) and gets its task from the one
//! `compile::compile` (for search, analysis or validation); the plan is checked by the one
//! `validate::validate_on` (one simulation, reading the ground task for STRIPS, its fast path, or
//! the formulas beyond) and analysed by the one `analysis::analyze_task`. This module only declares and re-exports.

pub mod analysis;
mod analysis_adl;
mod analysis_adl_reasons;
mod analysis_report;
mod anytime;
mod axioms;
mod compile;
mod compile_error;
mod complement;
mod construct;
mod cost_terms;
mod disjunctive;
mod estimate;
mod expansion;
pub mod fast_downward;
mod fast_downward_error;
mod findings;
mod ground;
mod grounded;
mod guard;
mod heuristic;
mod improve;
mod landmarks;
mod limits;
mod mutex;
mod normalize;
mod one_shot;
mod op_tables;
mod orderings;
mod outcome;
mod packing;
mod plan_text;
mod relaxed;
mod relaxed_model;
mod search;
mod solve;
pub mod space;
mod step4;
mod store;
mod subprocess;
mod task;
mod trace;
mod universal;
pub mod validate;
mod validation;

pub use analysis::{
    analyze, Analysis, DeadEffect, GoalFinding, Reason, ReasonKind, UnreachableAction, Verdict,
};
pub use plan_text::{
    parse_plan, parse_plan_file, plan_text, CostKind, Plan, PlanCost, PlanFile, PlanParseError,
    PlanStep, StatedCost,
};
pub use step4::{improvement_limit, step4, step4_improving, Improving, Planner, Step4Report};
pub use trace::{Change, Trace};
pub use validate::{plan_cost, validate, validate_limited, validate_within, CostError};
pub use validation::{Rejected, StepFailure, StepFailureKind, UnsatisfiedGoal, Validation};

pub use anytime::{solve_improving, ImprovedPlan, Improvement, ImprovementEnd};
pub use limits::{Limits, DEFAULT_MEMORY_LIMIT};
pub use outcome::{Outcome, PlanReport, Status};
pub use plan_text::steps;
pub use solve::{solve, solve_validated};
pub use space::{Space, SpaceError, State};
