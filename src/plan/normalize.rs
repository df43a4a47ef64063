//! Normalisation of the model's parts beyond STRIPS into the lifted task, as a translator does:
//! negations pushed in, `imply` compiled, `forall`/`exists` expanded over the finite typed objects,
//! ground static atoms evaluated against the initial state, and the result put in disjunctive
//! normal form; each disjunct of a precondition becomes one variant of the action (bounded by
//! [`MAX_VARIANTS`]). Effects: `forall` expanded per object, `when` kept as a conditional effect.
//! A goal beyond literals becomes an auxiliary goal action. Derived-predicate bodies (`axioms.rs`)
//! are normalised the same way. In a goal and a rule body an existential (in its positive reading)
//! becomes a free variable of the goal action or rule instead of a disjunction over the objects,
//! as in Fast Downward's translator. Knows nothing of search.

use super::task::{Atom, Equality, LAction, LCond, Task, Term};
use crate::model::formula::Effect;
use crate::model::{Formula, Literal, Param};
use std::collections::HashSet;

/// The most disjuncts one formula may expand to (and so variants one action may split into).
pub(crate) const MAX_VARIANTS: usize = 512;
/// The name of the auxiliary goal action (never shown in a plan).
pub(crate) const GOAL_ACTION: &str = "__goal";

/// A normalised literal over terms.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum NLit {
    Atom {
        pred: u32,
        args: Vec<Term>,
        negated: bool,
    },
    Eq {
        a: Term,
        b: Term,
        negated: bool,
    },
}

pub(crate) type Conj = Vec<NLit>;

/// The names in scope: action parameters and quantified variables (innermost last).
pub(crate) type Scope = Vec<(String, Term)>;

/// The scope of an action's or a derived predicate's parameters, in order.
pub(crate) fn param_scope(params: &[crate::model::Param]) -> Scope {
    params
        .iter()
        .enumerate()
        .map(|(k, p)| (p.name.clone(), Term::Param(k)))
        .collect()
}

/// What the normaliser reads: the task's names and the static facts of the initial state.
pub(crate) struct Ctx<'t> {
    pub task: &'t mut Task,
    /// Predicates some effect changes, by name.
    pub fluent: &'t HashSet<String>,
    pub init: &'t HashSet<(String, Vec<u32>)>,
    /// For a derived-predicate body: the rule's free variables so far (the objects each admits);
    /// the first is `Term::Param(fresh_base)`. `None` elsewhere (existentials are expanded).
    pub fresh: Option<Vec<Vec<u32>>>,
    pub fresh_base: usize,
}

