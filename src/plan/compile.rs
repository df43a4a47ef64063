//! Compiling a model into the lifted [`Task`] for a [`Purpose`] (search, analysis, validation):
//! names resolved to indices, and a model beyond STRIPS normalised (`normalize.rs`), its derived
//! predicates as stratified rules (`axioms.rs`).

use super::compile_error::{CompileError, Construct, NormalizeError};
use super::construct::{Hidden, RuleActions};
use super::cost_terms::CostTerms;
use super::guard::Guard;
use super::normalize::{Ctx, Scope};
use super::relaxed_model::relaxed_model;
use super::task::{
    split, stopped, Atom, Conj, Equality, GoalLit, LAction, NotCompiled, Task, Term, GOAL_ACTION,
};
use crate::model::{Features, Formula, Literal, Model, TypeTable, OBJECT};
use rustc_hash::FxHashMap as HashMap;
use std::collections::HashSet;

/// What a task is compiled for. A STRIPS model compiles to the same task for every purpose (names
/// resolved to indices); a model beyond STRIPS is normalised, and the purposes differ in what they
/// do with what the normal form cannot hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Purpose {
    /// The built-in planner's search. An action whose precondition's normal form explodes has its
    /// quantified entries compiled into hidden derived predicates (`universal.rs`) and the task is
    /// built again; when that fails too, the first refusal stands. Such a task has rules its model
    /// does not show.
    Search,
    /// The reachability analysis: the model's derived rules as relaxed actions of its own
    /// (`relaxed_model.rs`), no fallback, refusals said of the analysis in the model's terms.
    Analysis,
    /// The plan's simulation: the model's own task, exactly as written.
    Validation,
}

/// Compiles `model` (classified as `features`) for `purpose`: the one way every front end gets a
/// task. Errors name the offending entry: an argument that is neither a parameter nor an object,
/// an equality with other than two arguments, equality in an effect. Beyond STRIPS: normalised
/// (`normalize.rs`), derived predicates as stratified rules (`axioms.rs`); a formula whose normal
/// form explodes is refused, naming the action or derived predicate, and a quantifier that would
/// expand past the bound of `expansion.rs` before anything is built. Under the guard's limits.
pub(crate) fn compile(
    model: &Model,
    features: &Features,
    purpose: Purpose,
    guard: &Guard,
) -> Result<Task, NotCompiled> {
    if !features.formulas {
        // Action costs alone keep a model STRIPS (the search ignores costs): one task, which the
        // plan's validation then reuses.
        return Task::build(model, false, &mut None, guard).map_err(|e| NotCompiled::of(e, guard));
    }
    match purpose {
        Purpose::Search => for_search(model, guard),
        Purpose::Analysis => for_analysis(model, guard),
        Purpose::Validation => {
            Task::normalised(model, &mut None, guard).map_err(|e| NotCompiled::of(e, guard))
        }
    }
}

/// [`Purpose::Search`] beyond STRIPS.
fn for_search(model: &Model, guard: &Guard) -> Result<Task, NotCompiled> {
    let mut failed = None;
    let first = match Task::normalised(model, &mut failed, guard) {
        Ok(t) => return Ok(t),
        Err(e) => NotCompiled::of(e, guard),
    };
    if matches!(first, NotCompiled::Stopped(_)) {
        return Err(first);
    }
    let mut m = std::borrow::Cow::Borrowed(model);
    while let Some(i) = failed.take().filter(|&i| super::universal::applies(&m, i)) {
        m = std::borrow::Cow::Owned(super::universal::as_rules(&m, i));
        match Task::normalised(&m, &mut failed, guard) {
            Ok(t) => return Ok(t),
            Err(e) => {
                if let NotCompiled::Stopped(stop) = NotCompiled::of(e, guard) {
                    return Err(NotCompiled::Stopped(stop));
                }
            }
        }
    }
    Err(first)
}

