//! Look-up tables built once per check: types (with their merged parents), predicates, constants,
//! objects, and which predicates appear in preconditions, effects and the initial state.

use crate::model::{Literal, Model, ObjectDecl, PredicateDecl, OBJECT};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// The declared type hierarchy. A type declared twice keeps its first parent, except that a root
/// declaration (`AREA` or `AREA: OBJECT`) is refined by a later one with a real parent
/// (`AREA: SURFACE`), as in the IPC Storage domain.
#[derive(Debug, Default)]
pub(crate) struct TypeIndex<'m> {
    parent: HashMap<&'m str, Option<&'m str>>,
    /// Upper-cased name -> declared name (first declaration), for case-insensitive look-ups.
    upper: HashMap<String, &'m str>,
}

/// The parent of a declaration, with `OBJECT` (the implicit root) normalised to `None`.
pub(crate) fn root_normalised(parent: Option<&str>) -> Option<&str> {
    parent.filter(|p| *p != OBJECT)
}

impl<'m> TypeIndex<'m> {
    pub fn new(model: &'m Model) -> TypeIndex<'m> {
        let mut parent: HashMap<&'m str, Option<&'m str>> =
            HashMap::with_capacity_and_hasher(model.types.len() + 1, Default::default());
        let mut upper =
            HashMap::with_capacity_and_hasher(model.types.len() + 1, Default::default());
        for t in &model.types {
            let p = root_normalised(t.parent.as_deref());
            match parent.get_mut(t.name.as_str()) {
                None => {
                    parent.insert(t.name.as_str(), p);
                }
                Some(slot @ None) => *slot = p,
                Some(Some(_)) => {}
            }
            upper
                .entry(t.name.to_uppercase())
                .or_insert(t.name.as_str());
        }
        parent.insert(OBJECT, None);
        upper.entry(OBJECT.to_string()).or_insert(OBJECT);
        TypeIndex { parent, upper }
    }

    /// Whether the type is declared (`OBJECT` always is).
    pub fn contains(&self, ty: &str) -> bool {
        self.parent.contains_key(ty)
    }

    /// The merged parent of a declared type (`None` for roots and undeclared types).
    pub fn parent(&self, ty: &str) -> Option<&'m str> {
        self.parent.get(ty).copied().flatten()
    }

    /// The declared type whose name equals `name` ignoring case.
    pub fn ignoring_case(&self, name: &str) -> Option<&'m str> {
        if let Some((k, _)) = self.parent.get_key_value(name) {
            return Some(k);
        }
        self.upper.get(&name.to_uppercase()).copied()
    }

    /// Whether `sub` equals `sup` or descends from it; every type descends from `OBJECT`.
    /// Bounded by the number of types, so cycles cannot loop.
    pub fn is_subtype(&self, sub: &str, sup: &str) -> bool {
        if sub == sup || sup == OBJECT {
            return true;
        }
        let mut cur = sub;
        for _ in 0..self.parent.len() {
            match self.parent(cur) {
                Some(p) if p == sup => return true,
                Some(p) => cur = p,
                None => return false,
            }
        }
        false
    }

    /// Whether every type in `arg` (a parameter's types, `either` when several) fits the slot
    /// `slot` (a predicate parameter's types: empty = OBJECT, several = `either`). Undeclared types
    /// are reported elsewhere, so they count as fitting here (no cascade); so does an empty `arg`
    /// (an untyped parameter, reported as such).
    pub fn fits<A: AsRef<str>, S: AsRef<str>>(&self, arg: &[A], slot: &[S]) -> bool {
        if slot.is_empty() || slot.iter().any(|s| !self.contains(s.as_ref())) {
            return true;
        }
        arg.iter().all(|a| {
            let a = a.as_ref();
            !self.contains(a) || slot.iter().any(|s| self.is_subtype(a, s.as_ref()))
        })
    }
}

/// How a predicate is used across the model.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Usage {
    /// The first action (model position) using it in a precondition or effect.
    pub first_action: Option<usize>,
    pub in_precondition: bool,
    pub in_add_effect: bool,
    pub in_del_effect: bool,
    pub in_problem: bool,
}

