//! Normalisation of the model's parts beyond STRIPS into the lifted task, as a translator does:
//! negations pushed in, `imply` compiled, `forall`/`exists` expanded over the finite typed objects,
//! ground static atoms evaluated against the initial state, and the result put in disjunctive
//! normal form; each disjunct of a precondition becomes one variant of the action (bounded by
//! [`MAX_VARIANTS`]). Effects: `forall` expanded per object, `when` kept as a conditional effect.
//! A goal beyond literals becomes an auxiliary goal action. Derived-predicate bodies (`axioms.rs`)
//! are normalised the same way. In a goal and a rule body an existential (in its positive reading)
//! becomes a free variable of the goal action or rule instead of a disjunction over the objects,
//! as in Fast Downward's translator. Knows nothing of search.

use super::compile_error::NormalizeError;
use super::guard::Guard;
use super::task::{Atom, Conj, LAction, LCond, NLit, Task, Term};
use super::universal::has_quantifier;
use crate::model::formula::Effect;
use crate::model::{Formula, Literal, Param};
use rustc_hash::{FxHashMap, FxHashSet};
use std::collections::HashSet;
use std::hash::{Hash, Hasher};

/// The most disjuncts one formula may expand to (and so variants one action may split into).
pub(crate) const MAX_VARIANTS: usize = 512;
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
    /// The run's limits: checked every [`TICKS`] literals, bindings and effects built.
    guard: &'t Guard<'t>,
    ticks: u32,
}

/// How many steps of the normalisation pass between two checks of the limits.
const TICKS: u32 = 256;