/// [`Purpose::Analysis`] beyond STRIPS.
fn for_analysis(model: &Model, guard: &Guard) -> Result<Task, NotCompiled> {
    if let Some(why) = super::expansion::refusal(model) {
        let e = CompileError::CannotNormalise {
            what: Construct::Model,
            why,
        };
        return Err(NotCompiled::Refused(e.said_of_the_analysis(model)));
    }
    let mut task = Task::normalised(&relaxed_model(model), &mut None, guard)
        .map_err(|e| NotCompiled::said(guard, || e.said_of_the_analysis(model)))?;
    task.rule_actions = RuleActions::of(model);
    Ok(task)
}

impl Task {
    /// Normalises a model beyond STRIPS and builds its task; `failed` is set to the action whose
    /// precondition could not be normalised.
    fn normalised(
        model: &Model,
        failed: &mut Option<usize>,
        guard: &Guard,
    ) -> Result<Task, CompileError> {
        if let Some(why) = super::expansion::refusal(model) {
            return Err(CompileError::CannotNormalise {
                what: Construct::Model,
                why,
            });
        }
        Task::build(model, true, failed, guard)
    }

    fn build(
        model: &Model,
        adl: bool,
        failed: &mut Option<usize>,
        guard: &Guard,
    ) -> Result<Task, CompileError> {
        let types = TypeTable::new(&model.types);
        let mut t = Task {
            objects: Vec::new(),
            object_types: Vec::new(),
            object_index: HashMap::default(),
            types,
            by_type: HashMap::default(),
            predicates: Vec::new(),
            pred_index: HashMap::default(),
            actions: Vec::new(),
            init: Vec::new(),
            goal: Vec::new(),
            false_goals: Vec::new(),
            fluent: Vec::new(),
            axioms: Vec::new(),
            axiom_layer: Vec::new(),
            derived: Vec::new(),
            beyond_strips: adl,
            costs: CostTerms::new(model, &[]),
            rule_actions: RuleActions::default(),
        };
        for o in model.constants.iter().chain(&model.problem.objects) {
            if !t.object_index.contains_key(&o.name) {
                t.object_index
                    .insert(o.name.clone(), t.objects.len() as u32);
                t.objects.push(o.name.clone());
                t.object_types.push(o.ty_or_object().to_string());
            }
        }
        t.costs = CostTerms::new(model, &t.objects);
        for (o, ty) in t.object_types.iter().enumerate() {
            for a in t.types.ancestors(ty).filter(|&a| a != OBJECT) {
                t.by_type.entry(a.to_string()).or_default().push(o as u32);
            }
        }
        for p in &model.predicates {
            t.pred(&p.name);
        }
        let (fluent, init) = if adl {
            fluent_and_init(model, &t)?
        } else {
            Default::default()
        };
        for (i, a) in model.actions.iter().enumerate() {
            stopped(guard)?;
            let la = t.action(i, a)?;
            if adl {
                if let Err(e) = t.normalise_action(model, i, la, &fluent, &init, guard) {
                    *failed = Some(i);
                    return Err(e);
                }
            } else {
                t.actions.push(la);
            }
        }
        if adl && !model.derived.is_empty() {
            super::axioms::normalise(&mut t, model, &fluent, &init, guard)?;
        }
        t.fluent = vec![false; t.predicates.len()];
        for a in &t.actions {
            let conds = a.cond.iter().flat_map(|c| c.add.iter().chain(&c.del));
            for at in a.add.iter().chain(&a.del).chain(conds) {
                t.fluent[at.pred as usize] = true;
            }
        }
        for (p, &d) in t.derived.iter().enumerate() {
            t.fluent[p] |= d;
        }
        for (i, l) in model.problem.init.iter().enumerate() {
            if l.negated || l.is_equality() {
                continue;
            }
            if i % 1024 == 0 {
                stopped(guard)?;
            }
            let args = t.ground_args(l, &format!("initial state entry {i}"))?;
            let p = t.pred(&l.predicate);
            if t.is_derived(p) {
                return Err(CompileError::Invalid(format!(
                    "invalid model: initial state entry {i} '{l}' sets the derived predicate '{}', which only its rules may make true",
                    l.predicate
                )));
            }
            t.init.push((p, args));
        }
        for (i, l) in model.problem.goal.iter().enumerate() {
            let args = t.ground_args(l, &format!("goal entry {i}"))?;
            if l.is_equality() {
                if args.len() != 2 {
                    return Err(CompileError::Invalid(format!(
                        "goal entry {i} '{l}': equality needs two arguments"
                    )));
                }
                if (args[0] == args[1]) == l.negated {
                    t.false_goals.push(i);
                }
                continue;
            }
            let p = t.pred(&l.predicate);
            t.goal.push(GoalLit {
                negated: l.negated,
                pred: p,
                args,
                src: i,
            });
        }
        if adl && !model.problem.goal_formulas.is_empty() {
            t.normalise_goal(model, &fluent, &init, guard)?;
        }
        t.fluent.resize(t.predicates.len(), false);
        Ok(t)
    }

