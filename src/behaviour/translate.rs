//! The two tasks a comparison runs: one problem (the reference's when given, else the candidate's
//! own) put into the other side's vocabulary through the alignment, and the maps between the two
//! vocabularies' steps and atoms.

use super::align::{Alignment, Side, Unaligned};
use super::goal_formula::{translate_goal, Missing};
use super::order::{both_ways, placed, Orders};
use crate::model::{Literal, Model, ObjectDecl, EQUALITY, OBJECT};
use std::collections::{BTreeMap, HashMap};

/// Both sides of a comparison, on one problem.
#[derive(Debug)]
pub struct Sides {
    pub candidate: Model,
    pub reference: Model,
    /// Whose problem both run on.
    pub problem_of: Side,
    /// Every object of the problem: candidate name to reference name.
    pub objects: BTreeMap<String, String>,
    /// Aligned actions and predicates, candidate name to reference name, and back.
    pub actions: HashMap<String, String>,
    pub actions_back: HashMap<String, String>,
    pub predicates: HashMap<String, String>,
    pub predicates_back: HashMap<String, String>,
    /// The argument orders of the aligned actions and predicates whose arguments the reference
    /// takes in another order: per candidate name, where each argument goes among the
    /// reference's; `*_back` per reference name, the other way.
    pub action_orders: Orders,
    pub action_orders_back: Orders,
    pub predicate_orders: Orders,
    pub predicate_orders_back: Orders,
}

impl Sides {
    /// The maps that put `from`'s predicates into the other vocabulary: names and orders.
    pub fn predicates_from(&self, from: Side) -> (&HashMap<String, String>, &Orders) {
        match from {
            Side::Candidate => (&self.predicates, &self.predicate_orders),
            Side::Reference => (&self.predicates_back, &self.predicate_orders_back),
        }
    }

    /// The maps that put `from`'s actions into the other vocabulary: names and orders.
    pub fn actions_from(&self, from: Side) -> (&HashMap<String, String>, &Orders) {
        match from {
            Side::Candidate => (&self.actions, &self.action_orders),
            Side::Reference => (&self.actions_back, &self.action_orders_back),
        }
    }
}

fn unaligned(kind: &'static str, side: Side, name: &str, why: String) -> Unaligned {
    Unaligned {
        kind,
        side,
        name: name.to_string(),
        why,
    }
}

/// One problem's literals in the other vocabulary, each predicate's arguments in its order there;
/// a predicate aligned to nothing is left out.
fn literals(
    lits: &[Literal],
    (preds, orders): (&HashMap<String, String>, &Orders),
    objs: &BTreeMap<String, String>,
) -> Vec<Literal> {
    lits.iter()
        .filter_map(|l| {
            let predicate = if l.predicate == EQUALITY {
                l.predicate.clone()
            } else {
                preds.get(&l.predicate)?.clone()
            };
            let args: Vec<String> = l
                .args
                .iter()
                .map(|a| objs.get(a).cloned().unwrap_or_else(|| a.clone()))
                .collect();
            Some(Literal {
                negated: l.negated,
                args: placed(&args, orders.get(&l.predicate)),
                predicate,
            })
        })
        .collect()
}

