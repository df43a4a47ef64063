//! Reads PDDL conditions and effects into the model: plain literals into the STRIPS lists, every
//! other conjunct (`or`, `not` of a compound, `imply`, `exists`, `forall`, `forall`/`when` effects)
//! into the action's formula preconditions and compound effects (the goal's formulas into the
//! problem's), action costs into the action's cost; and the
//! `:derived` and `:functions` sections. Numeric conditions and numeric effects other than
//! `(increase (total-cost) ...)` stay refused with the feature named.

use super::error::PddlError;
use super::forms::{atom_formula, is_name, model_types, typed_list, Ctx, Items, ListKind, Scope};
use super::sexpr::Sexp;
use crate::model::formula::{Cost, Derived, Effect, Formula, FunctionDecl};
use crate::model::{Literal, Param, EQUALITY};

/// The model writes variables without `?`: a quantified `?egg` whose body also names the constant
/// or object `egg` (pizza-overcooked's goals) is renamed to a fresh `egg_N`, with a warning.
/// Returns the variables and the body to read (rewritten when a variable was renamed).
fn unclash<'s>(
    ctx: &mut Ctx,
    scope: &Scope,
    mut ps: Vec<Param>,
    body: &'s Sexp,
) -> (Vec<Param>, std::borrow::Cow<'s, Sexp>) {
    let mut body = std::borrow::Cow::Borrowed(body);
    for p in &mut ps {
        if !names_atom(&body, &p.name) {
            continue;
        }
        let taken = |n: &str| {
            names_atom(&body, n)
                || names_atom(&body, &format!("?{n}"))
                || scope.params.is_some_and(|s| s.iter().any(|x| x == n))
        };
        let fresh = (2..)
            .map(|k| format!("{}_{k}", p.name))
            .find(|n| !taken(n))
            .unwrap_or_default();
        ctx.warn(
            body.pos(),
            format!(
                "the variable `?{}` is renamed `?{fresh}`: its name is also used for a constant or object",
                p.name
            ),
        );
        body =
            std::borrow::Cow::Owned(rename(&body, &format!("?{}", p.name), &format!("?{fresh}")));
        p.name = fresh;
    }
    (ps, body)
}

fn names_atom(node: &Sexp, name: &str) -> bool {
    match node {
        Sexp::Atom { text, .. } => text == name,
        Sexp::List { items, .. } => items.iter().any(|i| names_atom(i, name)),
    }
}

fn rename(node: &Sexp, from: &str, to: &str) -> Sexp {
    match node {
        Sexp::Atom { text, pos } if text == from => Sexp::Atom {
            text: to.to_string(),
            pos: *pos,
        },
        Sexp::Atom { .. } => node.clone(),
        Sexp::List { items, pos, end } => Sexp::List {
            items: items.iter().map(|i| rename(i, from, to)).collect(),
            pos: *pos,
            end: *end,
        },
    }
}

/// The variables of `(forall (?x - t) ...)` / `(exists ...)`, and the scope of its body.
fn quantified(ctx: &Ctx, node: &Sexp, vars: &Sexp) -> Result<Vec<Param>, PddlError> {
    let mut it = Items::of(ctx, vars, "a variable list `(?x - type ...)`")?;
    let ps: Vec<Param> = typed_list(ctx, &mut it, ListKind::Variables)?
        .into_iter()
        .map(|t| Param {
            types: model_types(&t.types),
            name: t.name,
        })
        .collect();
    if ps.is_empty() {
        return Err(ctx.expected(vars, "at least one variable `?x` to quantify"));
    }
    let _ = node;
    Ok(ps)
}

fn inner_scope(scope: &Scope, ps: &[Param]) -> Vec<String> {
    let mut names: Vec<String> = scope.params.map(<[String]>::to_vec).unwrap_or_default();
    names.extend(ps.iter().map(|p| p.name.clone()));
    names
}

