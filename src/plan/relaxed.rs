//! Relaxed reachability for the analysis of models beyond STRIPS: the delete relaxation as a
//! fixpoint over the ground operators in which a conditional effect adds its facts only once its
//! condition is reached (the grounding itself counts every conditional add with its action), and an
//! evaluator of the model's own formulas on the reached facts (negated fluents hold, as the
//! relaxation ignores negative conditions; static atoms are read from the initial state) that also
//! says which literals make a formula false. Knows nothing of diagnostics.

use super::grounded::Grounded;
use super::guard::Guard;
use super::outcome::StopReason;
use super::task::Task;
use crate::model::formula::Formula;
use crate::model::{Literal, Param};
use std::collections::HashMap;
use std::rc::Rc;

/// The reached facts and operators of the delete relaxation.
pub(crate) struct Reach<'a> {
    pub task: &'a Task,
    pub g: &'a Grounded,
    /// Per fact of the grounding (`Grounded::facts`): reached.
    pub fact: Vec<bool>,
    /// Per ground operator (`Grounded::ops`): applicable in the relaxation.
    pub op: Vec<bool>,
}

/// The fixpoint: an operator applies once its positive preconditions are reached; a conditional
/// effect fires once its operator applies and its condition's positive atoms are reached.
pub(crate) fn reach<'a>(
    task: &'a Task,
    g: &'a Grounded,
    guard: &mut Guard,
) -> Result<Reach<'a>, StopReason> {
    let nvar = g.var_fact.len();
    // Watchers: per state variable, the (operator, condition) counters it decrements; condition
    // `usize::MAX` is the operator's precondition itself.
    let mut watch: Vec<Vec<(u32, u32)>> = vec![Vec::new(); nvar];
    let mut left_op: Vec<u32> = Vec::with_capacity(g.ops.len());
    let mut left_cond: Vec<Vec<u32>> = Vec::with_capacity(g.ops.len());
    for (oi, op) in g.ops.iter().enumerate() {
        if let Some(stop) = guard.check() {
            return Err(stop);
        }
        left_op.push(op.pre.len() as u32);
        for &v in &op.pre {
            watch[v as usize].push((oi as u32, u32::MAX));
        }
        let mut lc = Vec::with_capacity(op.cond.len());
        for (ci, c) in op.cond.iter().enumerate() {
            // One more for the operator itself.
            lc.push(c.pre.len() as u32 + 1);
            for &v in &c.pre {
                watch[v as usize].push((oi as u32, ci as u32));
            }
        }
        left_cond.push(lc);
    }
    let mut var = vec![false; nvar];
    let mut op_on = vec![false; g.ops.len()];
    let mut queue: Vec<u32> = Vec::new();
    let push = |v: u32, var: &mut Vec<bool>, queue: &mut Vec<u32>| {
        if !var[v as usize] {
            var[v as usize] = true;
            queue.push(v);
        }
    };
    for &v in &g.init {
        push(v, &mut var, &mut queue);
    }
    // Operators (and conditions) whose counters reached zero, to fire.
    let mut ready_ops: Vec<u32> = (0..g.ops.len() as u32)
        .filter(|&o| left_op[o as usize] == 0)
        .collect();
    let mut ready_conds: Vec<(u32, u32)> = Vec::new();
    loop {
        if let Some(stop) = guard.check() {
            return Err(stop);
        }
        if let Some(o) = ready_ops.pop() {
            let oi = o as usize;
            if op_on[oi] {
                continue;
            }
            op_on[oi] = true;
            for &v in &g.ops[oi].add {
                push(v, &mut var, &mut queue);
            }
            for (ci, left) in left_cond[oi].iter_mut().enumerate() {
                *left -= 1;
                if *left == 0 {
                    ready_conds.push((o, ci as u32));
                }
            }
        } else if let Some((o, c)) = ready_conds.pop() {
            for &v in &g.ops[o as usize].cond[c as usize].add {
                push(v, &mut var, &mut queue);
            }
        } else if let Some(v) = queue.pop() {
            for &(o, c) in &watch[v as usize] {
                let oi = o as usize;
                if c == u32::MAX {
                    left_op[oi] -= 1;
                    if left_op[oi] == 0 {
                        ready_ops.push(o);
                    }
                } else {
                    let left = &mut left_cond[oi][c as usize];
                    *left -= 1;
                    if *left == 0 {
                        ready_conds.push((o, c));
                    }
                }
            }
        } else {
            break;
        }
    }
    // Static facts (no effect changes their predicate) come from the initial state: reached.
    let mut fact: Vec<bool> = g
        .facts
        .iter()
        .map(|k| !task.fluent[k[0] as usize])
        .collect();
    for (v, &f) in g.var_fact.iter().enumerate() {
        fact[f as usize] = var[v];
    }
    Ok(Reach {
        task,
        g,
        fact,
        op: op_on,
    })
}