/// What the parts beyond STRIPS use: formula literals are required (conditions), effect literals
/// inside `forall`/`when` add or delete, a derived predicate is produced (made true or false) by
/// its rules and requires what its body mentions, goal formulas belong to the problem.
fn beyond_strips_usage<'m>(model: &'m Model, usage: &mut HashMap<&'m str, Usage>) {
    let mut bound = Vec::new();
    for (ai, a) in model.actions.iter().enumerate() {
        for f in &a.precondition_formulas {
            f.walk(&mut bound, &mut |l, _| {
                let u = usage.entry(l.predicate.as_str()).or_default();
                u.first_action.get_or_insert(ai);
                u.in_precondition = true;
            });
        }
        for e in &a.compound_effects {
            e.walk(&mut bound, &mut |l, effect, _| {
                let u = usage.entry(l.predicate.as_str()).or_default();
                u.first_action.get_or_insert(ai);
                match (effect, l.negated) {
                    (false, _) => u.in_precondition = true,
                    (true, true) => u.in_del_effect = true,
                    (true, false) => u.in_add_effect = true,
                }
            });
        }
    }
    for d in &model.derived {
        let u = usage.entry(d.name.as_str()).or_default();
        u.in_add_effect = true;
        u.in_del_effect = true;
        d.formula.walk(&mut bound, &mut |l, _| {
            usage
                .entry(l.predicate.as_str())
                .or_default()
                .in_precondition = true;
        });
    }
    for f in &model.problem.goal_formulas {
        f.walk(&mut bound, &mut |l, _| {
            usage.entry(l.predicate.as_str()).or_default().in_problem = true;
        });
    }
}

/// Every table the checks need, built in one pass over the model.
pub(crate) struct Index<'m> {
    pub types: TypeIndex<'m>,
    /// First declaration of each predicate name, with its position.
    pub predicates: HashMap<&'m str, (usize, &'m PredicateDecl)>,
    /// First declaration of each action name.
    pub actions: HashMap<&'m str, usize>,
    pub constants: HashMap<&'m str, (usize, &'m ObjectDecl)>,
    pub objects: HashMap<&'m str, (usize, &'m ObjectDecl)>,
    pub usage: HashMap<&'m str, Usage>,
    /// Positive facts of the initial state.
    pub init_true: HashSet<(&'m str, &'m [String])>,
    /// The ground terms the initial state gives a numeric value (`costs.rs`), built on first use.
    pub numeric_values: std::cell::OnceCell<HashSet<String>>,
}

fn first_by_name<'m, T>(
    items: &'m [T],
    name: impl Fn(&'m T) -> &'m str,
) -> HashMap<&'m str, (usize, &'m T)> {
    let mut map = HashMap::with_capacity_and_hasher(items.len(), Default::default());
    for (i, it) in items.iter().enumerate() {
        map.entry(name(it)).or_insert((i, it));
    }
    map
}

impl<'m> Index<'m> {
    pub fn new(model: &'m Model) -> Index<'m> {
        let mut usage: HashMap<&'m str, Usage> =
            HashMap::with_capacity_and_hasher(model.predicates.len(), Default::default());
        let mut actions =
            HashMap::with_capacity_and_hasher(model.actions.len(), Default::default());
        for (ai, a) in model.actions.iter().enumerate() {
            actions.entry(a.name.as_str()).or_insert(ai);
            for l in &a.preconditions {
                let u = usage.entry(l.predicate.as_str()).or_default();
                u.first_action.get_or_insert(ai);
                u.in_precondition = true;
            }
            for l in &a.effects {
                let u = usage.entry(l.predicate.as_str()).or_default();
                u.first_action.get_or_insert(ai);
                if l.negated {
                    u.in_del_effect = true;
                } else {
                    u.in_add_effect = true;
                }
            }
        }
        beyond_strips_usage(model, &mut usage);
        let mut init_true =
            HashSet::with_capacity_and_hasher(model.problem.init.len(), Default::default());
        for l in model.problem.init.iter().chain(&model.problem.goal) {
            usage.entry(l.predicate.as_str()).or_default().in_problem = true;
        }
        for l in &model.problem.init {
            if !l.negated {
                init_true.insert((l.predicate.as_str(), l.args.as_slice()));
            }
        }
        Index {
            types: TypeIndex::new(model),
            predicates: first_by_name(&model.predicates, |p| p.name.as_str()),
            actions,
            constants: first_by_name(&model.constants, |c| c.name.as_str()),
            objects: first_by_name(&model.problem.objects, |o| o.name.as_str()),
            usage,
            init_true,
            numeric_values: std::cell::OnceCell::new(),
        }
    }

    /// The problem object, else the domain constant, named `name` (its first declaration).
    pub fn object(&self, name: &str) -> Option<&'m ObjectDecl> {
        self.objects
            .get(name)
            .or_else(|| self.constants.get(name))
            .map(|&(_, o)| o)
    }

    /// Whether the positive version of `l` is a fact of the initial state.
    pub fn in_init(&self, l: &Literal) -> bool {
        self.init_true
            .contains(&(l.predicate.as_str(), l.args.as_slice()))
    }

    /// Whether the literal holds in the initial state under the closed world assumption.
    pub fn holds_in_init(&self, l: &Literal) -> bool {
        let positive = if l.is_equality() {
            l.args.len() == 2 && l.args[0] == l.args[1]
        } else {
            self.in_init(l)
        };
        positive != l.negated
    }
}