/// A condition formula, in the model's canonical form (`not` of a literal is a negated literal).
pub fn formula(ctx: &mut Ctx, scope: &Scope, node: &Sexp) -> Result<Formula, PddlError> {
    let items = match node {
        Sexp::List { items, .. } => items,
        Sexp::Atom { .. } => return Err(ctx.expected(node, "a condition `(...)`")),
    };
    let Some(head) = items.first() else {
        return Ok(Formula::And(Vec::new())); // `()`: no condition
    };
    let Some(head) = head.atom() else {
        return Err(ctx.expected(&items[0], "a predicate name or `and`/`not`"));
    };
    let rest = &items[1..];
    let all = |ctx: &mut Ctx, rest: &[Sexp]| -> Result<Vec<Formula>, PddlError> {
        rest.iter().map(|c| formula(ctx, scope, c)).collect()
    };
    match head {
        "and" => Ok(Formula::And(all(ctx, rest)?)),
        "or" => Ok(Formula::Or(all(ctx, rest)?)),
        "not" => {
            let [inner] = rest else {
                return Err(ctx.expected(node, "`(not FORMULA)` with exactly one formula"));
            };
            Ok(formula(ctx, scope, inner)?.negate())
        }
        "imply" => {
            let [a, b] = rest else {
                return Err(
                    ctx.expected(node, "`(imply FORMULA FORMULA)` with exactly two formulas")
                );
            };
            Ok(Formula::Imply(
                Box::new(formula(ctx, scope, a)?),
                Box::new(formula(ctx, scope, b)?),
            ))
        }
        "exists" | "forall" => {
            let [vars, body] = rest else {
                return Err(ctx.expected(node, format!("`({head} (?x - type ...) FORMULA)`")));
            };
            let ps = quantified(ctx, node, vars)?;
            let (ps, body) = unclash(ctx, scope, ps, body);
            let names = inner_scope(scope, &ps);
            let inner = Scope {
                params: Some(&names),
            };
            let body = Box::new(formula(ctx, &inner, &body)?);
            Ok(if head == "exists" {
                Formula::Exists(ps, body)
            } else {
                Formula::Forall(ps, body)
            })
        }
        "<" | ">" | "<=" | ">=" => Err(ctx.unsupported(
            node,
            head,
            "numeric comparisons (numeric fluents) are not supported",
        )),
        "=" => {
            if rest.iter().any(|t| t.list().is_some()) {
                return Err(ctx.unsupported(
                    node,
                    "=",
                    "numeric comparisons (numeric fluents) are not supported",
                ));
            }
            let [a, b] = rest else {
                return Err(ctx.expected(node, "`(= TERM TERM)` with exactly two terms"));
            };
            Ok(Formula::Lit(Literal {
                negated: false,
                predicate: EQUALITY.to_string(),
                args: vec![scope.term(ctx, a)?, scope.term(ctx, b)?],
            }))
        }
        "when" => Err(ctx.expected(node, "a condition (`when` is an effect)")),
        _ => {
            let (predicate, args) = atom_formula(ctx, scope, node, "an atom")?;
            Ok(Formula::Lit(Literal {
                negated: false,
                predicate,
                args,
            }))
        }
    }
}

/// A precondition or goal: its top-level conjuncts, plain literals into `lits`, the rest into
/// `forms` (nested `and`s at the top are flattened, as before).
pub fn condition(
    ctx: &mut Ctx,
    scope: &Scope,
    node: &Sexp,
    lits: &mut Vec<Literal>,
    forms: &mut Vec<Formula>,
) -> Result<(), PddlError> {
    split(formula(ctx, scope, node)?, lits, forms);
    Ok(())
}

fn split(f: Formula, lits: &mut Vec<Literal>, forms: &mut Vec<Formula>) {
    match f {
        Formula::Lit(l) => lits.push(l),
        Formula::And(v) => v.into_iter().for_each(|g| split(g, lits, forms)),
        other => forms.push(other),
    }
}

/// What an action's effect holds beyond its literals.
#[derive(Default)]
pub struct EffectParts {
    pub effects: Vec<Effect>,
    pub cost: Option<Cost>,
}

/// The declared numeric functions (cost amounts must name one).
pub struct Functions<'f>(pub &'f [FunctionDecl]);