/// Puts `from`'s problem into `into`'s vocabulary: `objs` maps every object of `from`'s problem
/// (and its constants) to its name in `into`, `ty` gives each its type there, `var_ty` the type
/// there of a quantified variable's type in a goal formula, `preds` the names and argument orders
/// there of `from`'s predicates.
#[allow(clippy::too_many_arguments)]
fn translate(
    from: &Model,
    into: &Model,
    objs: &BTreeMap<String, String>,
    ty: impl Fn(&str, &str) -> Result<String, Unaligned>,
    var_ty: &dyn Fn(&str) -> Option<String>,
    preds: (&HashMap<String, String>, &Orders),
    into_side: Side,
    bad: &mut Vec<Unaligned>,
) -> Model {
    let mut m = into.clone();
    let constants: Vec<&str> = into.constants.iter().map(|c| c.name.as_str()).collect();
    let mut objects = Vec::new();
    for o in from.constants.iter().chain(&from.problem.objects) {
        let name = objs[&o.name].clone();
        if constants.contains(&name.as_str()) || objects.iter().any(|x: &ObjectDecl| x.name == name)
        {
            continue;
        }
        match ty(&o.name, o.ty_or_object()) {
            Ok(t) => objects.push(ObjectDecl {
                name,
                ty: (t != OBJECT).then_some(t),
            }),
            Err(u) => bad.push(u),
        }
    }
    let images: Vec<&String> = objs.values().collect();
    for c in &into.constants {
        if !images.contains(&&c.name) {
            bad.push(unaligned(
                "object",
                into_side,
                &c.name,
                "a constant of its domain that no object of the problem is aligned to".into(),
            ));
        }
    }
    let mut goal_formulas = Vec::new();
    for f in &from.problem.goal_formulas {
        match translate_goal(f, preds, objs, var_ty) {
            Ok(g) => goal_formulas.push(g),
            Err(Missing::Predicate(p)) => bad.push(unaligned(
                "goal",
                into_side.other(),
                &p,
                format!(
                    "a predicate the goal's formula uses, with no counterpart in the {}",
                    into_side.word()
                ),
            )),
            Err(Missing::Type(t)) => bad.push(unaligned(
                "goal",
                into_side.other(),
                &t,
                format!(
                    "a type the goal's formula quantifies over, with no counterpart in the {}",
                    into_side.word()
                ),
            )),
        }
    }
    m.problem = crate::model::Problem {
        name: from.problem.name.clone(),
        objects,
        init: literals(&from.problem.init, preds, objs),
        goal: literals(&from.problem.goal, preds, objs),
        goal_formulas,
        numeric_init: from
            .problem
            .numeric_init
            .iter()
            .map(|f| crate::model::NumericFact {
                function: f.function.clone(),
                args: f
                    .args
                    .iter()
                    .map(|a| objs.get(a).cloned().unwrap_or_else(|| a.clone()))
                    .collect(),
                value: f.value,
            })
            .collect(),
        minimize_total_cost: from.problem.minimize_total_cost,
    };
    m
}

impl Side {
    pub fn other(self) -> Side {
        match self {
            Side::Candidate => Side::Reference,
            Side::Reference => Side::Candidate,
        }
    }
}

/// A reference type's candidate counterpart: the one candidate type aligned to it (`OBJECT` only
/// when no other is). `Err(true)`: none is, `Err(false)`: more than one.
fn type_back(a: &Alignment, rt: &str) -> Result<String, bool> {
    let mut from: Vec<&String> = a
        .types
        .iter()
        .filter(|(_, v)| v.as_deref() == Some(rt))
        .map(|(k, _)| k)
        .collect();
    if from.len() > 1 {
        from.retain(|t| *t != OBJECT);
    }
    match from[..] {
        [t] => Ok(t.clone()),
        _ => Err(from.is_empty()),
    }
}

fn pairs(map: &BTreeMap<String, Option<String>>) -> HashMap<String, String> {
    map.iter()
        .filter_map(|(k, v)| Some((k.clone(), v.clone()?)))
        .collect()
}

fn back(map: &HashMap<String, String>) -> HashMap<String, String> {
    map.iter().map(|(k, v)| (v.clone(), k.clone())).collect()
}