impl<'t> Ctx<'t> {
    pub fn new(
        task: &'t mut Task,
        fluent: &'t HashSet<String>,
        init: &'t HashSet<(String, Vec<u32>)>,
        guard: &'t Guard<'t>,
    ) -> Ctx<'t> {
        Ctx {
            task,
            fluent,
            init,
            fresh: None,
            fresh_base: 0,
            guard,
            ticks: 0,
        }
    }

    /// One step built: `Err` with the limit's message when a limit is reached.
    fn tick(&mut self) -> Result<(), NormalizeError> {
        self.ticks += 1;
        if self.ticks < TICKS {
            return Ok(());
        }
        self.ticks = 0;
        super::task::stopped(self.guard).map_err(NormalizeError::Stopped)
    }

    fn term(&self, scope: &Scope, name: &str) -> Option<Term> {
        if let Some((_, t)) = scope.iter().rev().find(|(n, _)| n == name) {
            return Some(*t);
        }
        self.task.object_index.get(name).map(|&o| Term::Obj(o))
    }

    /// The literal's arguments as terms; an error names the literal and the unknown name.
    fn terms(&self, scope: &Scope, l: &Literal) -> Result<Vec<Term>, NormalizeError> {
        l.args
            .iter()
            .map(|a| {
                self.term(scope, a)
                    .ok_or_else(|| NormalizeError::UnknownTerm {
                        literal: l.to_string(),
                        name: a.clone(),
                    })
            })
            .collect()
    }

    /// The literal as an `NLit`, or its truth value when it is a ground equality or a ground atom
    /// of a static predicate (true exactly when in the initial state).
    fn lit(&mut self, scope: &Scope, l: &Literal, negated: bool) -> Result<Truth, NormalizeError> {
        self.tick()?;
        let args = self.terms(scope, l)?;
        if l.is_equality() {
            if args.len() != 2 {
                return Err(NormalizeError::EqualityArity(l.to_string()));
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

    /// Calls `each` with every binding of the quantified variables `ps` to objects of their
    /// types, one at a time (none is stored: a `forall` over two variables of 1,300 objects has
    /// 1.7 million), stopping at the first error.
    fn each_binding(
        &mut self,
        ps: &[Param],
        mut each: impl FnMut(&mut Self, &[u32]) -> Result<(), NormalizeError>,
    ) -> Result<(), NormalizeError> {
        let objs: Vec<Vec<u32>> = ps
            .iter()
            .map(|p| self.task.objects_fitting(&p.types))
            .collect();
        if objs.iter().any(Vec::is_empty) {
            return Ok(());
        }
        let mut at = vec![0usize; ps.len()];
        let mut b: Vec<u32> = objs.iter().map(|o| o[0]).collect();
        loop {
            self.tick()?;
            each(self, &b)?;
            // The next binding, the last variable fastest (the order the expansion always had).
            let mut k = ps.len();
            loop {
                if k == 0 {
                    return Ok(());
                }
                k -= 1;
                at[k] += 1;
                if at[k] < objs[k].len() {
                    b[k] = objs[k][at[k]];
                    break;
                }
                at[k] = 0;
                b[k] = objs[k][0];
            }
        }
    }

    /// The formula (negated when `!positive`) in DNF; an empty list is false, `[[]]` is true.
    pub fn dnf(
        &mut self,
        f: &Formula,
        positive: bool,
        scope: &mut Scope,
    ) -> Result<Vec<Conj>, NormalizeError> {
        match f {
            Formula::Lit(l) => Ok(match self.lit(scope, l, l.negated == positive)? {
                Truth::True => vec![Vec::new()],
                Truth::False => Vec::new(),
                Truth::Lit(x) => vec![vec![x]],
            }),
            Formula::Not(x) => self.dnf(x, !positive, scope),
            Formula::And(v) | Formula::Or(v) => {
                let conj = matches!(f, Formula::And(_)) == positive;
                // Decided by a part: a false one of a conjunction, a true one of a disjunction.
                let decides = |p: &[Conj]| {
                    if conj {
                        p.is_empty()
                    } else {
                        p.iter().any(Vec::is_empty)
                    }
                };
                let decided = || Ok(if conj { Vec::new() } else { vec![Vec::new()] });
                // The parts without quantifiers first: per binding of an action's parameters,
                // static atoms decide most of them before a `forall` is expanded.
                if v.iter().any(has_quantifier) {
                    for x in v.iter().filter(|x| !has_quantifier(x)) {
                        if decides(&self.dnf(x, positive, scope)?) {
                            return decided();
                        }
                    }
                }
                let mut parts = Vec::with_capacity(v.len());
                for x in v {
                    let p = self.dnf(x, positive, scope)?;
                    if decides(&p) {
                        return decided();
                    }
                    parts.push(p);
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
                self.each_binding(ps, |ctx, b| {
                    let n = scope.len();
                    scope.extend(
                        ps.iter()
                            .zip(b)
                            .map(|(p, &o)| (p.name.clone(), Term::Obj(o))),
                    );
                    let part = ctx.dnf(x, positive, scope);
                    scope.truncate(n);
                    parts.push(part?);
                    Ok(())
                })?;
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
    ) -> Result<Vec<Conj>, NormalizeError> {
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
    ) -> Result<(), NormalizeError> {
        match e {
            Effect::Lit(l) => {
                self.tick()?;
                if l.is_equality() {
                    return Err(NormalizeError::EqualityInEffect(l.to_string()));
                }
                let args = self.terms(scope, l)?;
                let atom = Atom {
                    pred: self.task.pred(&l.predicate),
                    args,
                    src: usize::MAX,
                };
                if cond.len() == 1 && cond[0].is_empty() {
                    let list = if l.negated {
                        &mut out.del
                    } else {
                        &mut out.add
                    };
                    // A `forall` effect over many objects grows this list to millions of atoms.
                    let size = std::mem::size_of::<Atom>() + 4 * l.args.len();
                    let at_once = super::guard::vec_growth(list.len(), list.capacity(), size);
                    if at_once > 0 {
                        if let Some(stop) = self.guard.room(at_once) {
                            return Err(NormalizeError::Stopped(stop));
                        }
                    }
                    list.push(atom);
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
            Effect::Forall(ps, x) => self.each_binding(ps, |ctx, b| {
                let n = scope.len();
                scope.extend(
                    ps.iter()
                        .zip(b)
                        .map(|(p, &o)| (p.name.clone(), Term::Obj(o))),
                );
                let r = ctx.effect(x, cond, scope, out);
                scope.truncate(n);
                r
            }),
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

/// The conjunction (`conj`) or disjunction of DNFs, in DNF, bounded by [`MAX_VARIANTS`]. Linear
/// in the literals it builds (hash sets, not scans): a conjunction of a `forall` over many objects
/// is one long disjunct.
fn combine(parts: Vec<Vec<Conj>>, conj: bool) -> Result<Vec<Conj>, NormalizeError> {
    let too_many = || NormalizeError::TooManyDisjuncts { max: MAX_VARIANTS };
    if !conj {
        let mut out = Distinct::default();
        for p in parts {
            for c in p {
                if c.is_empty() {
                    return Ok(vec![Vec::new()]);
                }
                out.push(c);
            }
            if out.list.len() > MAX_VARIANTS {
                return Err(too_many());
            }
        }
        return Ok(out.list);
    }
    // Each disjunct with the set of its literals, so that extending it is linear.
    let mut out: Vec<(Conj, FxHashSet<NLit>)> = vec![(Vec::new(), FxHashSet::default())];
    for p in parts {
        if let [b] = p.as_slice() {
            // One disjunct (a literal, a `forall`'s instance): every disjunct grows in place.
            out.retain_mut(|(c, seen)| extend(c, seen, b));
            if out.len() > 1 {
                let mut next = Distinct::default();
                for x in out {
                    next.push(x);
                }
                out = next.list;
            }
            continue;
        }
        let mut next = Distinct::default();
        for (a, seen) in &out {
            for b in &p {
                let (mut c, mut s) = (a.clone(), seen.clone());
                if extend(&mut c, &mut s, b) {
                    next.push((c, s));
                }
            }
            if next.list.len() > MAX_VARIANTS {
                return Err(too_many());
            }
        }
        out = next.list;
    }
    Ok(out.into_iter().map(|(c, _)| c).collect())
}

/// Appends the literals of `b` that `c` lacks (`seen`: the literals of `c`); `false` when `c`
/// then holds a literal and its negation.
fn extend(c: &mut Conj, seen: &mut FxHashSet<NLit>, b: &[NLit]) -> bool {
    for l in b {
        if seen.insert(l.clone()) {
            if seen.contains(&flipped(l)) {
                return false;
            }
            c.push(l.clone());
        }
    }
    true
}

fn flipped(l: &NLit) -> NLit {
    let mut f = l.clone();
    match &mut f {
        NLit::Atom { negated, .. } | NLit::Eq { negated, .. } => *negated = !*negated,
    }
    f
}

/// Disjuncts in the order first pushed, each once (compared by their conjunction).
struct Distinct<T> {
    list: Vec<T>,
    by_hash: FxHashMap<u64, Vec<usize>>,
}

impl<T> Default for Distinct<T> {
    fn default() -> Self {
        Distinct {
            list: Vec::new(),
            by_hash: FxHashMap::default(),
        }
    }
}

impl<T: AsConj> Distinct<T> {
    fn push(&mut self, x: T) {
        let h = {
            let mut s = rustc_hash::FxHasher::default();
            x.conj().hash(&mut s);
            s.finish()
        };
        let same = self.by_hash.entry(h).or_default();
        if same.iter().any(|&i| self.list[i].conj() == x.conj()) {
            return;
        }
        same.push(self.list.len());
        self.list.push(x);
    }
}

trait AsConj {
    fn conj(&self) -> &Conj;
}

impl AsConj for Conj {
    fn conj(&self) -> &Conj {
        self
    }
}

impl AsConj for (Conj, FxHashSet<NLit>) {
    fn conj(&self) -> &Conj {
        &self.0
    }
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