    /// Pushes the variants of action `i` (one per disjunct of its precondition's normal form),
    /// with its effects beyond STRIPS flattened.
    fn normalise_action(
        &mut self,
        model: &Model,
        i: usize,
        mut la: LAction,
        fluent: &HashSet<String>,
        init: &HashSet<(String, Vec<u32>)>,
        guard: &Guard,
    ) -> Result<(), CompileError> {
        let x = &model.actions[i];
        let name = la.name.clone();
        let why = |why: NormalizeError| CompileError::CannotNormalise {
            what: Construct::Action {
                index: i,
                name: name.clone(),
            },
            why,
        };
        let mut scope: Scope = super::normalize::param_scope(&model.actions[i].params);
        let mut ctx = Ctx::new(self, fluent, init, guard);
        let pre = Formula::And(x.precondition_formulas.clone());
        // Lifted first; when the precondition or an effect's condition explodes (a static atom
        // over a parameter inside a disjunction, as `forall p: imply(part-of(p, w), done(p))`),
        // per binding of the parameters, where static atoms evaluate (bounded as well).
        // The action before its compound effects, for a normalisation per binding.
        let base = (!x.compound_effects.is_empty()).then(|| la.clone());
        let lifted = ctx.dnf(&pre, true, &mut scope).and_then(|v| {
            let unconditional: Vec<Conj> = vec![Vec::new()];
            for e in &x.compound_effects {
                ctx.effect(e, &unconditional, &mut scope, &mut la)?;
            }
            Ok(v)
        });
        let variants: Vec<(LAction, Conj)> = match lifted {
            Ok(v) => {
                // The last variant takes the action itself: an action with a `forall` effect over
                // many objects holds millions of atoms, and a copy would double them unchecked.
                let n = v.len();
                let mut la = Some(la);
                let mut out = Vec::with_capacity(n);
                for (k, c) in v.into_iter().enumerate() {
                    stopped(guard)?;
                    let a = match (k + 1 == n, &la) {
                        (false, Some(x)) => x.clone(),
                        _ => la.take().ok_or_else(|| {
                            CompileError::Invalid("no action left to take".into())
                        })?,
                    };
                    out.push((a, c));
                }
                out
            }
            Err(lifted) => {
                // The effects normalised so far are dropped: each binding normalises them again.
                let la = base.unwrap_or(la);
                per_binding(&mut ctx, x, &pre, &la, &mut scope)
                    .map_err(|e| why(e.unwrap_or(lifted)))?
            }
        };
        for (mut a, v) in variants {
            split(&v, &mut a.pre, &mut a.neg, &mut a.eq);
            self.actions.push(a);
        }
        Ok(())
    }