impl Ctx<'_> {
    fn term(&self, scope: &Scope, name: &str) -> Result<Term, String> {
        if let Some((_, t)) = scope.iter().rev().find(|(n, _)| n == name) {
            return Ok(*t);
        }
        self.task
            .object_index
            .get(name)
            .map(|&o| Term::Obj(o))
            .ok_or_else(|| format!("'{name}' is neither a variable in scope nor an object"))
    }

    /// The literal as an `NLit`, or its truth value when it is a ground equality or a ground atom
    /// of a static predicate (true exactly when in the initial state).
    fn lit(&mut self, scope: &Scope, l: &Literal, negated: bool) -> Result<Truth, String> {
        let args = l
            .args
            .iter()
            .map(|a| self.term(scope, a))
            .collect::<Result<Vec<Term>, String>>()
            .map_err(|e| format!("'{l}': {e}"))?;
        if l.is_equality() {
            if args.len() != 2 {
                return Err(format!("'{l}': equality needs two arguments"));
            }
            return Ok(match (args[0], args[1]) {
                (Term::Obj(a), Term::Obj(b)) => Truth::of((a == b) != negated),
                (a, b) => Truth::Lit(NLit::Eq { a, b, negated }),
            });
        }
        let pred = self.task.pred(&l.predicate);
        if !self.fluent.contains(&l.predicate) {
            let ground: Option<Vec<u32>> = args
                .iter()
                .map(|t| match t {
                    Term::Obj(o) => Some(*o),
                    Term::Param(_) => None,
                })
                .collect();
            if let Some(g) = ground {
                return Ok(Truth::of(
                    self.init.contains(&(l.predicate.clone(), g)) != negated,
                ));
            }
        }
        Ok(Truth::Lit(NLit::Atom {
            pred,
            args,
            negated,
        }))
    }

    /// Every binding of the quantified variables `ps` to objects of their types.
    fn bindings(&self, ps: &[Param]) -> Vec<Vec<u32>> {
        let mut out: Vec<Vec<u32>> = vec![Vec::new()];
        for p in ps {
            let objs: Vec<u32> = self.task.objects_fitting(&p.types);
            out = out
                .into_iter()
                .flat_map(|b| {
                    objs.iter().map(move |&o| {
                        let mut b = b.clone();
                        b.push(o);
                        b
                    })
                })
                .collect();
        }
        out
    }

    /// The formula (negated when `!positive`) in DNF; an empty list is false, `[[]]` is true.
    pub fn dnf(
        &mut self,
        f: &Formula,
        positive: bool,
        scope: &mut Scope,
    ) -> Result<Vec<Conj>, String> {
        match f {
            Formula::Lit(l) => Ok(match self.lit(scope, l, l.negated == positive)? {
                Truth::True => vec![Vec::new()],
                Truth::False => Vec::new(),
                Truth::Lit(x) => vec![vec![x]],
            }),
            Formula::Not(x) => self.dnf(x, !positive, scope),
            Formula::And(v) | Formula::Or(v) => {
                let conj = matches!(f, Formula::And(_)) == positive;
                let mut parts = Vec::with_capacity(v.len());
                for x in v {
                    parts.push(self.dnf(x, positive, scope)?);
                }
                combine(parts, conj)
            }
            Formula::Imply(a, b) => {
                // positive: not a or b; negated: a and not b.
                let pa = self.dnf(a, !positive, scope)?;
                let pb = self.dnf(b, positive, scope)?;
                combine(vec![pa, pb], !positive)
            }
            Formula::Exists(ps, x) | Formula::Forall(ps, x) => {
                let conj = matches!(f, Formula::Forall(..)) == positive;
                if !conj && self.fresh.is_some() {
                    return self.free_variables(ps, x, positive, scope);
                }
                let mut parts = Vec::new();
                for b in self.bindings(ps) {
                    let n = scope.len();
                    scope.extend(
                        ps.iter()
                            .zip(&b)
                            .map(|(p, &o)| (p.name.clone(), Term::Obj(o))),
                    );
                    let part = self.dnf(x, positive, scope);
                    scope.truncate(n);
                    parts.push(part?);
                }
                combine(parts, conj)
            }
        }
    }

    /// An existential of a rule body: its variables become free variables of the rule.
    fn free_variables(
        &mut self,
        ps: &[Param],
        x: &Formula,
        positive: bool,
        scope: &mut Scope,
    ) -> Result<Vec<Conj>, String> {
        let n = scope.len();
        for p in ps {
            let objs: Vec<u32> = self.task.objects_fitting(&p.types);
            let fresh = self.fresh.get_or_insert_with(Vec::new);
            let k = self.fresh_base + fresh.len();
            fresh.push(objs);
            scope.push((p.name.clone(), Term::Param(k)));
        }
        let r = self.dnf(x, positive, scope);
        scope.truncate(n);
        r
    }

    /// Flattens an effect: unconditional literals into `add`/`del`, the rest into `cond`.
    pub fn effect(
        &mut self,
        e: &Effect,
        cond: &[Conj],
        scope: &mut Scope,
        out: &mut LAction,
    ) -> Result<(), String> {
        match e {
            Effect::Lit(l) => {
                if l.is_equality() {
                    return Err(format!("'{l}': equality in an effect"));
                }
                let args = l
                    .args
                    .iter()
                    .map(|a| self.term(scope, a))
                    .collect::<Result<Vec<Term>, String>>()
                    .map_err(|e| format!("'{l}': {e}"))?;
                let atom = Atom {
                    pred: self.task.pred(&l.predicate),
                    args,
                    src: usize::MAX,
                };
                if cond.len() == 1 && cond[0].is_empty() {
                    if l.negated {
                        out.del.push(atom);
                    } else {
                        out.add.push(atom);
                    }
                    return Ok(());
                }
                for c in cond {
                    let same = out.cond.last().is_some_and(|x| x.when == *c);
                    if !same {
                        out.cond.push(LCond::new(c.clone()));
                    }
                    if let Some(x) = out.cond.last_mut() {
                        if l.negated {
                            x.del.push(atom.clone());
                        } else {
                            x.add.push(atom.clone());
                        }
                    }
                }
                Ok(())
            }
            Effect::And(v) => v.iter().try_for_each(|x| self.effect(x, cond, scope, out)),
            Effect::Forall(ps, x) => {
                for b in self.bindings(ps) {
                    let n = scope.len();
                    scope.extend(
                        ps.iter()
                            .zip(&b)
                            .map(|(p, &o)| (p.name.clone(), Term::Obj(o))),
                    );
                    let r = self.effect(x, cond, scope, out);
                    scope.truncate(n);
                    r?;
                }
                Ok(())
            }
            Effect::When(c, x) => {
                let here = self.dnf(c, true, scope)?;
                let both = combine(vec![cond.to_vec(), here], true)?;
                self.effect(x, &both, scope, out)
            }
        }
    }
}