/// An action's effect: top-level literals into `lits`; `forall`, `when` into `parts.effects`;
/// `(increase (total-cost) AMOUNT)` into `parts.cost`.
pub fn effect(
    ctx: &mut Ctx,
    scope: &Scope,
    funcs: &Functions,
    node: &Sexp,
    lits: &mut Vec<Literal>,
    parts: &mut EffectParts,
) -> Result<(), PddlError> {
    if let Some(items) = node.list() {
        match items.first().and_then(Sexp::atom) {
            Some("and") => {
                for e in &items[1..] {
                    effect(ctx, scope, funcs, e, lits, parts)?;
                }
                return Ok(());
            }
            Some("increase") => {
                let cost = cost_effect(ctx, scope, funcs, node, &items[1..])?;
                if parts.cost.is_some() {
                    return Err(ctx.unsupported(
                        node,
                        "several cost effects",
                        "an action may increase `(total-cost)` once; add the amounts",
                    ));
                }
                parts.cost = Some(cost);
                return Ok(());
            }
            _ => {}
        }
    }
    match inner_effect(ctx, scope, node)? {
        Effect::Lit(l) => lits.push(l),
        Effect::And(v) if v.is_empty() => {}
        e => parts.effects.push(e),
    }
    Ok(())
}

/// An effect below the top level (inside `forall` or `when`), or a top-level one that is not a cost.
fn inner_effect(ctx: &mut Ctx, scope: &Scope, node: &Sexp) -> Result<Effect, PddlError> {
    let items = match node {
        Sexp::List { items, .. } => items,
        Sexp::Atom { .. } => return Err(ctx.expected(node, "an effect `(...)`")),
    };
    let Some(head) = items.first() else {
        return Ok(Effect::And(Vec::new()));
    };
    let Some(head) = head.atom() else {
        return Err(ctx.expected(&items[0], "a predicate name or `and`/`not`"));
    };
    let rest = &items[1..];
    match head {
        "and" => {
            let mut v = Vec::with_capacity(rest.len());
            for e in rest {
                v.push(inner_effect(ctx, scope, e)?);
            }
            Ok(Effect::And(v))
        }
        "not" => {
            let [inner] = rest else {
                return Err(ctx.expected(node, "`(not ATOM)` with exactly one atom"));
            };
            let is_atom = inner
                .list()
                .and_then(|l| l.first())
                .and_then(Sexp::atom)
                .is_some_and(|h| is_name(h) && !is_keyword(h));
            if !is_atom {
                return Err(ctx.expected(inner, "an atom `(predicate ...)` inside `not`"));
            }
            let (predicate, args) = atom_formula(ctx, scope, inner, "an atom")?;
            Ok(Effect::Lit(Literal {
                negated: true,
                predicate,
                args,
            }))
        }
        "forall" => {
            let [vars, body] = rest else {
                return Err(ctx.expected(node, "`(forall (?x - type ...) EFFECT)`"));
            };
            let ps = quantified(ctx, node, vars)?;
            let (ps, body) = unclash(ctx, scope, ps, body);
            let names = inner_scope(scope, &ps);
            let inner = Scope {
                params: Some(&names),
            };
            Ok(Effect::Forall(
                ps,
                Box::new(inner_effect(ctx, &inner, &body)?),
            ))
        }
        "when" => {
            let [cond, body] = rest else {
                return Err(ctx.expected(node, "`(when CONDITION EFFECT)`"));
            };
            Ok(Effect::When(
                formula(ctx, scope, cond)?,
                Box::new(inner_effect(ctx, scope, body)?),
            ))
        }
        "increase" => Err(ctx.unsupported(
            node,
            "conditional action costs",
            "`(increase (total-cost) ...)` is supported only at the top of an action's effect",
        )),
        "decrease" | "assign" | "scale-up" | "scale-down" => Err(ctx.unsupported(
            node,
            head,
            "numeric fluents are not supported (only `(increase (total-cost) ...)`)",
        )),
        "=" | "or" | "exists" | "imply" => Err(ctx.expected(node, "an effect")),
        _ => {
            let (predicate, args) = atom_formula(ctx, scope, node, "an atom")?;
            Ok(Effect::Lit(Literal {
                negated: false,
                predicate,
                args,
            }))
        }
    }
}

fn is_keyword(h: &str) -> bool {
    matches!(
        h,
        "and" | "or" | "not" | "imply" | "exists" | "forall" | "when" | "increase" | "decrease"
    )
}

/// A whole number as Fast Downward takes action costs and numeric initial values.
pub fn whole_number(ctx: &Ctx, node: &Sexp, text: &str) -> Result<u64, PddlError> {
    text.parse::<u64>().map_err(|_| {
        ctx.unsupported(
            node,
            "non-integer action costs",
            &format!("`{text}`: action costs must be whole numbers of at least 0 (as Fast Downward requires)"),
        )
    })
}

