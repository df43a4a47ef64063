//! Reads a PDDL problem file into the model's problem: objects, initial state and goal.

use super::domain::{define_header, requirements};
use super::error::{PddlError, Pos};
use super::forms::{model_types, typed_list, Ctx, Items, ListKind, Scope};
use super::formula::{condition, whole_number};
use super::sexpr::Sexp;
use crate::model::formula::{Formula, NumericFact};
use crate::model::{ObjectDecl, Problem};

/// A problem plus the position of each object's declaration (for later warnings), and its parts
/// beyond STRIPS (they go into the model's `adl`).
pub struct ParsedProblem {
    pub problem: Problem,
    pub object_pos: Vec<Pos>,
    pub goal: Vec<Formula>,
    pub numeric_init: Vec<NumericFact>,
    pub minimize_total_cost: bool,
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
        goal: Vec::new(),
        numeric_init: Vec::new(),
        minimize_total_cost: false,
    };
    let scope = Scope { params: None };
    while let Some(section) = it.next() {
        let mut s = Items::of(ctx, section, "a problem section `(:...)`")?;
        let (key, key_pos) = s.need_atom(ctx, "a section keyword such as `:init`")?;
        match key {
            ":domain" => {
                let (d, dpos) = s.need_atom(ctx, "the domain name")?;
                s.finish(ctx, "`)` after the domain name")?;
                if d != domain {
                    let finding = crate::diagnostic::Diagnostic::new(
                        crate::diagnostic::Code::DomainMismatch,
                        "/problem",
                        format!(
                            "The problem file names the domain '{d}' ({}), but the domain file defines '{domain}': Fast Downward refuses such a pair.",
                            ctx.loc(dpos)
                        ),
                        format!(
                            "Write `(:domain {domain})` in the problem file (or give the domain the name '{d}') and import the files again."
                        ),
                    );
                    ctx.fault(
                        dpos,
                        format!("the problem is for domain `{d}`, but the domain is `{domain}`"),
                        finding,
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
                    init_fact(ctx, &scope, fact, &mut out)?;
                }
            }
            ":goal" => {
                let g = s.need(ctx, "a goal formula")?;
                s.finish(ctx, "`)` after the goal formula")?;
                condition(ctx, &scope, g, &mut out.problem.goal, &mut out.goal)?;
            }
            ":metric" => {
                let total_cost = |n: &Sexp| {
                    n.list()
                        .is_some_and(|l| l.len() == 1 && l[0].atom() == Some("total-cost"))
                };
                match s.rest() {
                    [dir, f] if dir.atom() == Some("minimize") && total_cost(f) => {
                        out.minimize_total_cost = true;
                    }
                    _ => {
                        return Err(ctx.unsupported(
                            section,
                            ":metric",
                            "only `(:metric minimize (total-cost))` is supported",
                        ))
                    }
                }
            }
            ":constraints" => return Err(ctx.constraints_unsupported(section)),
            _ => {
                return Err(PddlError::syntax(
                    ctx.loc(key_pos),
                    "a problem section (`:domain`, `:requirements`, `:objects`, `:init`, `:goal` or `:metric`)",
                    format!("`{key}`"),
                ))
            }
        }
    }
    Ok(out)
}

/// One `:init` entry: an atom; `(= (f ...) N)` a numeric value; `(not atom)` is dropped
/// (the initial state is closed-world: an atom not listed is false).
fn init_fact(
    ctx: &mut Ctx,
    scope: &Scope,
    fact: &Sexp,
    out: &mut ParsedProblem,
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
            let mut f = Items::of(ctx, &rest[1], "a function term `(f ...)`")?;
            let (function, _) = f.need_atom(ctx, "a function name")?;
            let args = f
                .rest()
                .iter()
                .map(|t| scope.term(ctx, t))
                .collect::<Result<_, _>>()?;
            let text = rest[2].atom().unwrap_or_default();
            out.numeric_init.push(NumericFact {
                function: function.to_string(),
                args,
                value: whole_number(ctx, &rest[2], text)?,
            });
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
            let mut forms = Vec::new();
            condition(ctx, scope, fact, &mut lits, &mut forms)?;
            if lits.is_empty() || !forms.is_empty() {
                return Err(ctx.expected(fact, "an atom `(predicate ...)` in `:init`"));
            }
            out.problem.init.extend(lits);
            Ok(())
        }
    }
}
