//! PDDL in and out: imports PDDL domain/problem files into the JSON [`Model`] and compiles a model
//! back to PDDL text that Fast Downward accepts.
//!
//! Supported: PDDL as Fast Downward's translator accepts it for classical planning — STRIPS,
//! `:typing` (with `either` for parameters and predicate arguments), `:negative-preconditions`,
//! `:equality`, `:constants`, formulas (`and or not imply exists forall`), `forall`/`when`
//! effects, `:derived` predicates and `:action-costs` (into the
//! actions' formulas, compound effects and costs, the problem's goal formulas and numeric values).
//! Anything else (numeric conditions and effects, durative actions, preferences, constraints)
//! is a [`PddlError::Unsupported`] naming the feature and where it is.
//!
//! Mapping: types become UPPER case (`object` is [`OBJECT`](crate::model::OBJECT)); untyped
//! parameters, predicate arguments, objects and constants get `OBJECT` explicitly; variables lose
//! their `?` (a `?x` nothing declares is an error, never a constant); every other name is lower case.
//!
//! Faults of the files the import works around (a problem for another domain, an object of the
//! problem the domain uses as a constant) are warnings and also diagnostics the model keeps
//! (`Origin::findings`), so checking the model reports them wherever it is shown.

pub mod compile;
mod domain;
pub mod error;
mod forms;
mod formula;
mod problem;
pub mod sexpr;
mod write;

pub use compile::{compile_domain, compile_problem, requirements};
pub use error::{Location, PddlError, Warning};

use crate::model::{Literal, Model};
use forms::Ctx;
use sexpr::Sexp;
use std::collections::HashSet;

/// One PDDL text and the file name used in messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Source {
    pub name: String,
    pub text: String,
}

impl Source {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Source {
        Source {
            name: name.into(),
            text: text.into(),
        }
    }
    /// From raw bytes: invalid UTF-8 is replaced (and then fails to parse where it matters).
    pub fn from_bytes(name: impl Into<String>, bytes: &[u8]) -> Source {
        Source::new(name, String::from_utf8_lossy(bytes).into_owned())
    }
}

/// The imported model and what the importer changed or dropped on the way.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Imported {
    pub model: Model,
    pub warnings: Vec<Warning>,
}

/// Imports a domain and, optionally, a problem for it. Without a problem, `model.problem` is empty.
pub fn import(domain: &Source, problem: Option<&Source>) -> Result<Imported, PddlError> {
    let mut warnings = Vec::new();
    let mut findings = Vec::new();
    let mut model = {
        let mut ctx = Ctx {
            file: &domain.name,
            warnings: &mut warnings,
            findings: &mut findings,
        };
        let def = single_define(&ctx, &domain.text)?;
        domain::parse_domain_form(&mut ctx, &def)?
    };
    model.origin.imported = true;
    if let Some(p) = problem {
        let mut ctx = Ctx {
            file: &p.name,
            warnings: &mut warnings,
            findings: &mut findings,
        };
        let def = single_define(&ctx, &p.text)?;
        let parsed = problem::parse_problem_form(&mut ctx, &def, &model.domain)?;
        set_problem(&mut model, &mut ctx, parsed);
    }
    model.origin.findings = findings;
    Ok(Imported { model, warnings })
}

/// Imports a domain file alone.
pub fn parse_domain(domain: &Source) -> Result<Imported, PddlError> {
    import(domain, None)
}

/// Imports a problem file for an already imported domain: returns the domain with its problem
/// replaced (and constants promoted, see [`import`]).
pub fn parse_problem(domain: &Model, problem: &Source) -> Result<Imported, PddlError> {
    let mut warnings = Vec::new();
    let mut findings = Vec::new();
    let mut model = domain.clone();
    model.origin.imported = true;
    let mut ctx = Ctx {
        file: &problem.name,
        warnings: &mut warnings,
        findings: &mut findings,
    };
    let def = single_define(&ctx, &problem.text)?;
    let parsed = problem::parse_problem_form(&mut ctx, &def, &model.domain)?;
    set_problem(&mut model, &mut ctx, parsed);
    model.origin.findings = findings;
    Ok(Imported { model, warnings })
}

