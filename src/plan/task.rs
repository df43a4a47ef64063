//! The lifted task: the model with names resolved to indices (objects, predicates, parameters), the
//! shared input of grounding, search, validation and analysis.

use super::cost_terms::CostTerms;
use super::normalize::{split, Conj, Ctx, Scope, GOAL_ACTION};
use super::{Guard, StopReason};
use crate::model::{Formula, Literal, Model, TypeTable, OBJECT};
use rustc_hash::FxHashMap as HashMap;
use std::collections::HashSet;

/// An argument of a lifted atom: a parameter of the action, or a fixed object (a constant).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Term {
    Param(usize),
    Obj(u32),
}

/// A lifted atom `pred(args)`; `src` is the literal's index in the action's source list.
#[derive(Clone, Debug)]
pub(crate) struct Atom {
    pub pred: u32,
    pub args: Vec<Term>,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct Equality {
    pub a: Term,
    pub b: Term,
    pub negated: bool,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct LAction {
    pub name: String,
    /// For each parameter, the objects its type admits (sorted).
    pub candidates: Vec<Vec<u32>>,
    pub pre: Vec<Atom>,
    pub neg: Vec<Atom>,
    pub eq: Vec<Equality>,
    pub add: Vec<Atom>,
    pub del: Vec<Atom>,
    /// Conditional effects (`when`), each read in the state before the step. Empty for STRIPS.
    pub cond: Vec<LCond>,
    /// The auxiliary goal action of a goal beyond literals: applied last, never shown in a plan.
    pub aux: bool,
    /// The model action it was compiled from (its index; `usize::MAX` for the hidden goal action
    /// and a derived predicate's rule): what [`Task::costs`] knows it by.
    pub source: usize,
}

/// A lifted conditional effect: when the conjunction `when` holds, `add` and `del` apply.
#[derive(Clone, Debug)]
pub(crate) struct LCond {
    /// The condition as normalised (to compare conditions); split into `pre`, `neg`, `eq`.
    pub when: Conj,
    pub pre: Vec<Atom>,
    pub neg: Vec<Atom>,
    pub eq: Vec<Equality>,
    pub add: Vec<Atom>,
    pub del: Vec<Atom>,
}

impl LCond {
    pub fn new(when: Conj) -> LCond {
        let mut c = LCond {
            when: Vec::new(),
            pre: Vec::new(),
            neg: Vec::new(),
            eq: Vec::new(),
            add: Vec::new(),
            del: Vec::new(),
        };
        split(&when, &mut c.pre, &mut c.neg, &mut c.eq);
        c.when = when;
        c
    }
}

/// A ground goal literal; `src` is its index in `problem.goal`.
#[derive(Clone, Debug)]
pub(crate) struct GoalLit {
    pub negated: bool,
    pub pred: u32,
    pub args: Vec<u32>,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct Task {
    pub objects: Vec<String>,
    pub object_types: Vec<String>,
    pub object_index: HashMap<String, u32>,
    pub types: TypeTable,
    /// Per type name, the objects of that type or a subtype, ascending (`OBJECT` is not kept: it
    /// admits every object).
    by_type: HashMap<String, Vec<u32>>,
    pub predicates: Vec<String>,
    pub pred_index: HashMap<String, u32>,
    pub actions: Vec<LAction>,
    /// Ground positive init atoms as (pred, args); negative and equality init literals are dropped
    /// (closed world).
    pub init: Vec<(u32, Vec<u32>)>,
    pub goal: Vec<GoalLit>,
    /// Ground equality goals that are false (`a == b` with distinct objects, or `a != a`): source indices.
    pub false_goals: Vec<usize>,
    /// Predicates that appear in some action effect (added or deleted), and derived predicates.
    pub fluent: Vec<bool>,
    /// The derived predicates' rules (`axioms.rs`): each a lifted rule whose only add is its head;
    /// its candidates are the head's parameters, then the body's free variables. Empty without
    /// `:derived`.
    pub axioms: Vec<LAction>,
    /// Per rule in `axioms`, its stratum (0 = lowest).
    pub axiom_layer: Vec<u32>,
    /// Per predicate, whether it is derived (shorter than `predicates` when the last are not).
    pub derived: Vec<bool>,
    /// Whether the model goes beyond STRIPS (formulas, conditional effects, derived predicates):
    /// then the search's relaxation sees negative literals as facts (`complement.rs`).
    pub beyond_strips: bool,
    /// The actions' costs: an instance whose cost term has no value does not exist (`cost_terms.rs`).
    pub costs: CostTerms,
}

/// Why a task was not compiled: the model is refused (the message names where), or a limit (time,
/// memory, cancel) stopped the compilation.
#[derive(Debug)]
pub(crate) enum NotCompiled {
    Refused(String),
    Stopped(StopReason),
}

impl NotCompiled {
    /// A refusal, unless a limit is reached: a compilation the guard interrupted fails with some
    /// message, and the limit is what stopped it.
    fn of(e: String, guard: &Guard) -> NotCompiled {
        match guard.stopped() {
            Some(stop) => NotCompiled::Stopped(stop),
            None => NotCompiled::Refused(e),
        }
    }
}

impl Task {
    /// Resolves every name of the model. Errors name the offending entry: an argument that is neither
    /// a parameter nor an object, an equality with other than two arguments, equality in an effect.
    pub fn compile(model: &Model, guard: &Guard) -> Result<Task, NotCompiled> {
        if let Some(why) = crate::plan::beyond::refusal(model) {
            return Err(NotCompiled::Refused(why));
        }
        Task::build(model, false, &mut None, guard).map_err(|e| NotCompiled::of(e, guard))
    }

    /// The task the built-in planner searches: as [`Task::compile`], and a model beyond STRIPS
    /// normalised (`normalize.rs`), its derived predicates as stratified rules (`axioms.rs`).
    /// Refuses a formula whose normal form explodes, naming the action or derived predicate.
    /// A quantifier that would expand past the bound of `expansion.rs` is refused before anything
    /// is built, whichever front end asks. The normalisation is under the guard's limits.
    ///
    /// An action whose precondition's normal form explodes has its quantified entries compiled
    /// into hidden derived predicates (`universal.rs`) and the task is built again; when that
    /// fails too, the first refusal stands. Such a task has rules its model does not show.
    pub fn compile_for_search(model: &Model, guard: &Guard) -> Result<Task, NotCompiled> {
        let mut failed = None;
        let first = match Task::compile_exact(model, &mut failed, guard) {
            Ok(t) => return Ok(t),
            Err(e) => NotCompiled::of(e, guard),
        };
        if matches!(first, NotCompiled::Stopped(_)) {
            return Err(first);
        }
        let mut m = std::borrow::Cow::Borrowed(model);
        while let Some(i) = failed.take().filter(|&i| super::universal::applies(&m, i)) {
            m = std::borrow::Cow::Owned(super::universal::as_rules(&m, i));
            match Task::compile_exact(&m, &mut failed, guard) {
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

    /// The task of the reachability analysis: as [`Task::compile_for_search`], without its
    /// fallback (the analysis compiles the model's rules as relaxed actions of its own).
    pub fn compile_for_analysis(model: &Model, guard: &Guard) -> Result<Task, NotCompiled> {
        Task::compile_exact(model, &mut None, guard).map_err(|e| NotCompiled::of(e, guard))
    }

    /// Normalises and builds; `failed` is set to the action whose precondition could not be
    /// normalised.
    fn compile_exact(
        model: &Model,
        failed: &mut Option<usize>,
        guard: &Guard,
    ) -> Result<Task, String> {
        if let Some(why) = super::expansion::refusal(model) {
            return Err(cannot_normalise("this model", &why));
        }
        // Action costs alone keep a model STRIPS for the search (it ignores costs): the same task
        // as `Task::compile`, which the plan's validation then reuses.
        Task::build(
            model,
            crate::plan::beyond::refusal(model).is_some(),
            failed,
            guard,
        )
    }

    fn build(
        model: &Model,
        adl: bool,
        failed: &mut Option<usize>,
        guard: &Guard,
    ) -> Result<Task, String> {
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
                return Err(format!(
                    "invalid model: initial state entry {i} '{l}' sets the derived predicate '{}', which only its rules may make true",
                    l.predicate
                ));
            }
            t.init.push((p, args));
        }
        for (i, l) in model.problem.goal.iter().enumerate() {
            let args = t.ground_args(l, &format!("goal entry {i}"))?;
            if l.is_equality() {
                if args.len() != 2 {
                    return Err(format!(
                        "goal entry {i} '{l}': equality needs two arguments"
                    ));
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
    ) -> Result<(), String> {
        let x = &model.actions[i];
        let name = la.name.clone();
        let why = |e: String| cannot_normalise(&format!("action '{name}'"), &e);
        let mut scope: Scope = super::normalize::param_scope(&model.actions[i].params);
        let mut ctx = Ctx::new(self, fluent, init, guard);
        let pre = Formula::And(x.precondition_formulas.clone());
        // Lifted first; when that explodes (a static atom over a parameter inside a disjunction),
        // per binding of the parameters, where static atoms evaluate (bounded as well).
        let variants: Vec<(Option<Vec<u32>>, Conj)> = match ctx.dnf(&pre, true, &mut scope) {
            Ok(v) => v.into_iter().map(|c| (None, c)).collect(),
            Err(lifted) => per_binding(&mut ctx, &pre, &la.candidates, &mut scope)
                .ok_or_else(|| why(lifted))?,
        };
        let unconditional: Vec<Conj> = vec![Vec::new()];
        for e in &x.compound_effects {
            ctx.effect(e, &unconditional, &mut scope, &mut la)
                .map_err(why)?;
        }
        // The last variant takes the action itself: an action with a `forall` effect over many
        // objects holds millions of atoms, and a copy would double them unchecked.
        let n = variants.len();
        let mut la = Some(la);
        for (k, (fixed, v)) in variants.into_iter().enumerate() {
            stopped(guard)?;
            let mut a = match (k + 1 == n, &la) {
                (false, Some(x)) => x.clone(),
                _ => la.take().ok_or("no action left to take")?,
            };
            if let Some(objs) = fixed {
                a.candidates = objs.into_iter().map(|o| vec![o]).collect();
            }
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
    ) -> Result<(), String> {
        let mut ctx = Ctx::new(self, fluent, init, guard);
        ctx.fresh = Some(Vec::new());
        let f = Formula::And(model.problem.goal_formulas.clone());
        let variants = ctx
            .dnf(&f, true, &mut Vec::new())
            .map_err(|e| cannot_normalise("the goal", &e))?;
        let fresh = ctx.fresh.take().unwrap_or_default();
        let reached = self.pred(GOAL_ACTION);
        let mut base = LAction {
            name: GOAL_ACTION.to_string(),
            candidates: Vec::new(),
            pre: Vec::new(),
            neg: Vec::new(),
            eq: Vec::new(),
            add: vec![Atom {
                pred: reached,
                args: Vec::new(),
                src: usize::MAX,
            }],
            del: Vec::new(),
            cond: Vec::new(),
            aux: true,
            source: usize::MAX,
        };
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

    pub fn pred(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.pred_index.get(name) {
            return i;
        }
        let i = self.predicates.len() as u32;
        self.predicates.push(name.to_string());
        self.pred_index.insert(name.to_string(), i);
        i
    }

    /// Whether predicate `p` is derived (defined by rules, not changed by actions).
    pub fn is_derived(&self, p: u32) -> bool {
        self.derived.get(p as usize).copied().unwrap_or(false)
    }

    /// Whether an object of type `ty` fits a parameter typed `types` (empty = untyped = OBJECT).
    pub fn fits(&self, ty: &str, types: &[String]) -> bool {
        types.is_empty() || types.iter().any(|t| self.types.is_subtype(ty, t))
    }

    /// The objects a parameter typed `types` admits (empty = untyped = OBJECT), ascending: those
    /// that [`Task::fits`] admits, read from the per-type lists.
    pub fn objects_fitting(&self, types: &[String]) -> Vec<u32> {
        if types.is_empty() || types.iter().any(|t| t == OBJECT) {
            return (0..self.objects.len() as u32).collect();
        }
        let mut out: Vec<u32> = Vec::new();
        for t in types {
            out.extend(self.by_type.get(t).into_iter().flatten().copied());
        }
        if types.len() > 1 {
            out.sort_unstable();
            out.dedup();
        }
        out
    }

    fn ground_args(&self, l: &Literal, what: &str) -> Result<Vec<u32>, String> {
        l.args
            .iter()
            .map(|a| {
                self.object_index.get(a).copied().ok_or_else(|| {
                    format!("invalid model: {what} '{l}' uses '{a}', which is not a declared object or constant")
                })
            })
            .collect()
    }

    fn action(&mut self, i: usize, a: &crate::model::Action) -> Result<LAction, String> {
        let candidates = a
            .params
            .iter()
            .map(|p| self.objects_fitting(&p.types))
            .collect();
        let mut la = LAction {
            name: a.name.clone(),
            candidates,
            pre: Vec::new(),
            neg: Vec::new(),
            eq: Vec::new(),
            add: Vec::new(),
            del: Vec::new(),
            cond: Vec::new(),
            aux: false,
            source: i,
        };
        for (j, l) in a.preconditions.iter().enumerate() {
            let args = self.terms(a, l, "precondition", j)?;
            if l.is_equality() {
                if args.len() != 2 {
                    return Err(format!(
                        "invalid model: action '{}' precondition {j} '{l}': equality needs two arguments",
                        a.name
                    ));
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
                return Err(format!(
                    "equality in an effect is not supported: action '{}' effect {j} '{l}' (an effect cannot make two objects equal)",
                    a.name
                ));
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
    ) -> Result<Vec<Term>, String> {
        l.args
            .iter()
            .map(|arg| {
                if let Some(i) = a.params.iter().position(|p| &p.name == arg) {
                    Ok(Term::Param(i))
                } else if let Some(&o) = self.object_index.get(arg) {
                    Ok(Term::Obj(o))
                } else {
                    Err(format!(
                        "invalid model: action '{}' {what} {j} '{l}' uses '{arg}', which is neither a parameter of the action nor a declared constant or object",
                        a.name
                    ))
                }
            })
            .collect()
    }

    /// The type name of an object, for messages.
    pub fn type_of(&self, o: u32) -> &str {
        self.object_types
            .get(o as usize)
            .map(String::as_str)
            .unwrap_or(OBJECT)
    }

    /// `pred(a, b)` text of a ground atom.
    pub fn atom_text(&self, pred: u32, args: &[u32]) -> String {
        let names: Vec<&str> = args
            .iter()
            .map(|&o| self.objects[o as usize].as_str())
            .collect();
        format!("{}({})", self.predicates[pred as usize], names.join(", "))
    }
}

/// `Err` (with the limit's message) when a limit of the guard is reached: what stops a long
/// compilation (`NotCompiled::of` then reports the limit).
pub(crate) fn stopped(guard: &Guard) -> Result<(), String> {
    match guard.check_now() {
        Some(stop) => Err(stop.message()),
        None => Ok(()),
    }
}

/// Substitutes a binding into lifted terms.
pub(crate) fn bind(args: &[Term], binding: &[u32]) -> Vec<u32> {
    args.iter()
        .map(|t| match *t {
            Term::Param(i) => binding[i],
            Term::Obj(o) => o,
        })
        .collect()
}

const CANNOT_NORMALISE: &str = "the built-in planner cannot normalise";
const FAST_DOWNWARD_PLANS_IT: &str = "; `--planner fast-downward` plans this model";

/// Why the built-in planner refuses `what` (an action, the goal, a derived predicate, the model).
pub(crate) fn cannot_normalise(what: &str, why: &str) -> String {
    format!("{CANNOT_NORMALISE} {what}: {why}{FAST_DOWNWARD_PLANS_IT}")
}

/// A [`cannot_normalise`] message said of the reachability analysis, which compiles the same
/// task and has no other planner to point to.
pub(crate) fn said_of_the_analysis(msg: &str) -> String {
    msg.replace(
        CANNOT_NORMALISE,
        "the reachability analysis cannot normalise",
    )
    .replace(FAST_DOWNWARD_PLANS_IT, "")
}

/// The predicates some effect changes (plain or beyond STRIPS), and the ground initial atoms by
/// predicate name: what static atoms are evaluated against while normalising.
#[allow(clippy::type_complexity)]
fn fluent_and_init(
    model: &Model,
    t: &Task,
) -> Result<(HashSet<String>, HashSet<(String, Vec<u32>)>), String> {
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

/// The precondition's normal form for each binding of the action's parameters (each disjunct
/// with its binding), or `None` when there are too many bindings or disjuncts.
#[allow(clippy::type_complexity)]
fn per_binding(
    ctx: &mut Ctx,
    pre: &Formula,
    candidates: &[Vec<u32>],
    scope: &mut Scope,
) -> Option<Vec<(Option<Vec<u32>>, Conj)>> {
    let total = candidates
        .iter()
        .try_fold(1usize, |n, c| n.checked_mul(c.len()))?;
    if total > MAX_BINDINGS {
        return None;
    }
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
        let r = ctx.dnf(pre, true, scope);
        *scope = saved;
        for c in r.ok()? {
            out.push((Some(objs.clone()), c));
        }
        if out.len() > MAX_BINDINGS {
            return None;
        }
        for (i, c) in b.iter_mut().zip(candidates) {
            *i += 1;
            if *i < c.len() {
                break;
            }
            *i = 0;
        }
    }
    Some(out)
}