enum Truth {
    True,
    False,
    Lit(NLit),
}

impl Truth {
    fn of(b: bool) -> Truth {
        if b {
            Truth::True
        } else {
            Truth::False
        }
    }
}

/// The conjunction (`conj`) or disjunction of DNFs, in DNF, bounded by [`MAX_VARIANTS`].
fn combine(parts: Vec<Vec<Conj>>, conj: bool) -> Result<Vec<Conj>, String> {
    let too_many = || format!("its normal form has more than {MAX_VARIANTS} disjuncts");
    if !conj {
        let mut out: Vec<Conj> = Vec::new();
        for p in parts {
            for c in p {
                if c.is_empty() {
                    return Ok(vec![Vec::new()]);
                }
                if !out.contains(&c) {
                    out.push(c);
                }
            }
            if out.len() > MAX_VARIANTS {
                return Err(too_many());
            }
        }
        return Ok(out);
    }
    let mut out: Vec<Conj> = vec![Vec::new()];
    for p in parts {
        let mut next = Vec::with_capacity(out.len() * p.len());
        for a in &out {
            for b in &p {
                let mut c = a.clone();
                for l in b {
                    if !c.contains(l) {
                        c.push(l.clone());
                    }
                }
                if !contradictory(&c) && !next.contains(&c) {
                    next.push(c);
                }
            }
            if next.len() > MAX_VARIANTS {
                return Err(too_many());
            }
        }
        out = next;
    }
    Ok(out)
}

/// Whether the conjunction holds a literal and its negation.
fn contradictory(c: &Conj) -> bool {
    c.iter().any(|l| {
        let mut flipped = l.clone();
        match &mut flipped {
            NLit::Atom { negated, .. } | NLit::Eq { negated, .. } => *negated = !*negated,
        }
        c.contains(&flipped)
    })
}

/// Keeps in `cands` (the parameters' objects so far) only the free variables (see
/// [`Ctx::fresh`]) that disjunct `conj` uses, renumbering them after the first `base` parameters.
pub(crate) fn keep_free_variables(
    conj: &mut Conj,
    fresh: &[Vec<u32>],
    base: usize,
    cands: &mut Vec<Vec<u32>>,
) {
    let mut renum: Vec<Option<usize>> = vec![None; fresh.len()];
    let mut map = |t: &mut Term| {
        if let Term::Param(k) = t {
            if *k >= base {
                let i = *k - base;
                let to = *renum[i].get_or_insert_with(|| {
                    cands.push(fresh[i].clone());
                    cands.len() - 1
                });
                *k = to;
            }
        }
    };
    for l in conj {
        match l {
            NLit::Atom { args, .. } => args.iter_mut().for_each(&mut map),
            NLit::Eq { a, b, .. } => {
                map(a);
                map(b);
            }
        }
    }
}

/// Splits a conjunction into the lifted action's (or condition's) lists.
pub(crate) fn split(c: &Conj, pre: &mut Vec<Atom>, neg: &mut Vec<Atom>, eq: &mut Vec<Equality>) {
    for l in c {
        match l {
            NLit::Atom {
                pred,
                args,
                negated,
            } => {
                let atom = Atom {
                    pred: *pred,
                    args: args.clone(),
                    src: usize::MAX,
                };
                if *negated {
                    neg.push(atom);
                } else {
                    pre.push(atom);
                }
            }
            NLit::Eq { a, b, negated } => eq.push(Equality {
                a: *a,
                b: *b,
                negated: *negated,
                src: usize::MAX,
            }),
        }
    }
}
