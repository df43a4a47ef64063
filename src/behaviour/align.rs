//! Aligning a candidate model's vocabulary with a reference's: types, predicates, actions and
//! objects, proposed from names (case, `-`/`_`, `b1` vs `block1`), arities, types and behaviour
//! (which actions require, add and delete a predicate, and at which parameters), with the order of
//! the arguments where the reference writes them in another ([`Parameters`]), completed or
//! overridden by a mapping the user gives. What stays unaligned is named. Derived predicates are
//! aligned as the others are; by behaviour only with derived ones.

use super::order::{inverse, is_identity, permutations, placed, Parameters};
use crate::model::{Action, Model, Param, OBJECT};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// Candidate name to reference name, per kind; `null` (`None`): no counterpart on purpose. The
/// aligned predicates and actions whose arguments the reference takes in another order have it in
/// `parameters`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Alignment {
    pub types: BTreeMap<String, Option<String>>,
    pub predicates: BTreeMap<String, Option<String>>,
    pub actions: BTreeMap<String, Option<String>>,
    pub objects: BTreeMap<String, Option<String>>,
    #[serde(default)]
    pub parameters: Parameters,
}

/// Predicates and actions of at most this many parameters are put into another order when their
/// types and use say so; a longer one keeps its order unless `--align` gives one.
const MAX_REORDERED: usize = 6;

/// Which model a name belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Candidate,
    Reference,
}

impl Side {
    pub fn word(self) -> &'static str {
        match self {
            Side::Candidate => "candidate",
            Side::Reference => "reference",
        }
    }
}

/// A name the comparison needs and could not align.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Unaligned {
    /// `type`, `predicate`, `action` or `object`.
    pub kind: &'static str,
    pub side: Side,
    pub name: String,
    pub why: String,
}

/// The name as compared: lower case, without `-` and `_` (`on-table`, `on_table` and `ontable`
/// are one name).
pub fn norm(s: &str) -> String {
    s.to_lowercase().replace(['-', '_'], "")
}

/// `block1` → (`block`, `1`); `None` without a trailing number or a leading name.
fn stem_number(s: &str) -> Option<(&str, &str)> {
    let cut = s.trim_end_matches(|c: char| c.is_ascii_digit());
    (cut.len() < s.len() && !cut.is_empty()).then(|| (cut, &s[cut.len()..]))
}

/// Whether two object names differ only as `b1` and `block1` do.
fn abbreviates(a: &str, b: &str) -> bool {
    match (stem_number(&norm(a)), stem_number(&norm(b))) {
        (Some((sa, na)), Some((sb, nb))) => {
            na.trim_start_matches('0') == nb.trim_start_matches('0')
                && (sa.starts_with(sb) || sb.starts_with(sa))
        }
        _ => false,
    }
}

fn param_type(p: &Param) -> &str {
    p.types.first().map(String::as_str).unwrap_or(OBJECT)
}

/// The objects a model names: its constants and its problem's objects, with their types.
pub(super) fn objects_of(m: &Model) -> Vec<(String, String)> {
    m.constants
        .iter()
        .chain(&m.problem.objects)
        .map(|o| (o.name.clone(), o.ty_or_object().to_string()))
        .collect()
}

/// Whether `m` defines `pred` by `:derived` rules.
fn derived(m: &Model, pred: &str) -> bool {
    m.derived.iter().any(|d| d.name == pred)
}

/// One use of a predicate by an action: the role (precondition, negated, added, deleted) and the
/// action's parameter at each argument (`usize::MAX` for a constant).
type Use = (u8, Vec<usize>);

fn uses(a: &Action, pred: &str) -> BTreeSet<Use> {
    let pos = |args: &[String]| -> Vec<usize> {
        args.iter()
            .map(|x| {
                a.params
                    .iter()
                    .position(|p| &p.name == x)
                    .unwrap_or(usize::MAX)
            })
            .collect()
    };
    let pre = a
        .preconditions
        .iter()
        .filter(|l| l.predicate == pred)
        .map(|l| (u8::from(l.negated), pos(&l.args)));
    let eff = a
        .effects
        .iter()
        .filter(|l| l.predicate == pred)
        .map(|l| (2 + u8::from(l.negated), pos(&l.args)));
    pre.chain(eff).collect()
}