impl Reach<'_> {
    /// The task action of ground operator `oi` and its arguments.
    pub fn op_binding(&self, oi: usize) -> (usize, &[u32]) {
        let (ai, args) = &self.g.bindings[self.g.ops[oi].binding as usize];
        (*ai as usize, args)
    }

    fn reached(&self, key: &[u32]) -> bool {
        self.g
            .fact_ids
            .get(key)
            .is_some_and(|&f| self.fact[f as usize])
    }

    /// Whether the ground fact exists at all (for a static predicate: is in the initial state).
    fn exists(&self, key: &[u32]) -> bool {
        self.g.fact_ids.contains_key(key)
    }
}

/// A literal that makes a formula false in the relaxation.
#[derive(Clone, Debug)]
pub(crate) struct Blocker {
    /// The literal as the model writes it (variables by name), negated when it must be false.
    pub literal: String,
    /// One instance of it, with objects (`at(ball3, roomb)`).
    pub ground: String,
    /// The predicate (`=` for an equality).
    pub pred: String,
    /// Whether the atom must be true (false: it must be false but is in the initial state).
    pub positive: bool,
}

/// The most distinct blockers one explanation keeps.
const MAX_BLOCKERS: usize = 4;

/// Evaluates the model's formulas on the reached facts, within a budget of steps per question.
pub(crate) struct Eval<'r, 'a> {
    pub r: &'r Reach<'a>,
    objects: HashMap<Vec<String>, Rc<[u32]>>,
    steps: usize,
    budget: usize,
    /// The budget ran out: the answers since the last [`Eval::start`] are not to be trusted.
    pub exhausted: bool,
}

pub(crate) type Scope<'f> = Vec<(&'f str, u32)>;

impl<'r, 'a> Eval<'r, 'a> {
    pub fn new(r: &'r Reach<'a>) -> Eval<'r, 'a> {
        Eval {
            r,
            objects: HashMap::new(),
            steps: 0,
            budget: 0,
            exhausted: false,
        }
    }

    /// Starts a question with `budget` steps.
    pub fn start(&mut self, budget: usize) {
        self.steps = 0;
        self.budget = budget;
        self.exhausted = false;
    }

    fn tick(&mut self) -> bool {
        self.steps += 1;
        if self.steps > self.budget {
            self.exhausted = true;
        }
        !self.exhausted
    }

    /// The objects (and constants) of a parameter's types.
    pub fn objects(&mut self, p: &Param) -> Rc<[u32]> {
        if let Some(o) = self.objects.get(&p.types) {
            return o.clone();
        }
        let t = self.r.task;
        let o: Rc<[u32]> = t.objects_fitting(&p.types).into();
        self.objects.insert(p.types.clone(), o.clone());
        o
    }

    fn resolve(&self, scope: &Scope, name: &str) -> Option<u32> {
        scope
            .iter()
            .rev()
            .find(|(n, _)| *n == name)
            .map(|(_, o)| *o)
            .or_else(|| self.r.task.object_index.get(name).copied())
    }

    /// Whether the literal, needed `positive` (true) or negated, holds; `None` when an argument
    /// names nothing known.
    fn literal(&self, l: &Literal, positive: bool, scope: &Scope) -> Option<bool> {
        let args: Vec<u32> = l
            .args
            .iter()
            .map(|a| self.resolve(scope, a))
            .collect::<Option<_>>()?;
        if l.is_equality() {
            return Some(args.len() == 2 && (args[0] == args[1]) == positive);
        }
        let Some(&pred) = self.r.task.pred_index.get(&l.predicate) else {
            return Some(!positive);
        };
        let mut key = Vec::with_capacity(args.len() + 1);
        key.push(pred);
        key.extend_from_slice(&args);
        Some(if positive {
            self.r.reached(&key)
        } else {
            // The relaxation ignores negated fluents; a static atom is false unless in init.
            self.r.task.fluent[pred as usize] || !self.r.exists(&key)
        })
    }