    /// A goal beyond literals: one auxiliary goal action per disjunct of its normal form, each
    /// requiring the whole goal and adding `__goal()`, which becomes the only goal. An existential
    /// (in the goal's positive reading) becomes a parameter of the goal action, as in Fast
    /// Downward's translator, so grounding binds it by reachability instead of the normal form
    /// listing every combination of objects.
    fn normalise_goal(
        &mut self,
        model: &Model,
        fluent: &HashSet<String>,
        init: &HashSet<(String, Vec<u32>)>,
        guard: &Guard,
    ) -> Result<(), CompileError> {
        let mut ctx = Ctx::new(self, fluent, init, guard);
        ctx.fresh = Some(Vec::new());
        let f = Formula::And(model.problem.goal_formulas.clone());
        let variants =
            ctx.dnf(&f, true, &mut Vec::new())
                .map_err(|why| CompileError::CannotNormalise {
                    what: Construct::Hidden(Hidden::Goal),
                    why,
                })?;
        let fresh = ctx.fresh.take().unwrap_or_default();
        let reached = self.pred(GOAL_ACTION);
        let mut base = LAction::new(GOAL_ACTION.to_string(), Vec::new(), true, usize::MAX);
        base.add.push(Atom {
            pred: reached,
            args: Vec::new(),
            src: usize::MAX,
        });
        for g in std::mem::take(&mut self.goal) {
            let atom = Atom {
                pred: g.pred,
                args: g.args.iter().map(|&o| Term::Obj(o)).collect(),
                src: g.src,
            };
            if g.negated {
                base.neg.push(atom);
            } else {
                base.pre.push(atom);
            }
        }
        for mut v in variants {
            let mut a = base.clone();
            super::normalize::keep_free_variables(&mut v, &fresh, 0, &mut a.candidates);
            split(&v, &mut a.pre, &mut a.neg, &mut a.eq);
            self.actions.push(a);
        }
        self.fluent.resize(self.predicates.len(), false);
        self.fluent[reached as usize] = true;
        self.goal = vec![GoalLit {
            negated: false,
            pred: reached,
            args: Vec::new(),
            src: usize::MAX,
        }];
        Ok(())
    }

    fn ground_args(&self, l: &Literal, what: &str) -> Result<Vec<u32>, CompileError> {
        l.args
            .iter()
            .map(|a| {
                self.object_index.get(a).copied().ok_or_else(|| {
                    CompileError::Invalid(format!("invalid model: {what} '{l}' uses '{a}', which is not a declared object or constant"))
                })
            })
            .collect()
    }

    fn action(&mut self, i: usize, a: &crate::model::Action) -> Result<LAction, CompileError> {
        let candidates = a
            .params
            .iter()
            .map(|p| self.objects_fitting(&p.types))
            .collect();
        let mut la = LAction::new(a.name.clone(), candidates, false, i);
        for (j, l) in a.preconditions.iter().enumerate() {
            let args = self.terms(a, l, "precondition", j)?;
            if l.is_equality() {
                if args.len() != 2 {
                    return Err(CompileError::Invalid(format!(
                        "invalid model: action '{}' precondition {j} '{l}': equality needs two arguments",
                        a.name
                    )));
                }
                la.eq.push(Equality {
                    a: args[0],
                    b: args[1],
                    negated: l.negated,
                    src: j,
                });
                continue;
            }
            let atom = Atom {
                pred: self.pred(&l.predicate),
                args,
                src: j,
            };
            if l.negated {
                la.neg.push(atom);
            } else {
                la.pre.push(atom);
            }
        }
        for (j, l) in a.effects.iter().enumerate() {
            if l.is_equality() {
                return Err(CompileError::Invalid(format!(
                    "equality in an effect is not supported: action '{}' effect {j} '{l}' (an effect cannot make two objects equal)",
                    a.name
                )));
            }
            let atom = Atom {
                args: self.terms(a, l, "effect", j)?,
                pred: self.pred(&l.predicate),
                src: j,
            };
            if l.negated {
                la.del.push(atom);
            } else {
                la.add.push(atom);
            }
        }
        Ok(la)
    }

