//! Reads a PDDL problem file into the model's problem: objects, initial state and goal.

use super::domain::{define_header, requirements};
use super::error::PddlError;
use super::forms::{condition, model_types, typed_list, Ctx, Items, ListKind, Scope};
use super::sexpr::{Pos, Sexp};
use crate::model::{Literal, ObjectDecl, Problem};

/// A problem plus the position of each object's declaration (for later warnings).
pub struct ParsedProblem {
    pub problem: Problem,
    pub object_pos: Vec<Pos>,
}

/// Reads `(define (problem NAME) ...)`; `domain` is the domain's name, for the `:domain` check.
pub fn parse_problem_form(
    ctx: &mut Ctx,
    def: &Sexp,
    domain: &str,
) -> Result<ParsedProblem, PddlError> {
    let (name, mut it) = define_header(ctx, def, "problem")?;
    let mut out = ParsedProblem {
        problem: Problem {
            name,
            ..Problem::default()
        },
        object_pos: Vec::new(),
    };
    let scope = Scope { params: None };
    let mut numeric_init: Option<(Pos, usize)> = None;
    while let Some(section) = it.next() {
        let mut s = Items::of(ctx, section, "a problem section `(:...)`")?;
        let (key, key_pos) = s.need_atom(ctx, "a section keyword such as `:init`")?;
        match key {
            ":domain" => {
                let (d, dpos) = s.need_atom(ctx, "the domain name")?;
                s.finish(ctx, "`)` after the domain name")?;
                if d != domain {
                    ctx.warn(
                        dpos,
                        format!("the problem is for domain `{d}`, but the domain is `{domain}`"),
                    );
                }
            }
            ":requirements" => requirements(ctx, &mut s)?,
            ":objects" => {
                for t in typed_list(ctx, &mut s, ListKind::Names)? {
                    let ty = model_types(&t.types).swap_remove(0);
                    out.problem.objects.push(ObjectDecl {
                        name: t.name,
                        ty: Some(ty),
                    });
                    out.object_pos.push(t.pos);
                }
            }
            ":init" => {
                while let Some(fact) = s.next() {
                    init_fact(ctx, &scope, fact, &mut out.problem.init, &mut numeric_init)?;
                }
            }
            ":goal" => {
                let g = s.need(ctx, "a goal formula")?;
                s.finish(ctx, "`)` after the goal formula")?;
                condition(ctx, &scope, g, &mut out.problem.goal)?;
            }
            ":metric" => ctx.warn(key_pos, "action costs are not modelled: `:metric` ignored"),
            ":constraints" => {
                return Err(ctx.unsupported(
                    section,
                    ":constraints",
                    "state-trajectory constraints are not supported",
                ))
            }
            _ => {
                return Err(super::error::PddlError::syntax(
                    ctx.loc(key_pos),
                    "a problem section (`:domain`, `:requirements`, `:objects`, `:init`, `:goal` or `:metric`)",
                    format!("`{key}`"),
                ))
            }
        }
    }
    if let Some((pos, n)) = numeric_init {
        ctx.warn(
            pos,
            format!("action costs are not modelled: {n} numeric initial value(s) ignored"),
        );
    }
    Ok(out)
}

/// One `:init` entry: an atom; `(= (f ...) N)` is counted and ignored; `(not atom)` is dropped
/// (the initial state is closed-world: an atom not listed is false).
fn init_fact(
    ctx: &mut Ctx,
    scope: &Scope,
    fact: &Sexp,
    init: &mut Vec<Literal>,
    numeric: &mut Option<(Pos, usize)>,
) -> Result<(), PddlError> {
    let items = Items::of(ctx, fact, "an atom `(predicate ...)`")?;
    match items.peek().and_then(Sexp::atom) {
        Some("=") => {
            let rest = items.rest();
            let numeric_fact = rest.len() == 3
                && rest[1].list().is_some()
                && rest[2].atom().is_some_and(|n| n.parse::<f64>().is_ok());
            if !numeric_fact {
                return Err(ctx.expected(fact, "an atom or `(= (FUNCTION ...) NUMBER)`"));
            }
            let e = numeric.get_or_insert((fact.pos(), 0));
            e.1 += 1;
            Ok(())
        }
        Some("not") => {
            ctx.warn(
                fact.pos(),
                "negative fact in `:init` dropped (atoms not listed are false)",
            );
            Ok(())
        }
        Some("and" | "or" | "forall" | "exists" | "when") => {
            Err(ctx.expected(fact, "an atom `(predicate ...)` in `:init`"))
        }
        _ => {
            let mut lits = Vec::new();
            condition(ctx, scope, fact, &mut lits)?;
            if lits.is_empty() {
                return Err(ctx.expected(fact, "an atom `(predicate ...)` in `:init`"));
            }
            init.extend(lits);
            Ok(())
        }
    }
}