/// A candidate use put where the reference's would be: each action parameter where the action's
/// order puts it, the arguments where the predicate's does.
fn use_there(u: &Use, action: Option<&Vec<usize>>, pred: Option<&Vec<usize>>) -> Use {
    let params: Vec<usize> =
        u.1.iter()
            .map(|&x| match action {
                Some(o) if x < o.len() => o[x],
                _ => x,
            })
            .collect();
    (u.0, placed(&params, pred))
}

/// What a candidate's uses `u` (put where the reference's would be) and a reference's uses `v`
/// share, and what one of them has only.
fn agreement(
    u: &BTreeSet<Use>,
    v: &BTreeSet<Use>,
    action: Option<&Vec<usize>>,
    pred: Option<&Vec<usize>>,
) -> (i64, i64) {
    let u: BTreeSet<Use> = u.iter().map(|x| use_there(x, action, pred)).collect();
    (
        u.intersection(v).count() as i64,
        u.symmetric_difference(v).count() as i64,
    )
}

/// The order to keep among `orders` (the written one first when it fits the types): `None` for
/// the written order, when it agrees fully or as well as any other; else the first that agrees
/// best.
fn choose(orders: &[Vec<usize>], fit: impl Fn(&Vec<usize>) -> (i64, i64)) -> Option<Vec<usize>> {
    let first = orders.first()?;
    if is_identity(first) && fit(first).1 == 0 {
        return None;
    }
    let scored: Vec<(i64, &Vec<usize>)> = orders
        .iter()
        .map(|o| {
            let (both, one) = fit(o);
            (2 * both - one, o)
        })
        .collect();
    let best = scored.iter().map(|x| x.0).max()?;
    if scored.iter().any(|(s, o)| *s == best && is_identity(o)) {
        return None;
    }
    scored
        .into_iter()
        .find(|(s, _)| *s == best)
        .map(|(_, o)| o.clone())
}

/// The aligning state: both models and the pairs found so far.
struct Aligner<'a> {
    c: &'a Model,
    r: &'a Model,
    out: Alignment,
    /// The argument orders the user gave (kept as given).
    given: Parameters,
}

/// A one-to-one pairing of `left` with `right` by score: a pair is taken when each is the other's
/// unique best with a score above 0, repeated until nothing more pairs.
fn pair_by_score(
    left: &[String],
    right: &[String],
    score: impl Fn(&str, &str) -> i64,
) -> Vec<(String, String)> {
    let mut left: Vec<&String> = left.iter().collect();
    let mut right: Vec<&String> = right.iter().collect();
    let mut pairs = Vec::new();
    loop {
        let scores: Vec<Vec<i64>> = left
            .iter()
            .map(|l| right.iter().map(|r| score(l, r)).collect())
            .collect();
        let unique_best = |row: &[i64]| -> Option<usize> {
            let best = *row.iter().max()?;
            (best > 0 && row.iter().filter(|&&s| s == best).count() == 1)
                .then(|| row.iter().position(|&s| s == best))
                .flatten()
        };
        let mut found = None;
        for (i, row) in scores.iter().enumerate() {
            if let Some(j) = unique_best(row) {
                let col: Vec<i64> = scores.iter().map(|r| r[j]).collect();
                if unique_best(&col) == Some(i) {
                    found = Some((i, j));
                    break;
                }
            }
        }
        let Some((i, j)) = found else { break };
        pairs.push((left.remove(i).clone(), right.remove(j).clone()));
    }
    pairs
}

