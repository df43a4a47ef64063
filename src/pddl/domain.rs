//! Reads a PDDL domain file into the model's domain half: types, constants, predicates, actions.

use super::error::{PddlError, Pos};
use super::forms::{is_name, model_type, model_types, typed_list, Ctx, Items, ListKind, Scope};
use super::formula::{self, EffectParts, Functions};
use super::sexpr::Sexp;
use crate::model::{Action, Model, ObjectDecl, Param, PredicateDecl, TypeDecl, OBJECT};
use std::collections::HashMap;

/// Reads the `(define (domain NAME) ...)` form.
pub fn parse_domain_form(ctx: &mut Ctx, def: &Sexp) -> Result<Model, PddlError> {
    let mut it = define_header(ctx, def, "domain")?;
    let mut m = Model {
        domain: it.0,
        ..Model::default()
    };
    while let Some(section) = it.1.next() {
        let mut s = Items::of(ctx, section, "a domain section `(:...)`")?;
        let (key, key_pos) = s.need_atom(ctx, "a section keyword such as `:predicates`")?;
        match key {
            ":requirements" => requirements(ctx, &mut s)?,
            ":types" => types(ctx, &mut s, &mut m.types)?,
            ":constants" => {
                for t in typed_list(ctx, &mut s, ListKind::Names)? {
                    let ty = model_types(&t.types).swap_remove(0);
                    m.constants.push(ObjectDecl {
                        name: t.name,
                        ty: Some(ty),
                    });
                }
            }
            ":predicates" => {
                while let Some(p) = s.next() {
                    m.predicates.push(predicate(ctx, p)?);
                }
            }
            ":functions" => formula::functions(ctx, &mut s, &mut m.functions)?,
            ":action" => {
                let funcs = Functions(&m.functions);
                let a = action(ctx, &mut s, &funcs)?;
                m.actions.push(a);
            }
            ":derived" => {
                let d = formula::derived(ctx, &mut s)?;
                m.derived.push(d);
            }
            ":durative-action" => {
                return Err(ctx.unsupported(
                    section,
                    ":durative-action",
                    "durative actions (temporal planning) are not supported",
                ))
            }
            ":constraints" => return Err(ctx.constraints_unsupported(section)),
            _ => {
                return Err(PddlError::syntax(
                    ctx.loc(key_pos),
                    "a domain section (`:requirements`, `:types`, `:constants`, `:predicates`, `:functions`, `:action` or `:derived`)",
                    format!("`{key}`"),
                ))
            }
        }
    }
    Ok(m)
}

/// Checks `(define (KIND NAME) ...)` and returns NAME and the remaining sections.
pub fn define_header<'s>(
    ctx: &Ctx,
    def: &'s Sexp,
    kind: &str,
) -> Result<(String, Items<'s>), PddlError> {
    let what = format!("`(define ({kind} NAME) ...)`");
    let mut it = Items::of(ctx, def, &what)?;
    let (d, pos) = it.need_atom(ctx, "`define`")?;
    if d != "define" {
        return Err(PddlError::syntax(
            ctx.loc(pos),
            "`define`",
            format!("`{d}`"),
        ));
    }
    let head = it.need(ctx, &format!("`({kind} NAME)`"))?;
    let mut h = Items::of(ctx, head, &format!("`({kind} NAME)`"))?;
    let (k, kpos) = h.need_atom(ctx, &format!("`{kind}`"))?;
    if k != kind {
        return Err(PddlError::syntax(
            ctx.loc(kpos),
            format!("`{kind}`"),
            format!("`{k}`"),
        ));
    }
    let (name, npos) = h.need_atom(ctx, &format!("the {kind} name"))?;
    if !is_name(name) {
        return Err(PddlError::syntax(
            ctx.loc(npos),
            format!("the {kind} name"),
            format!("`{name}`"),
        ));
    }
    h.finish(ctx, "`)` after the name")?;
    Ok((name.to_string(), it))
}

/// `(:requirements :strips ...)`: read and checked for form; the compiler recomputes them.
pub fn requirements(ctx: &Ctx, s: &mut Items) -> Result<(), PddlError> {
    while let Some(r) = s.next() {
        match r.atom() {
            Some(a) if a.len() > 1 && a.starts_with(':') => {}
            _ => return Err(ctx.expected(r, "a requirement such as `:strips`")),
        }
    }
    Ok(())
}

