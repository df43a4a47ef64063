//! Faults of the problem, of names, of costs and of the JSON itself.

use super::{file, picks, taken, typo, Out};
use pddl_forge::model::{Cost, Literal, Model, ObjectDecl, Param, PredicateDecl};
use serde_json::Value;

pub(super) fn problem(c: &Model, out: &mut Out) {
    let fresh = |base: &str| {
        let t = taken(c);
        (1..)
            .map(|n| format!("{base}{n}"))
            .find(|x| !t.contains(x))
            .unwrap()
    };
    let ty = c.types.first().map(|t| t.name.clone());
    let param = |name: &str| match &ty {
        Some(t) => Param::new(name, t.clone()),
        None => Param::untyped(name),
    };
    // predicate-without-parameters, action-without-parameters: a flag and an action that sets it.
    let flag = fresh("flag");
    let mut m = c.clone();
    m.predicates.push(PredicateDecl {
        name: flag.clone(),
        params: Vec::new(),
    });
    m.actions[0]
        .preconditions
        .push(Literal::pos(flag.clone(), &[]));
    m.actions.push(pddl_forge::model::Action {
        name: fresh("raise"),
        effects: vec![Literal::pos(flag.clone(), &[])],
        ..Default::default()
    });
    out.model(
        "predicate-without-parameters",
        format!("{flag}() added"),
        m.clone(),
    );
    out.model(
        "action-without-parameters",
        format!("an action raising {flag}() added"),
        m,
    );
    // unused-predicate: a declared predicate nothing uses.
    let mut m = c.clone();
    let name = fresh("extra");
    m.predicates.push(PredicateDecl {
        name: name.clone(),
        params: vec![param("x")],
    });
    out.model(
        "unused-predicate",
        format!("{name} declared, unused"),
        m.clone(),
    );
    // unusable-init-predicate: ... and given an initial fact.
    if let Some(o) = c
        .problem
        .objects
        .iter()
        .find(|o| o.ty == ty || ty.is_none())
    {
        m.problem.init.push(Literal::pos(name.clone(), &[&o.name]));
        out.model(
            "unusable-init-predicate",
            format!("{name}({}) in init only", o.name),
            m,
        );
    }
    for &i in &picks(c.problem.init.len()) {
        let f = &c.problem.init[i];
        let mut m = c.clone();
        m.problem.goal.push(f.clone());
        out.model("goal-true-in-init", format!("{f} added to the goal"), m);
        let mut m = c.clone();
        let mut n = f.clone();
        n.negated = true;
        if !f.args.is_empty() {
            // Negated with the arguments reversed, a fact init does not list.
            n.args.reverse();
            if !c.problem.init.contains(&Literal {
                negated: false,
                ..n.clone()
            }) {
                m.problem.init.push(n.clone());
                out.model("negative-init", format!("{n} in init"), m);
            }
        }
    }
    let mut m = c.clone();
    m.problem.goal.clear();
    if c.problem.goal_formulas.is_empty() {
        out.model("empty-goal", "goal emptied".into(), m);
    }
    // unreachable-goal-predicate: the effects that add a goal's predicate removed.
    for &i in &picks(c.problem.goal.len()) {
        let g = &c.problem.goal[i];
        let mut m = c.clone();
        for a in &mut m.actions {
            a.effects
                .retain(|e| !(e.predicate == g.predicate && e.negated == g.negated));
        }
        if m.actions.iter().all(|a| a.compound_effects.is_empty()) {
            out.model(
                "unreachable-goal-predicate",
                format!("effects adding {} removed", g.predicate),
                m,
            );
        }
    }
    // equality-effect: an equality among an action's effects.
    if let Some(ai) = c.actions.iter().position(|a| a.params.len() >= 2) {
        let a = &c.actions[ai];
        let mut m = c.clone();
        let l = Literal::pos("=", &[&a.params[0].name, &a.params[1].name]);
        m.actions[ai].effects.push(l.clone());
        out.model(
            "equality-effect",
            format!("{l} in the effects of {}", a.name),
            m,
        );
    }
}