impl Aligner<'_> {
    fn ty(&self, t: &str) -> Option<&str> {
        if t == OBJECT {
            return Some(OBJECT);
        }
        self.out.types.get(t).and_then(|x| x.as_deref())
    }

    /// Whether a candidate parameter's type can be a reference parameter's: aligned to it, or
    /// not aligned yet.
    fn type_fits(&self, a: &Param, b: &Param) -> bool {
        match self.ty(param_type(a)) {
            Some(t) => t == param_type(b),
            None => !self.out.types.contains_key(param_type(a)),
        }
    }

    /// The orders in which a candidate signature can be a reference one: the same arity, each
    /// candidate parameter's type fitting the one of the reference parameter it goes to; the
    /// written order first. Beyond [`MAX_REORDERED`] parameters only the written order.
    fn orders_for(&self, c: &[Param], r: &[Param]) -> Vec<Vec<usize>> {
        if c.len() != r.len() {
            return Vec::new();
        }
        if c.len() > MAX_REORDERED {
            let fits = c.iter().zip(r).all(|(a, b)| self.type_fits(a, b));
            return if fits {
                vec![(0..c.len()).collect()]
            } else {
                Vec::new()
            };
        }
        permutations(c.len(), &|i, j| self.type_fits(&c[i], &r[j]), usize::MAX)
    }

    /// Over the aligned actions: what the uses of `cp` and `rp` share and what one has only,
    /// `cp`'s arguments placed by `order`.
    fn predicate_fit(&self, cp: &str, rp: &str, order: Option<&Vec<usize>>) -> (i64, i64) {
        let mut fit = (0, 0);
        for a in &self.c.actions {
            let Some(Some(ra)) = self.out.actions.get(&a.name) else {
                continue;
            };
            let Some(b) = self.r.actions.iter().find(|x| &x.name == ra) else {
                continue;
            };
            let action = self.out.parameters.actions.get(&a.name);
            let (both, one) = agreement(&uses(a, cp), &uses(b, rp), action, order);
            fit = (fit.0 + both, fit.1 + one);
        }
        fit
    }

    /// Over the aligned predicates: what `a`'s and `b`'s uses of them share and what one has
    /// only, `a`'s parameters placed by `order`.
    fn action_fit(&self, a: &Action, b: &Action, order: Option<&Vec<usize>>) -> (i64, i64) {
        let mut fit = (0, 0);
        for p in &self.c.predicates {
            let Some(Some(rp)) = self.out.predicates.get(&p.name) else {
                continue;
            };
            let pred = self.out.parameters.predicates.get(&p.name);
            let (both, one) = agreement(&uses(a, &p.name), &uses(b, rp), order, pred);
            fit = (fit.0 + both, fit.1 + one);
        }
        fit
    }

    /// The best of `orders` for a fit: twice what is shared less what one side has only (the
    /// written order's when it agrees fully: none is better).
    fn best_fit(orders: &[Vec<usize>], fit: impl Fn(&Vec<usize>) -> (i64, i64)) -> Option<i64> {
        let score = |o: &Vec<usize>| {
            let (both, one) = fit(o);
            (2 * both - one, one)
        };
        let first = orders.first()?;
        let (s, one) = score(first);
        if is_identity(first) && one == 0 {
            return Some(s);
        }
        orders.iter().map(|o| score(o).0).max()
    }

    /// The argument order of every aligned predicate and action that `--align` gives none: the
    /// one that fits the types and agrees best with how the aligned actions use the aligned
    /// predicates (see [`choose`]).
    fn orders(&mut self) {
        let (c, r) = (self.c, self.r);
        for _ in 0..2 {
            for p in &c.predicates {
                let Some(Some(rn)) = self.out.predicates.get(&p.name) else {
                    continue;
                };
                let Some(q) = r.predicates.iter().find(|q| &q.name == rn) else {
                    continue;
                };
                if self.given.predicates.contains_key(&p.name) {
                    continue;
                }
                let orders = self.orders_for(&p.params, &q.params);
                let choice = choose(&orders, |o| self.predicate_fit(&p.name, rn, Some(o)));
                match choice {
                    Some(o) => self.out.parameters.predicates.insert(p.name.clone(), o),
                    None => self.out.parameters.predicates.remove(&p.name),
                };
            }
            for a in &c.actions {
                let Some(Some(rn)) = self.out.actions.get(&a.name) else {
                    continue;
                };
                let Some(b) = r.actions.iter().find(|b| &b.name == rn) else {
                    continue;
                };
                if self.given.actions.contains_key(&a.name) {
                    continue;
                }
                let orders = self.orders_for(&a.params, &b.params);
                let choice = choose(&orders, |o| self.action_fit(a, b, Some(o)));
                match choice {
                    Some(o) => self.out.parameters.actions.insert(a.name.clone(), o),
                    None => self.out.parameters.actions.remove(&a.name),
                };
            }
        }
    }

    fn taken(map: &BTreeMap<String, Option<String>>) -> BTreeSet<&str> {
        map.values().flatten().map(String::as_str).collect()
    }

    /// By name: equal once lower-cased with `-` as `_`, and of the same arity.
    fn by_name(&mut self) {
        for t in &self.c.types {
            if self.out.types.contains_key(&t.name) {
                continue;
            }
            let taken = Self::taken(&self.out.types);
            if let Some(r) = self
                .r
                .types
                .iter()
                .find(|r| norm(&r.name) == norm(&t.name) && !taken.contains(r.name.as_str()))
            {
                self.out.types.insert(t.name.clone(), Some(r.name.clone()));
            }
        }
        for p in &self.c.predicates {
            if self.out.predicates.contains_key(&p.name) {
                continue;
            }
            let taken = Self::taken(&self.out.predicates);
            if let Some(r) = self.r.predicates.iter().find(|r| {
                norm(&r.name) == norm(&p.name)
                    && r.params.len() == p.params.len()
                    && !taken.contains(r.name.as_str())
            }) {
                self.out
                    .predicates
                    .insert(p.name.clone(), Some(r.name.clone()));
            }
        }
        for a in &self.c.actions {
            if self.out.actions.contains_key(&a.name) {
                continue;
            }
            let taken = Self::taken(&self.out.actions);
            if let Some(r) = self.r.actions.iter().find(|r| {
                norm(&r.name) == norm(&a.name)
                    && r.params.len() == a.params.len()
                    && !taken.contains(r.name.as_str())
            }) {
                self.out
                    .actions
                    .insert(a.name.clone(), Some(r.name.clone()));
            }
        }
    }

    /// Types from the parameters of aligned predicates and actions: each candidate type not yet
    /// aligned takes the reference type it stands for most often (`OBJECT` may take several).
    fn types_by_use(&mut self) {
        let mut votes: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
        let mut vote = |c: &[Param], r: &[Param], order: Option<&Vec<usize>>| {
            for (a, b) in c.iter().zip(placed(r, order.map(|o| inverse(o)).as_ref())) {
                *votes
                    .entry(param_type(a).to_string())
                    .or_default()
                    .entry(param_type(&b).to_string())
                    .or_default() += 1;
            }
        };
        for p in &self.c.predicates {
            if let Some(Some(rn)) = self.out.predicates.get(&p.name) {
                if let Some(r) = self.r.predicates.iter().find(|r| &r.name == rn) {
                    vote(
                        &p.params,
                        &r.params,
                        self.out.parameters.predicates.get(&p.name),
                    );
                }
            }
        }
        for a in &self.c.actions {
            if let Some(Some(rn)) = self.out.actions.get(&a.name) {
                if let Some(r) = self.r.actions.iter().find(|r| &r.name == rn) {
                    vote(
                        &a.params,
                        &r.params,
                        self.out.parameters.actions.get(&a.name),
                    );
                }
            }
        }
        for (ct, rs) in votes {
            if ct == OBJECT || self.out.types.contains_key(&ct) {
                continue;
            }
            let taken = Self::taken(&self.out.types);
            let best = rs.values().max().copied().unwrap_or(0);
            let top: Vec<&String> = rs
                .iter()
                .filter(|(_, &n)| n == best)
                .map(|(t, _)| t)
                .collect();
            if let [t] = top[..] {
                if t == OBJECT || !taken.contains(t.as_str()) {
                    self.out.types.insert(ct, Some(t.clone()));
                }
            }
        }
    }

    /// Predicates left over, by how aligned actions use them (same role, same parameters), then
    /// by name likeness; actions left over, by how they use aligned predicates.
    fn by_behaviour(&mut self) {
        let left: Vec<String> = self
            .c
            .predicates
            .iter()
            .filter(|p| !self.out.predicates.contains_key(&p.name))
            .map(|p| p.name.clone())
            .collect();
        let taken = Self::taken(&self.out.predicates);
        let right: Vec<String> = self
            .r
            .predicates
            .iter()
            .filter(|p| !taken.contains(p.name.as_str()))
            .map(|p| p.name.clone())
            .collect();
        let pairs = pair_by_score(&left, &right, |cp, rp| self.predicate_score(cp, rp));
        for (c, r) in pairs {
            self.out.predicates.insert(c, Some(r));
        }
        let left: Vec<String> = self
            .c
            .actions
            .iter()
            .filter(|a| !self.out.actions.contains_key(&a.name))
            .map(|a| a.name.clone())
            .collect();
        let taken = Self::taken(&self.out.actions);
        let right: Vec<String> = self
            .r
            .actions
            .iter()
            .filter(|a| !taken.contains(a.name.as_str()))
            .map(|a| a.name.clone())
            .collect();
        let pairs = pair_by_score(&left, &right, |ca, ra| self.action_score(ca, ra));
        for (c, r) in pairs {
            self.out.actions.insert(c, Some(r));
        }
    }

    fn predicate_score(&self, cp: &str, rp: &str) -> i64 {
        let (Some(c), Some(r)) = (
            self.c.predicates.iter().find(|p| p.name == cp),
            self.r.predicates.iter().find(|p| p.name == rp),
        ) else {
            return 0;
        };
        // By behaviour, a derived predicate pairs with a derived one only (by name or `--align`
        // it may stand for a plain one).
        if derived(self.c, cp) != derived(self.r, rp) {
            return 0;
        }
        let orders = self.orders_for(&c.params, &r.params);
        let Some(best) = Self::best_fit(&orders, |o| self.predicate_fit(cp, rp, Some(o))) else {
            return 0;
        };
        let mut score = 1 + best;
        let (nc, nr) = (norm(cp), norm(rp));
        if nc.contains(&nr) || nr.contains(&nc) {
            score += 1;
        }
        score.max(0)
    }

    fn action_score(&self, ca: &str, ra: &str) -> i64 {
        let (Some(a), Some(b)) = (
            self.c.actions.iter().find(|x| x.name == ca),
            self.r.actions.iter().find(|x| x.name == ra),
        ) else {
            return 0;
        };
        let orders = self.orders_for(&a.params, &b.params);
        let Some(best) = Self::best_fit(&orders, |o| self.action_fit(a, b, Some(o))) else {
            return 0;
        };
        let mut score = 1 + best;
        let (nc, nr) = (norm(ca), norm(ra));
        if nc.contains(&nr) || nr.contains(&nc) {
            score += 1;
        }
        score.max(0)
    }

    /// Objects by name, then as `b1` and `block1`, each of an aligned type.
    fn objects(&mut self) {
        let right = objects_of(self.r);
        for (c, ct) in objects_of(self.c) {
            if self.out.objects.contains_key(&c) {
                continue;
            }
            let taken = Self::taken(&self.out.objects);
            let free: Vec<&(String, String)> = right
                .iter()
                .filter(|(r, _)| !taken.contains(r.as_str()))
                .collect();
            let type_fits = |rt: &str| self.ty(&ct).is_none_or(|t| t == rt || t == OBJECT);
            let exact = free.iter().find(|(r, _)| norm(r) == norm(&c));
            let short: Vec<_> = free
                .iter()
                .filter(|(r, rt)| abbreviates(&c, r) && type_fits(rt))
                .collect();
            if let Some((r, _)) = exact {
                self.out.objects.insert(c, Some(r.clone()));
            } else if let [(r, _)] = short[..] {
                self.out.objects.insert(c, Some(r.clone()));
            }
        }
    }
}

