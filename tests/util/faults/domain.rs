//! Faults of the domain: references, types, copies.

use super::{action_literals, lit, lit_mut, picks, typo, Out};
use pddl_forge::model::{Model, ObjectDecl};

pub(super) fn references(c: &Model, out: &mut Out) {
    let lits = action_literals(c);
    for k in picks(lits.len()).into_iter().map(|i| lits[i]) {
        let l = lit(c, k).clone();
        let a = &c.actions[k.0];
        // missing-predicate: the predicate misspelled in one literal.
        if let Some(t) = typo(&l.predicate, c) {
            let mut m = c.clone();
            lit_mut(&mut m, k).predicate = t.clone();
            out.model("missing-predicate", format!("{} -> {t}", l.predicate), m);
        }
        // undeclared-parameter: an argument misspelled.
        if let Some(t) = typo(&l.args[0], c) {
            if a.params.iter().any(|p| p.name == l.args[0]) {
                let mut m = c.clone();
                lit_mut(&mut m, k).args[0] = t.clone();
                out.model("undeclared-parameter", format!("{} -> {t}", l.args[0]), m);
            }
        }
        // type-as-parameter: the argument's type written instead of it.
        if let Some(ty) = a
            .params
            .iter()
            .find(|p| p.name == l.args[0])
            .and_then(|p| p.ty())
        {
            let mut m = c.clone();
            lit_mut(&mut m, k).args[0] = ty.to_string();
            out.model("type-as-parameter", format!("{} -> {ty}", l.args[0]), m);
        }
        // predicate-mismatch: the last argument dropped.
        let mut m = c.clone();
        lit_mut(&mut m, k).args.pop();
        out.model(
            "predicate-mismatch",
            format!("{l}: last argument dropped"),
            m,
        );
    }
    // wrong-type-use: two arguments of different types swapped.
    let swaps: Vec<_> = lits
        .iter()
        .copied()
        .filter(|&k| {
            let l = lit(c, k);
            let a = &c.actions[k.0];
            let ty = |x: &str| a.params.iter().find(|p| p.name == x).and_then(|p| p.ty());
            l.args.len() >= 2 && ty(&l.args[0]).is_some() && ty(&l.args[0]) != ty(&l.args[1])
        })
        .collect();
    for &i in &picks(swaps.len()) {
        let mut m = c.clone();
        let l = lit_mut(&mut m, swaps[i]);
        l.args.swap(0, 1);
        let what = format!("{l}: first two arguments swapped");
        out.model("wrong-type-use", what, m);
    }
    // type-not-in-signature: a parameter whose type no other parameter has, removed, its uses
    // written as its type.
    for (ai, a) in c.actions.iter().enumerate() {
        let Some(p) = a.params.iter().find(|p| {
            p.ty().is_some() && a.params.iter().filter(|q| q.types == p.types).count() == 1
        }) else {
            continue;
        };
        let ty = p.ty().unwrap().to_string();
        let mut m = c.clone();
        let b = &mut m.actions[ai];
        b.params.retain(|q| q.name != p.name);
        for x in b
            .preconditions
            .iter_mut()
            .chain(&mut b.effects)
            .flat_map(|l| &mut l.args)
        {
            if *x == p.name {
                *x = ty.clone();
            }
        }
        if b.precondition_formulas.is_empty() && b.compound_effects.is_empty() && b.cost.is_none() {
            out.model(
                "type-not-in-signature",
                format!("{}: parameter {p} removed", a.name),
                m,
            );
            break;
        }
    }
    // undefined-object: an object misspelled in the initial state and in the goal.
    let p = &c.problem;
    for (goal, list) in [(false, &p.init), (true, &p.goal)] {
        let Some(i) = list.iter().position(|l| !l.args.is_empty()) else {
            continue;
        };
        let Some(t) = typo(&list[i].args[0], c) else {
            continue;
        };
        let mut m = c.clone();
        let l = if goal {
            &mut m.problem.goal[i]
        } else {
            &mut m.problem.init[i]
        };
        let what = format!("{} -> {t}", l.args[0]);
        l.args[0] = t;
        out.model("undefined-object", what, m);
    }
}