    /// Whether `f` (negated when `!positive`) holds in the relaxation under `scope`.
    pub fn holds<'f>(&mut self, f: &'f Formula, positive: bool, scope: &mut Scope<'f>) -> bool {
        if !self.tick() {
            return false;
        }
        match f {
            Formula::Lit(l) => self
                .literal(l, positive != l.negated, scope)
                .unwrap_or(false),
            Formula::Not(x) => self.holds(x, !positive, scope),
            Formula::And(v) | Formula::Or(v) => {
                let conj = matches!(f, Formula::And(_)) == positive;
                if conj {
                    v.iter().all(|x| self.holds(x, positive, scope))
                } else {
                    v.iter().any(|x| self.holds(x, positive, scope))
                }
            }
            Formula::Imply(a, b) => {
                if positive {
                    self.holds(a, false, scope) || self.holds(b, true, scope)
                } else {
                    self.holds(a, true, scope) && self.holds(b, false, scope)
                }
            }
            Formula::Exists(ps, x) | Formula::Forall(ps, x) => {
                let conj = matches!(f, Formula::Forall(..)) == positive;
                let mut result = conj;
                self.each_binding(ps, scope, &mut |e, scope| {
                    if e.holds(x, positive, scope) != conj {
                        result = !conj;
                        return false;
                    }
                    !e.exhausted
                });
                result
            }
        }
    }

    /// Calls `f` with every binding of `ps` pushed on the scope, until it returns false.
    pub fn each_binding<'f>(
        &mut self,
        ps: &'f [Param],
        scope: &mut Scope<'f>,
        f: &mut dyn FnMut(&mut Self, &mut Scope<'f>) -> bool,
    ) -> bool {
        let Some((p, rest)) = ps.split_first() else {
            return f(self, scope);
        };
        let objs = self.objects(p);
        for &o in objs.iter() {
            scope.push((&p.name, o));
            let go = self.each_binding(rest, scope, f);
            scope.pop();
            if !go {
                return false;
            }
        }
        true
    }

    /// The literals that make `f` (negated when `!positive`) false under `scope`, which it is;
    /// distinct by their text, at most [`MAX_BLOCKERS`].
    pub fn why<'f>(
        &mut self,
        f: &'f Formula,
        positive: bool,
        scope: &mut Scope<'f>,
        out: &mut Vec<Blocker>,
    ) {
        if out.len() >= MAX_BLOCKERS || !self.tick() {
            return;
        }
        match f {
            Formula::Lit(l) => {
                let need = positive != l.negated;
                if self.literal(l, need, scope) == Some(true) {
                    return;
                }
                let shown = Literal {
                    negated: !need,
                    ..l.clone()
                };
                let literal = shown.to_string();
                if out.iter().any(|b| b.literal == literal) {
                    return;
                }
                let ground_args: Vec<String> = l
                    .args
                    .iter()
                    .map(|a| match self.resolve(scope, a) {
                        Some(o) => self.r.task.objects[o as usize].clone(),
                        None => a.clone(),
                    })
                    .collect();
                let ground = Literal {
                    args: ground_args,
                    ..shown
                };
                out.push(Blocker {
                    literal,
                    ground: ground.to_string(),
                    pred: l.predicate.clone(),
                    positive: need,
                });
            }
            Formula::Not(x) => self.why(x, !positive, scope, out),
            Formula::And(v) | Formula::Or(v) => {
                let conj = matches!(f, Formula::And(_)) == positive;
                for x in v {
                    if !conj || !self.holds(x, positive, scope) {
                        self.why(x, positive, scope, out);
                    }
                }
            }
            Formula::Imply(a, b) => {
                if positive {
                    self.why(a, false, scope, out);
                    self.why(b, true, scope, out);
                } else {
                    if !self.holds(a, true, scope) {
                        self.why(a, true, scope, out);
                    }
                    if !self.holds(b, false, scope) {
                        self.why(b, false, scope, out);
                    }
                }
            }
            Formula::Exists(ps, x) | Formula::Forall(ps, x) => {
                let conj = matches!(f, Formula::Forall(..)) == positive;
                self.each_binding(ps, scope, &mut |e, scope| {
                    if !conj || !e.holds(x, positive, scope) {
                        e.why(x, positive, scope, out);
                    }
                    out.len() < MAX_BLOCKERS && !e.exhausted
                });
            }
        }
    }
}
