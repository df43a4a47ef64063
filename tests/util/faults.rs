//! A deterministic fault injector: from a clean model, copies with one fault each, for every
//! diagnostic code the checks and the reader give whose cause can be written into a model (a
//! misspelled name, a dropped argument, a copy, a missing type, ...), at up to two places.

use pddl_forge::model::{to_json_value, Cost, Literal, Model, ObjectDecl, Param, PredicateDecl};
use serde_json::Value;
use std::collections::HashSet;

/// One faulty copy: the code its fault should raise, what was done, and the model file (for
/// `invalid-json`, a JSON string holding the broken text).
pub struct Fault {
    pub code: &'static str,
    pub what: String,
    pub doc: Value,
}

/// The model file of a model, without the `origin` (so the paper's rules apply as to an LLM's model).
pub fn file(m: &Model) -> Value {
    let mut v = to_json_value(m);
    if let Some(o) = v.as_object_mut() {
        o.shift_remove("origin");
    }
    v
}

/// Places to inject at among `n`: the first and the middle one.
fn picks(n: usize) -> Vec<usize> {
    let mut v = vec![0, n / 2];
    v.retain(|&i| i < n);
    v.dedup();
    v
}

/// Every name of the model, lower-cased.
fn taken(m: &Model) -> HashSet<String> {
    let mut s: HashSet<String> = HashSet::new();
    s.extend(m.types.iter().map(|t| t.name.to_lowercase()));
    s.extend(m.predicates.iter().map(|p| p.name.to_lowercase()));
    s.extend(m.functions.iter().map(|p| p.name.to_lowercase()));
    s.extend(m.actions.iter().map(|p| p.name.to_lowercase()));
    s.extend(
        m.constants
            .iter()
            .chain(&m.problem.objects)
            .map(|o| o.name.to_lowercase()),
    );
    s.extend(
        m.actions
            .iter()
            .flat_map(|a| &a.params)
            .map(|p| p.name.to_lowercase()),
    );
    s
}

/// A misspelling at one edit: the second-to-last letter dropped (names of four or more letters),
/// else an `x` added; `None` when that is a name already.
fn typo(name: &str, m: &Model) -> Option<String> {
    let c: Vec<char> = name.chars().collect();
    let t = if c.len() >= 4 {
        let mut d = c.clone();
        d.remove(c.len() - 2);
        d.into_iter().collect()
    } else {
        format!("{name}x")
    };
    (!taken(m).contains(&t.to_lowercase())).then_some(t)
}

struct Out {
    faults: Vec<Fault>,
}

impl Out {
    fn model(&mut self, code: &'static str, what: String, m: Model) {
        self.faults.push(Fault {
            code,
            what,
            doc: file(&m),
        });
    }
    fn doc(&mut self, code: &'static str, what: String, doc: Value) {
        self.faults.push(Fault { code, what, doc });
    }
}

/// (action, precondition or effect, index) of every plain literal with arguments of the actions.
fn action_literals(m: &Model) -> Vec<(usize, bool, usize)> {
    let mut v = Vec::new();
    for (ai, a) in m.actions.iter().enumerate() {
        for j in 0..a.preconditions.len() {
            if !a.preconditions[j].args.is_empty() && !a.preconditions[j].is_equality() {
                v.push((ai, true, j));
            }
        }
        for j in 0..a.effects.len() {
            if !a.effects[j].args.is_empty() && !a.effects[j].is_equality() {
                v.push((ai, false, j));
            }
        }
    }
    v
}

fn lit_mut(m: &mut Model, (ai, pre, j): (usize, bool, usize)) -> &mut Literal {
    let a = &mut m.actions[ai];
    if pre {
        &mut a.preconditions[j]
    } else {
        &mut a.effects[j]
    }
}

fn lit(m: &Model, (ai, pre, j): (usize, bool, usize)) -> &Literal {
    let a = &m.actions[ai];
    if pre {
        &a.preconditions[j]
    } else {
        &a.effects[j]
    }
}

/// Every single-fault copy of `clean`.
pub fn inject(clean: &Model) -> Vec<Fault> {
    let mut out = Out { faults: Vec::new() };
    references(clean, &mut out);
    types(clean, &mut out);
    copies(clean, &mut out);
    problem(clean, &mut out);
    names(clean, &mut out);
    costs(clean, &mut out);
    reader(clean, &mut out);
    out.faults
}

fn references(c: &Model, out: &mut Out) {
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

fn types(c: &Model, out: &mut Out) {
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

fn copies(c: &Model, out: &mut Out) {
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

fn problem(c: &Model, out: &mut Out) {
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

fn names(c: &Model, out: &mut Out) {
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

fn costs(c: &Model, out: &mut Out) {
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
fn reader(c: &Model, out: &mut Out) {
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
