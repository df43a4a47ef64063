//! Compiles `:derived` rules for the validator's fixpoint (`super`): variables to slots (an inner
//! quantifier shadows an outer variable of the same name; a name no quantifier binds stays a
//! name), names and predicates (with their arity) to numbers, each variable's types to the objects
//! it ranges over, and each rule's semi-naive seeds.

use super::{Derivation, Domain, Node, Query, Rule, Term, AND_WIDTH};
use crate::model::formula::{Derived, Formula};
use crate::model::{Param, TypeTable};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use std::ops::Range;

/// `objects` are distinct names with their types, in declaration order.
pub(super) fn derivation<'m>(
    rules: &'m [Derived],
    strata: &[Vec<usize>],
    objects: &[(&'m str, &'m str)],
    types: &TypeTable,
) -> Derivation<'m> {
    let mut d = Derivation {
        names: Vec::new(),
        ids: HashMap::default(),
        objects: 0,
        preds: HashMap::default(),
        pred_names: Vec::new(),
        domains: Vec::new(),
        strata: Vec::new(),
    };
    for (name, _) in objects {
        d.name(name);
    }
    d.objects = number(d.names.len());
    let mut c = Compiler {
        d,
        objects,
        types,
        domains: HashMap::default(),
        scope: Vec::new(),
        slots: Vec::new(),
        occs: Vec::new(),
    };
    for stratum in strata {
        let rules: Vec<&Derived> = stratum.iter().filter_map(|&r| rules.get(r)).collect();
        let defined: HashSet<&str> = rules.iter().map(|r| r.name.as_str()).collect();
        let compiled = rules.iter().map(|r| c.rule(r, &defined)).collect();
        c.d.strata.push(compiled);
    }
    c.d
}