fn types(ctx: &mut Ctx, s: &mut Items, out: &mut Vec<TypeDecl>) -> Result<(), PddlError> {
    let list = typed_list(ctx, s, ListKind::Names)?;
    // Indices into `out` by name: linear in the number of types (100,000 in well under a second).
    let mut by_name: HashMap<String, Vec<usize>> = HashMap::new();
    for (i, t) in out.iter().enumerate() {
        by_name.entry(t.name.clone()).or_default().push(i);
    }
    for t in &list {
        let parent = t.types.first().map(|p| model_type(p));
        let parent = parent.filter(|p| p != OBJECT);
        if t.name == "object" {
            if parent.is_some() {
                return Err(PddlError::syntax(
                    ctx.loc(t.pos),
                    "a type other than the root `object`",
                    "`object` declared with a parent",
                ));
            }
            ctx.warn(
                t.pos,
                "`object` is the built-in root type; its declaration is ignored",
            );
            continue;
        }
        let name = model_type(&t.name);
        let same = by_name.get(&name).cloned().unwrap_or_default();
        match same.as_slice() {
            [] => {
                by_name.entry(name.clone()).or_default().push(out.len());
                out.push(TypeDecl { name, parent });
            }
            [i, ..] => {
                let prev = out[*i].parent.clone();
                if prev == parent || parent.is_none() {
                    ctx.warn(
                        t.pos,
                        format!("type `{}` is declared twice; merged", t.name),
                    );
                } else if prev.is_none() {
                    ctx.warn(
                        t.pos,
                        format!(
                            "type `{}` is declared twice (parents `object` and `{}`); merged with parent `{}`",
                            t.name,
                            t.types[0],
                            t.types[0]
                        ),
                    );
                    out[*i].parent = parent;
                } else if !same.iter().any(|&j| out[j].parent == parent) {
                    // Two different real parents: keep both, the checker reports the duplicate.
                    ctx.warn(
                        t.pos,
                        format!("type `{}` is declared again with another parent", t.name),
                    );
                    by_name.entry(name.clone()).or_default().push(out.len());
                    out.push(TypeDecl { name, parent });
                }
            }
        }
    }
    // Parents used but never declared: PDDL declares them implicitly under `object`.
    let mut first_use: HashMap<String, Pos> = HashMap::new();
    for t in &list {
        if let Some(x) = t.types.first() {
            first_use.entry(model_type(x)).or_insert(t.pos);
        }
    }
    let mut k = 0;
    while k < out.len() {
        if let Some(p) = out[k].parent.clone() {
            if !by_name.contains_key(&p) {
                let pos = first_use.get(&p).copied().unwrap_or_default();
                ctx.warn(
                    pos,
                    format!(
                        "type `{}` is used as a parent but never declared; declared under `object`",
                        p.to_lowercase()
                    ),
                );
                by_name.entry(p.clone()).or_default().push(out.len());
                out.push(TypeDecl {
                    name: p,
                    parent: None,
                });
            }
        }
        k += 1;
    }
    Ok(())
}

fn predicate(ctx: &Ctx, node: &Sexp) -> Result<PredicateDecl, PddlError> {
    let mut it = Items::of(ctx, node, "a predicate declaration `(name ?x - type ...)`")?;
    let (name, pos) = it.need_atom(ctx, "a predicate name")?;
    if !is_name(name) || name == "=" {
        return Err(PddlError::syntax(
            ctx.loc(pos),
            "a predicate name",
            format!("`{name}`"),
        ));
    }
    Ok(PredicateDecl {
        name: name.to_string(),
        params: params(ctx, &mut it)?,
    })
}

fn params(ctx: &Ctx, it: &mut Items) -> Result<Vec<Param>, PddlError> {
    Ok(typed_list(ctx, it, ListKind::Variables)?
        .into_iter()
        .map(|t| Param {
            types: model_types(&t.types),
            name: t.name,
        })
        .collect())
}

fn action(ctx: &mut Ctx, s: &mut Items, funcs: &Functions) -> Result<Action, PddlError> {
    let (name, pos) = s.need_atom(ctx, "an action name")?;
    if !is_name(name) {
        return Err(PddlError::syntax(
            ctx.loc(pos),
            "an action name",
            format!("`{name}`"),
        ));
    }
    let mut a = Action {
        name: name.to_string(),
        ..Action::default()
    };
    let mut seen: Vec<&str> = Vec::new();
    while let Some(k) = s.next() {
        let key = k.atom().unwrap_or("");
        let value = match key {
            ":parameters" | ":precondition" | ":effect" => {
                if seen.contains(&key) {
                    return Err(
                        ctx.expected(k, "each of `:parameters`, `:precondition`, `:effect` once")
                    );
                }
                seen.push(key);
                s.need(ctx, &format!("a value after `{key}`"))?
            }
            _ => return Err(ctx.expected(k, "`:parameters`, `:precondition` or `:effect`")),
        };
        let names: Vec<String> = a.params.iter().map(|p| p.name.clone()).collect();
        let scope = Scope {
            params: Some(&names),
        };
        match key {
            ":parameters" => {
                let mut p = Items::of(ctx, value, "a parameter list `(?x - type ...)`")?;
                a.params = params(ctx, &mut p)?;
            }
            ":precondition" => formula::condition(
                ctx,
                &scope,
                value,
                &mut a.preconditions,
                &mut a.precondition_formulas,
            )?,
            _ => {
                let mut parts = EffectParts::default();
                formula::effect(ctx, &scope, funcs, value, &mut a.effects, &mut parts)?;
                a.compound_effects = parts.effects;
                a.cost = parts.cost;
            }
        }
    }
    Ok(a)
}