fn set_problem(model: &mut Model, ctx: &mut Ctx, parsed: problem::ParsedProblem) {
    model.problem = parsed.problem;
    model.problem.goal_formulas = parsed.goal;
    model.problem.numeric_init = parsed.numeric_init;
    model.problem.minimize_total_cost = parsed.minimize_total_cost;
    promote_constants(ctx, model, &parsed.object_pos);
}

/// The file's one top-level `(define ...)`.
fn single_define(ctx: &Ctx, text: &str) -> Result<Sexp, PddlError> {
    let mut top = sexpr::read_all(ctx.file, text)?.into_iter();
    let Some(def) = top.next() else {
        return Err(PddlError::syntax(
            ctx.loc(error::Pos { line: 1, col: 1 }),
            "`(define ...)`",
            "end of file",
        ));
    };
    // Old IPC files open with `(in-package "PDDL")`; any form before the `(define ...)` is named
    // where it is, with what to do, rather than reported against the `(define ...)` after it.
    if def.list().and_then(|l| l.first()).and_then(Sexp::atom) != Some("define") {
        return Err(ctx.expected(
            &def,
            "`(define ...)` as the file's first form (remove what comes before it, \
             such as an old IPC file's `(in-package ...)`)",
        ));
    }
    if let Some(extra) = top.next() {
        return Err(ctx.expected(&extra, "end of file after the `(define ...)`"));
    }
    Ok(def)
}

/// Names the domain's actions use as constants without declaring them (tyreworld's `wrench`, `jack`,
/// `pump`): when the problem declares them as objects, they move to the domain's constants.
fn promote_constants(ctx: &mut Ctx, m: &mut Model, object_pos: &[error::Pos]) {
    // Sets, not scans: linear in the objects, constants and arguments.
    let constants: HashSet<&str> = m.constants.iter().map(|c| c.name.as_str()).collect();
    let mut used: HashSet<&str> = HashSet::new();
    for a in &m.actions {
        let params: HashSet<&str> = a.params.iter().map(|p| p.name.as_str()).collect();
        let lits = a.preconditions.iter().chain(&a.effects);
        for arg in lits.flat_map(|l: &Literal| &l.args) {
            if !params.contains(arg.as_str()) && !constants.contains(arg.as_str()) {
                used.insert(arg);
            }
        }
    }
    if used.is_empty() {
        return;
    }
    let used: HashSet<String> = used.into_iter().map(str::to_string).collect();
    let mut constants: HashSet<String> = m.constants.iter().map(|c| c.name.clone()).collect();
    let mut kept = Vec::new();
    for (i, o) in std::mem::take(&mut m.problem.objects)
        .into_iter()
        .enumerate()
    {
        if used.contains(&o.name) && !constants.contains(&o.name) {
            constants.insert(o.name.clone());
            let pos = object_pos.get(i).copied().unwrap_or_default();
            let finding = crate::diagnostic::Diagnostic::new(
                crate::diagnostic::Code::UndeclaredConstant,
                format!("/constants/{}", m.constants.len()),
                format!(
                    "The domain's actions use '{}', which only the problem declares (an object at {}), as a constant; the import moved it to the domain's constants, but Fast Downward refuses the files as they are.",
                    o.name,
                    ctx.loc(pos)
                ),
                format!(
                    "Declare '{}' among the domain's constants, `(:constants {} - {})`, and remove it from the problem's objects.",
                    o.name,
                    o.name,
                    o.ty_or_object().to_lowercase()
                ),
            );
            ctx.fault(
                pos,
                format!(
                    "object `{}` is used by the domain's actions as a constant; moved to the domain's constants",
                    o.name
                ),
                finding,
            );
            m.constants.push(o);
        } else {
            kept.push(o);
        }
    }
    m.problem.objects = kept;
}