    fn terms(
        &self,
        a: &crate::model::Action,
        l: &Literal,
        what: &str,
        j: usize,
    ) -> Result<Vec<Term>, CompileError> {
        l.args
            .iter()
            .map(|arg| {
                if let Some(i) = a.params.iter().position(|p| &p.name == arg) {
                    Ok(Term::Param(i))
                } else if let Some(&o) = self.object_index.get(arg) {
                    Ok(Term::Obj(o))
                } else {
                    Err(CompileError::Invalid(format!(
                        "invalid model: action '{}' {what} {j} '{l}' uses '{arg}', which is neither a parameter of the action nor a declared constant or object",
                        a.name
                    )))
                }
            })
            .collect()
    }
}

/// The predicates some effect changes (plain or beyond STRIPS), and the ground initial atoms by
/// predicate name: what static atoms are evaluated against while normalising.
#[allow(clippy::type_complexity)]
fn fluent_and_init(
    model: &Model,
    t: &Task,
) -> Result<(HashSet<String>, HashSet<(String, Vec<u32>)>), CompileError> {
    let mut fluent: HashSet<String> = model
        .changed_predicates()
        .into_iter()
        .map(str::to_string)
        .collect();
    // A derived atom is never static: its rules make it true in states other than the initial one.
    fluent.extend(model.derived.iter().map(|d| d.name.clone()));
    let mut init = HashSet::new();
    for (i, l) in model.problem.init.iter().enumerate() {
        if l.negated || l.is_equality() {
            continue;
        }
        let args = t.ground_args(l, &format!("initial state entry {i}"))?;
        init.insert((l.predicate.clone(), args));
    }
    Ok((fluent, init))
}

/// The most parameter bindings, and disjuncts over all of them, of a per-binding normalisation.
const MAX_BINDINGS: usize = 20_000;

/// The action for each binding of its parameters (candidates fixed to it, its effects normalised
/// with the parameters bound) with each disjunct of its precondition's normal form there; `None`
/// when there are too many bindings or disjuncts, or the error a binding's effects met.
fn per_binding(
    ctx: &mut Ctx,
    x: &crate::model::Action,
    pre: &Formula,
    la: &LAction,
    scope: &mut Scope,
) -> Result<Vec<(LAction, Conj)>, Option<NormalizeError>> {
    let candidates = &la.candidates;
    let total = candidates
        .iter()
        .try_fold(1usize, |n, c| n.checked_mul(c.len()))
        .ok_or(None)?;
    if total > MAX_BINDINGS {
        return Err(None);
    }
    let unconditional: Vec<Conj> = vec![Vec::new()];
    let mut out = Vec::new();
    let mut b = vec![0usize; candidates.len()];
    for _ in 0..total {
        let objs: Vec<u32> = b.iter().zip(candidates).map(|(&i, c)| c[i]).collect();
        let saved = std::mem::take(scope);
        *scope = saved
            .iter()
            .map(|(n, t)| match *t {
                Term::Param(k) => (n.clone(), Term::Obj(objs[k])),
                t => (n.clone(), t),
            })
            .collect();
        let r = ctx.dnf(pre, true, scope).and_then(|v| {
            if v.is_empty() {
                return Ok((v, None));
            }
            let mut a = la.clone();
            a.candidates = objs.iter().map(|&o| vec![o]).collect();
            for e in &x.compound_effects {
                ctx.effect(e, &unconditional, scope, &mut a)?;
            }
            Ok((v, Some(a)))
        });
        *scope = saved;
        let (v, a) = r.map_err(|e| match e {
            NormalizeError::TooManyDisjuncts { .. } => None,
            e => Some(e),
        })?;
        if let Some(a) = a {
            for c in v {
                out.push((a.clone(), c));
            }
        }
        if out.len() > MAX_BINDINGS {
            return Err(None);
        }
        for (i, c) in b.iter_mut().zip(candidates) {
            *i += 1;
            if *i < c.len() {
                break;
            }
            *i = 0;
        }
    }
    Ok(out)
}