pub(super) fn names(c: &Model, out: &mut Out) {
    let objects = &c.problem.objects;
    // wrong-object-name: an object renamed to its type's name.
    if let Some(i) = objects.iter().position(|o| {
        o.ty.as_deref()
            .is_some_and(|t| !t.eq_ignore_ascii_case("object"))
    }) {
        let to = objects[i].ty.clone().unwrap().to_lowercase();
        if !objects
            .iter()
            .chain(&c.constants)
            .any(|o| o.name.eq_ignore_ascii_case(&to))
        {
            out.model(
                "wrong-object-name",
                format!("{} -> {to}", objects[i].name),
                rename_object(c, &objects[i].name, &to),
            );
        }
    }
    // invalid-name: an object renamed with a leading digit.
    if let Some(o) = objects.first() {
        let to = format!("1{}", o.name);
        out.model(
            "invalid-name",
            format!("{} -> {to}", o.name),
            rename_object(c, &o.name, &to),
        );
    }
    // reserved-name: an action named like a keyword.
    if let Some(a) = c.actions.first() {
        if !c.actions.iter().any(|b| b.name == "when") {
            let mut m = c.clone();
            m.actions[0].name = "when".into();
            out.model("reserved-name", format!("action {} -> when", a.name), m);
        }
    }
    // name-clash: a constant named like an action's parameter.
    if let Some(a) = c.actions.iter().find(|a| !a.params.is_empty()) {
        let p = &a.params[0];
        if !objects.iter().chain(&c.constants).any(|o| o.name == p.name) {
            let mut m = c.clone();
            m.constants.push(ObjectDecl {
                name: p.name.clone(),
                ty: p.ty().map(str::to_string),
            });
            out.model("name-clash", format!("constant {} added", p.name), m);
        }
    }
}

fn rename_object(c: &Model, from: &str, to: &str) -> Model {
    let mut m = c.clone();
    for o in m.problem.objects.iter_mut().filter(|o| o.name == from) {
        o.name = to.to_string();
    }
    for x in m
        .problem
        .init
        .iter_mut()
        .chain(&mut m.problem.goal)
        .flat_map(|l| &mut l.args)
    {
        if x == from {
            *x = to.to_string();
        }
    }
    m.formula_args_mut(false, &mut |args| {
        for x in args.iter_mut().filter(|x| *x == from) {
            *x = to.to_string();
        }
    });
    m
}

pub(super) fn costs(c: &Model, out: &mut Out) {
    let Some(ai) = c
        .actions
        .iter()
        .position(|a| matches!(a.cost, Some(Cost::Term { .. })))
    else {
        return;
    };
    let Some(Cost::Term { function, args }) = c.actions[ai].cost.clone() else {
        return;
    };
    if let Some(t) = typo(&function, c) {
        let mut m = c.clone();
        m.actions[ai].cost = Some(Cost::Term {
            function: t.clone(),
            args: args.clone(),
        });
        out.model("undefined-function", format!("{function} -> {t}"), m);
    }
    if !args.is_empty() {
        let mut m = c.clone();
        let mut fewer = args.clone();
        fewer.pop();
        m.actions[ai].cost = Some(Cost::Term {
            function: function.clone(),
            args: fewer,
        });
        out.model(
            "function-mismatch",
            format!("{function}: an argument dropped"),
            m,
        );
    }
    if let Some(i) = c
        .problem
        .numeric_init
        .iter()
        .position(|f| f.function == function)
    {
        let mut m = c.clone();
        let f = m.problem.numeric_init.remove(i);
        out.model("missing-function-value", format!("{f} removed"), m);
        let mut m = c.clone();
        let mut g = c.problem.numeric_init[i].clone();
        g.value += 1;
        m.problem.numeric_init.push(g.clone());
        out.model("conflicting-function-value", format!("{g} added"), m);
        let mut m = c.clone();
        m.problem.numeric_init[i].value = 1 << 40;
        out.model("cost-out-of-range", "a value of 2^40".into(), m);
    }
    let mut m = c.clone();
    m.actions[ai].cost = Some(Cost::Term {
        function: "total-cost".into(),
        args: Vec::new(),
    });
    out.model("total-cost-in-cost", "total-cost() as a cost".into(), m);
}

/// Faults the reader finds: a misspelled field, an entry it cannot read, a field of the wrong
/// shape, a missing field.
pub(super) fn reader(c: &Model, out: &mut Out) {
    let v = file(c);
    let mut d = v.clone();
    d["domain"] = Value::Array(vec![d["domain"].clone()]);
    out.doc("wrong-shape", "the domain name in a list".into(), d);
    // invalid-json: the file cut off (there is no JSON to patch).
    let text = serde_json::to_string(&v).unwrap();
    out.doc(
        "invalid-json",
        "cut off".into(),
        Value::String(text[..text.len() / 2].to_string()),
    );
    if c.actions.is_empty() {
        return;
    }
    let mut d = v.clone();
    let a = d["actions"][0].as_object_mut().unwrap();
    if let Some(pre) = a.shift_remove("preconditions") {
        a.insert("precondition".into(), pre);
        out.doc("unknown-field", "preconditions -> precondition".into(), d);
    }
    let mut d = v.clone();
    if let Some(Value::String(s)) = d["actions"][0]["effects"].get_mut(0) {
        *s = s.replace(", ", " ").replace(')', "");
        out.doc(
            "syntax-error",
            "an effect without its comma and parenthesis".into(),
            d,
        );
    }
}