pub(super) fn types(c: &Model, out: &mut Out) {
    let typed: Vec<usize> = (0..c.predicates.len())
        .filter(|&i| c.predicates[i].params.iter().any(|p| p.ty().is_some()))
        .collect();
    for &i in &picks(typed.len()) {
        let p = &c.predicates[typed[i]];
        let k = p.params.iter().position(|q| q.ty().is_some()).unwrap();
        let ty = p.params[k].ty().unwrap();
        if let Some(t) = typo(ty, c) {
            let mut m = c.clone();
            m.predicates[typed[i]].params[k].types = vec![t.clone()];
            out.model(
                "undefined-type-in-predicate",
                format!("{p}: {ty} -> {t}"),
                m,
            );
        }
    }
    for &i in &picks(c.problem.objects.len()) {
        let o = &c.problem.objects[i];
        if let Some(t) = o.ty.as_deref().and_then(|t| typo(t, c)) {
            let mut m = c.clone();
            m.problem.objects[i].ty = Some(t.clone());
            out.model("undefined-type", format!("object {o} -> {t}"), m);
        }
    }
    if let Some(t) = c.types.first() {
        // wrong-type-form: a type written in lower case everywhere.
        let lower = t.name.to_lowercase();
        if lower != t.name && !c.types.iter().any(|x| x.name == lower) {
            let mut m = c.clone();
            rename_type(&mut m, &t.name, &lower);
            out.model("wrong-type-form", format!("{} -> {lower}", t.name), m);
        }
        // type-cycle: a type made its own parent.
        let mut m = c.clone();
        m.types[0].parent = Some(t.name.clone());
        out.model("type-cycle", format!("{} made its own parent", t.name), m);
    }
    // duplicated-type: a type with a real parent declared again under another.
    if let Some(i) = c.types.iter().position(|t| t.parent.is_some()) {
        let t = &c.types[i];
        if let Some(other) = c
            .types
            .iter()
            .find(|o| o.name != t.name && Some(&o.name) != t.parent.as_ref() && o.parent.is_none())
        {
            let mut m = c.clone();
            let mut d = t.clone();
            d.parent = Some(other.name.clone());
            m.types.push(d);
            out.model(
                "duplicated-type",
                format!("{} again under {}", t.name, other.name),
                m,
            );
        }
    }
    // untyped-parameter: a parameter's type removed.
    for &ai in &picks(c.actions.len()) {
        if let Some(k) = c.actions[ai].params.iter().position(|p| p.ty().is_some()) {
            let mut m = c.clone();
            m.actions[ai].params[k].types.clear();
            let what = format!(
                "{}: type of {} removed",
                c.actions[ai].name, c.actions[ai].params[k]
            );
            out.model("untyped-parameter", what, m);
        }
    }
}

fn rename_type(m: &mut Model, from: &str, to: &str) {
    let set = |t: &mut String| {
        if t == from {
            *t = to.to_string();
        }
    };
    for t in &mut m.types {
        set(&mut t.name);
        if let Some(p) = &mut t.parent {
            set(p);
        }
    }
    for o in m.constants.iter_mut().chain(&mut m.problem.objects) {
        if let Some(t) = &mut o.ty {
            set(t);
        }
    }
    for p in m
        .predicates
        .iter_mut()
        .flat_map(|p| &mut p.params)
        .chain(m.actions.iter_mut().flat_map(|a| &mut a.params))
    {
        p.types.iter_mut().for_each(set);
    }
    m.formula_params_mut(&mut |q| q.types.iter_mut().for_each(set));
}

pub(super) fn copies(c: &Model, out: &mut Out) {
    for &i in &picks(c.predicates.len()) {
        let mut m = c.clone();
        m.predicates.push(c.predicates[i].clone());
        out.model(
            "duplicated-predicate",
            format!("{} copied", c.predicates[i]),
            m,
        );
    }
    for &i in &picks(c.actions.len()) {
        let mut m = c.clone();
        m.actions.push(c.actions[i].clone());
        out.model(
            "duplicated-action",
            format!("{} copied", c.actions[i].name),
            m,
        );
        if let Some(p) = c.actions[i].params.first() {
            let mut m = c.clone();
            m.actions[i].params.push(p.clone());
            out.model(
                "duplicated-parameter",
                format!("{}: {p} twice", c.actions[i].name),
                m,
            );
        }
    }
    for &i in &picks(c.problem.objects.len()) {
        let o = &c.problem.objects[i];
        let mut m = c.clone();
        m.problem.objects.push(o.clone());
        out.model("duplicated-object", format!("{o} twice"), m);
        if let Some(other) = c.types.iter().find(|t| Some(&t.name) != o.ty.as_ref()) {
            let mut m = c.clone();
            m.problem
                .objects
                .push(ObjectDecl::new(o.name.clone(), other.name.clone()));
            out.model(
                "object-multiple-types",
                format!("{o} again as {}", other.name),
                m,
            );
        }
    }
    if let Some(p) = c.predicates.first() {
        let mut m = c.clone();
        let mut d = p.clone();
        d.name = p.name.to_uppercase();
        if d.name != p.name {
            m.predicates.push(d);
            out.model(
                "case-clash",
                format!("{} declared again upper case", p.name),
                m,
            );
        }
    }
}