fn number(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

impl<'m> Derivation<'m> {
    fn name(&mut self, n: &'m str) -> u32 {
        if let Some(&i) = self.ids.get(n) {
            return i;
        }
        let i = number(self.names.len());
        self.names.push(n);
        self.ids.insert(n, i);
        i
    }
    fn pred(&mut self, n: &'m str, arity: usize) -> u32 {
        if let Some(&i) = self.preds.get(&(n, arity)) {
            return i;
        }
        let i = number(self.pred_names.len());
        self.pred_names.push(n);
        self.preds.insert((n, arity), i);
        i
    }
}

struct Compiler<'a, 'm> {
    d: Derivation<'m>,
    objects: &'a [(&'m str, &'m str)],
    types: &'a TypeTable,
    domains: HashMap<&'m [String], u32>,
    scope: Vec<(&'m str, u32)>,
    /// The domain of each slot of the rule being compiled.
    slots: Vec<u32>,
    /// The rule's atom places: (predicate, its name, reached through `and`, `or` and `exists`
    /// only, unnegated).
    occs: Vec<(u32, &'m str, bool)>,
}

impl<'m> Compiler<'_, 'm> {
    fn rule(&mut self, r: &'m Derived, defined: &HashSet<&str>) -> Rule {
        self.scope.clear();
        self.slots.clear();
        self.occs.clear();
        let head = self.d.pred(&r.name, r.params.len());
        for p in &r.params {
            let s = self.slot(p);
            self.scope.push((&p.name, s));
        }
        let body = self.query(&r.formula, true);
        let mut seeds = Vec::new();
        let mut full_on = Vec::new();
        for (occ, &(pred, name, reached)) in (0u32..).zip(&self.occs) {
            if !defined.contains(name) {
                continue;
            }
            if reached {
                seeds.push((occ, pred));
            } else if !full_on.contains(&pred) {
                full_on.push(pred);
            }
        }
        Rule {
            head,
            arity: r.params.len(),
            slots: self.slots.clone(),
            body,
            seeds,
            full_on,
        }
    }

    fn slot(&mut self, p: &'m Param) -> u32 {
        let d = self.domain(&p.types);
        self.slots.push(d);
        number(self.slots.len() - 1)
    }

    fn domain(&mut self, types: &'m [String]) -> u32 {
        if let Some(&d) = self.domains.get(types) {
            return d;
        }
        let fits: Vec<bool> = self
            .objects
            .iter()
            .map(|(_, ty)| types.is_empty() || types.iter().any(|t| self.types.is_subtype(ty, t)))
            .collect();
        let objects = (0u32..).zip(&fits).filter(|(_, f)| **f).map(|(i, _)| i);
        let d = number(self.d.domains.len());
        self.d.domains.push(Domain {
            objects: objects.collect(),
            fits,
        });
        self.domains.insert(types, d);
        d
    }

    fn term(&mut self, a: &'m str) -> Term {
        match self.scope.iter().rev().find(|(v, _)| *v == a) {
            Some(&(_, s)) => Term::Var(s),
            None => Term::Name(self.d.name(a)),
        }
    }

    /// `reached`: only `and`, `or` and `exists` lie above `f` in the rule's body.
    fn query(&mut self, f: &'m Formula, reached: bool) -> Query {
        let start = number(self.occs.len());
        let node = match f {
            Formula::Lit(l) if l.is_equality() => match &l.args[..] {
                [a, b] => Node::Eq(self.term(a), self.term(b), l.negated),
                _ => Node::Const(l.negated),
            },
            Formula::Lit(l) => {
                let pred = self.d.pred(&l.predicate, l.args.len());
                let occ = number(self.occs.len());
                self.occs.push((pred, &l.predicate, reached && !l.negated));
                let args = l.args.iter().map(|a| self.term(a)).collect();
                Node::Atom {
                    pred,
                    args,
                    negated: l.negated,
                    occ,
                }
            }
            Formula::And(v) => {
                let children = v.iter().map(|g| self.query(g, reached)).collect();
                return and(children, start..number(self.occs.len()));
            }
            Formula::Or(v) => Node::Or(v.iter().map(|g| self.query(g, reached)).collect()),
            Formula::Not(g) => Node::Not(Box::new(self.query(g, false))),
            Formula::Imply(a, b) => {
                let a = self.query(a, false);
                Node::Imply(Box::new(a), Box::new(self.query(b, false)))
            }
            Formula::Exists(ps, g) => {
                let (vars, body) = self.quantified(ps, g, reached);
                Node::Exists(vars, Box::new(body))
            }
            Formula::Forall(ps, g) => {
                let (vars, body) = self.quantified(ps, g, false);
                Node::Forall(vars, Box::new(body))
            }
        };
        query(node, start..number(self.occs.len()))
    }

    fn quantified(&mut self, ps: &'m [Param], g: &'m Formula, reached: bool) -> (Vec<u32>, Query) {
        let depth = self.scope.len();
        let mut vars = Vec::with_capacity(ps.len());
        for p in ps {
            let s = self.slot(p);
            vars.push(s);
            self.scope.push((&p.name, s));
        }
        let body = self.query(g, reached);
        self.scope.truncate(depth);
        (vars, body)
    }
}

/// An `and`, nested so that none has more than `AND_WIDTH` conjuncts.
fn and(mut children: Vec<Query>, occs: Range<u32>) -> Query {
    while children.len() > AND_WIDTH {
        let mut groups = Vec::with_capacity(children.len().div_ceil(AND_WIDTH));
        let mut rest = children.into_iter().peekable();
        while rest.peek().is_some() {
            let group: Vec<Query> = rest.by_ref().take(AND_WIDTH).collect();
            let from = group.first().map_or(occs.start, |q| q.occs.start);
            let to = group.last().map_or(occs.start, |q| q.occs.end);
            groups.push(query(Node::And(group), from..to));
        }
        children = groups;
    }
    query(Node::And(children), occs)
}

/// The node with the slots it reads free.
fn query(node: Node, occs: Range<u32>) -> Query {
    let mut free: Vec<u32> = Vec::new();
    let mut terms = |ts: &mut dyn Iterator<Item = &Term>| {
        free.extend(ts.filter_map(|t| match t {
            Term::Var(s) => Some(*s),
            Term::Name(_) => None,
        }))
    };
    match &node {
        Node::Const(_) => {}
        Node::Atom { args, .. } => terms(&mut args.iter()),
        Node::Eq(a, b, _) => terms(&mut [a, b].into_iter()),
        Node::And(v) | Node::Or(v) => v.iter().for_each(|c| free.extend(&c.free)),
        Node::Not(g) => free.extend(&g.free),
        Node::Imply(a, b) => free.extend(a.free.iter().chain(&b.free)),
        Node::Exists(vars, g) | Node::Forall(vars, g) => {
            free.extend(g.free.iter().filter(|s| !vars.contains(s)))
        }
    }
    free.sort_unstable();
    free.dedup();
    Query { node, free, occs }
}