/// `(increase (total-cost) AMOUNT)` where AMOUNT is a number or a declared function term.
fn cost_effect(
    ctx: &Ctx,
    scope: &Scope,
    funcs: &Functions,
    node: &Sexp,
    args: &[Sexp],
) -> Result<Cost, PddlError> {
    let numeric = |n: &Sexp| {
        ctx.unsupported(
            n,
            "numeric fluents",
            "only `(increase (total-cost) AMOUNT)` (action costs) is supported",
        )
    };
    let [target, amount] = args else {
        return Err(ctx.expected(node, "`(increase (total-cost) AMOUNT)`"));
    };
    let is_total_cost = target
        .list()
        .is_some_and(|l| l.len() == 1 && l[0].atom() == Some("total-cost"));
    if !is_total_cost {
        return Err(numeric(target));
    }
    match amount {
        Sexp::Atom { text, .. } if text.parse::<f64>().is_ok() => {
            Ok(Cost::Number(whole_number(ctx, amount, text)?))
        }
        Sexp::List { items, .. } => match items.first().and_then(Sexp::atom) {
            Some(f) if f != "total-cost" && funcs.0.iter().any(|d| d.name == f) => {
                let args = items[1..]
                    .iter()
                    .map(|t| scope.term(ctx, t))
                    .collect::<Result<_, _>>()?;
                Ok(Cost::Term {
                    function: f.to_string(),
                    args,
                })
            }
            _ => Err(numeric(amount)),
        },
        Sexp::Atom { .. } => Err(numeric(amount)),
    }
}

/// `(:functions (total-cost) - number (f ?x - t) ...)`: every function but `total-cost` (implicit
/// in the model), in order.
pub fn functions(ctx: &Ctx, s: &mut Items, out: &mut Vec<FunctionDecl>) -> Result<(), PddlError> {
    while let Some(f) = s.next() {
        if f.atom() == Some("-") {
            let (ty, tpos) = s.need_atom(ctx, "`number` after `-`")?;
            if ty != "number" {
                return Err(PddlError::unsupported(
                    ctx.loc(tpos),
                    "object fluents",
                    format!("functions of type `{ty}` are not supported (only `number`)"),
                ));
            }
            continue;
        }
        let mut fi = Items::of(ctx, f, "a function declaration `(name ...)`")?;
        let (name, pos) = fi.need_atom(ctx, "a function name")?;
        if !is_name(name) {
            return Err(PddlError::syntax(
                ctx.loc(pos),
                "a function name",
                format!("`{name}`"),
            ));
        }
        let params = typed_list(ctx, &mut fi, ListKind::Variables)?
            .into_iter()
            .map(|t| Param {
                types: model_types(&t.types),
                name: t.name,
            })
            .collect();
        if name != "total-cost" {
            out.push(FunctionDecl {
                name: name.to_string(),
                params,
            });
        }
    }
    Ok(())
}

/// `(:derived (name ?x - t ...) FORMULA)`, after the keyword.
pub fn derived(ctx: &mut Ctx, s: &mut Items) -> Result<Derived, PddlError> {
    let head = s.need(ctx, "the derived predicate `(name ?x - type ...)`")?;
    let mut h = Items::of(ctx, head, "the derived predicate `(name ?x - type ...)`")?;
    let (name, pos) = h.need_atom(ctx, "a predicate name")?;
    if !is_name(name) || name == "=" {
        return Err(PddlError::syntax(
            ctx.loc(pos),
            "a predicate name",
            format!("`{name}`"),
        ));
    }
    let params: Vec<Param> = typed_list(ctx, &mut h, ListKind::Variables)?
        .into_iter()
        .map(|t| Param {
            types: model_types(&t.types),
            name: t.name,
        })
        .collect();
    let body = s.need(ctx, "the derived predicate's formula")?;
    s.finish(ctx, "`)` after the derived predicate's formula")?;
    let names: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
    let scope = Scope {
        params: Some(&names),
    };
    Ok(Derived {
        name: name.to_string(),
        params,
        formula: formula(ctx, &scope, body)?,
    })
}