/// Builds both sides: on `r`'s problem when `r_has_problem`, else on `c`'s. `Err` names what the
/// problem needs and the alignment does not give.
pub fn sides(
    c: &Model,
    r: &Model,
    r_has_problem: bool,
    a: &Alignment,
) -> Result<Sides, Vec<Unaligned>> {
    let predicates = pairs(&a.predicates);
    let predicates_back = back(&predicates);
    let actions = pairs(&a.actions);
    let actions_back = back(&actions);
    let (predicate_orders, predicate_orders_back) =
        both_ways(&a.parameters.predicates, &predicates);
    let (action_orders, action_orders_back) = both_ways(&a.parameters.actions, &actions);
    let mut bad = Vec::new();
    let object_pairs = pairs(&a.objects);
    let (candidate, reference, objects, problem_of) = if r_has_problem {
        // The reference's objects named as their candidate counterparts, else as they are.
        let to_c = back(&object_pairs);
        let from_r: BTreeMap<String, String> = r
            .constants
            .iter()
            .chain(&r.problem.objects)
            .map(|o| {
                let n = to_c.get(&o.name).cloned().unwrap_or_else(|| o.name.clone());
                (o.name.clone(), n)
            })
            .collect();
        let c_types: HashMap<&str, &str> = c
            .constants
            .iter()
            .chain(&c.problem.objects)
            .map(|o| (o.name.as_str(), o.ty_or_object()))
            .collect();
        let ty = |name: &str, rt: &str| -> Result<String, Unaligned> {
            if let Some(t) = to_c.get(name).and_then(|n| c_types.get(n.as_str())) {
                return Ok(t.to_string());
            }
            type_back(a, rt).map_err(|none| {
                unaligned(
                    "type",
                    Side::Reference,
                    rt,
                    format!(
                        "object {name} is of this type, and {} candidate type is aligned to it",
                        if none { "no" } else { "more than one" }
                    ),
                )
            })
        };
        let var_ty = |rt: &str| type_back(a, rt).ok();
        let cand = translate(
            r,
            c,
            &from_r,
            ty,
            &var_ty,
            (&predicates_back, &predicate_orders_back),
            Side::Candidate,
            &mut bad,
        );
        let objects = from_r.into_iter().map(|(rn, cn)| (cn, rn)).collect();
        (cand, r.clone(), objects, Side::Reference)
    } else {
        let from_c: BTreeMap<String, String> = c
            .constants
            .iter()
            .chain(&c.problem.objects)
            .map(|o| {
                let n = object_pairs
                    .get(&o.name)
                    .cloned()
                    .unwrap_or_else(|| o.name.clone());
                (o.name.clone(), n)
            })
            .collect();
        let ty = |name: &str, ct: &str| -> Result<String, Unaligned> {
            match a.types.get(ct) {
                Some(Some(t)) => Ok(t.clone()),
                _ if ct == OBJECT => Ok(OBJECT.into()),
                _ => Err(unaligned(
                    "type",
                    Side::Candidate,
                    ct,
                    format!(
                        "object {name} is of this type, and it is aligned to no reference type"
                    ),
                )),
            }
        };
        let var_ty = |ct: &str| -> Option<String> {
            match a.types.get(ct) {
                Some(Some(t)) => Some(t.clone()),
                _ if ct == OBJECT => Some(OBJECT.into()),
                _ => None,
            }
        };
        let refm = translate(
            c,
            r,
            &from_c,
            ty,
            &var_ty,
            (&predicates, &predicate_orders),
            Side::Reference,
            &mut bad,
        );
        (c.clone(), refm, from_c, Side::Candidate)
    };
    let mut seen: HashMap<&String, &String> = HashMap::new();
    for (cn, rn) in &objects {
        if let Some(other) = seen.insert(rn, cn) {
            bad.push(unaligned(
                "object",
                Side::Reference,
                rn,
                format!("both {other} and {cn} of the candidate are aligned to it"),
            ));
        }
    }
    if !bad.is_empty() {
        return Err(bad);
    }
    Ok(Sides {
        candidate,
        reference,
        problem_of,
        objects,
        actions,
        actions_back,
        predicates,
        predicates_back,
        action_orders,
        action_orders_back,
        predicate_orders,
        predicate_orders_back,
    })
}