/// Proposes the alignment of `c` (candidate) with `r` (reference), keeping every entry of
/// `fixed` as given.
pub fn propose(c: &Model, r: &Model, fixed: &Alignment) -> Alignment {
    let mut a = Aligner {
        c,
        r,
        out: fixed.clone(),
        given: fixed.parameters.clone(),
    };
    a.out
        .types
        .entry(OBJECT.into())
        .or_insert(Some(OBJECT.into()));
    a.by_name();
    a.orders();
    a.types_by_use();
    for _ in 0..3 {
        a.by_behaviour();
        a.orders();
        a.types_by_use();
    }
    a.objects();
    a.out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_names_align_as_abbreviations() {
        assert!(abbreviates("b1", "block1"));
        assert!(abbreviates("BLOCK-01", "b1"));
        assert!(!abbreviates("b1", "block2"));
        assert!(!abbreviates("b1", "ball1x"));
        assert_eq!(norm("Pick-Up"), norm("pick_up"));
        assert_eq!(norm("hand-empty"), norm("HANDEMPTY"));
    }

    fn typed(domain: &str) -> Model {
        let d = crate::pddl::Source::new("d.pddl", domain.to_string());
        match crate::pddl::import(&d, None) {
            Ok(i) => i.model,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn an_order_is_proposed_from_types_alone_and_kept_when_given() {
        let c = typed(
            "(define (domain g) (:requirements :typing) (:types ball gripper)
             (:predicates (holding ?g - gripper ?b - ball) (free ?g - gripper))
             (:action grab :parameters (?g - gripper ?b - ball)
              :precondition (free ?g) :effect (and (holding ?g ?b) (not (free ?g)))))",
        );
        let r = typed(
            "(define (domain h) (:requirements :typing) (:types ball gripper)
             (:predicates (holding ?b - ball ?g - gripper) (free ?g - gripper))
             (:action grab :parameters (?b - ball ?g - gripper)
              :precondition (free ?g) :effect (and (holding ?b ?g) (not (free ?g)))))",
        );
        let a = propose(&c, &r, &Alignment::default());
        assert_eq!(a.parameters.predicates.get("holding"), Some(&vec![1, 0]));
        assert_eq!(a.parameters.actions.get("grab"), Some(&vec![1, 0]));
        // Against itself nothing is reordered; a given order is kept as given.
        assert!(propose(&c, &c, &Alignment::default()).parameters.is_empty());
        let mut fixed = Alignment::default();
        fixed.parameters.actions.insert("grab".into(), vec![0, 1]);
        let a = propose(&c, &r, &fixed);
        assert_eq!(a.parameters.actions.get("grab"), Some(&vec![0, 1]));
        assert_eq!(a.parameters.predicates.get("holding"), Some(&vec![1, 0]));
    }

    #[test]
    fn pairing_takes_only_mutual_unique_bests() {
        let l = vec!["a".to_string(), "b".to_string()];
        let r = vec!["x".to_string(), "y".to_string()];
        let p = pair_by_score(&l, &r, |a, b| match (a, b) {
            ("a", "x") => 3,
            ("b", "x") => 2,
            ("b", "y") => 1,
            _ => 0,
        });
        assert_eq!(p, vec![("a".into(), "x".into()), ("b".into(), "y".into())]);
        let tie = pair_by_score(&l, &r, |_, _| 1);
        assert!(tie.is_empty());
    }
}
