//! The JSON domain model: the LLM-facing contract (domain + problem, actions as function signatures).
//!
//! This module owns the in-memory model and its canonical text forms. It knows nothing of PDDL syntax,
//! checks, planners or terminals. `read` turns untrusted JSON text into a `Model` plus diagnostics (with
//! `read_fields`, the readers of one field or list, and `read_adl`, the parts beyond STRIPS);
//! `write` turns a `Model` back into canonical JSON; `syntax` parses the signature and literal strings;
//! `resolve` gives every reference the spelling of its declaration, as PDDL ignores case in names.

pub mod diff;
pub mod extract;
pub mod features;
pub mod formula;
pub mod formula_syntax;
pub mod read;
mod read_adl;
mod read_fields;
pub mod resolve;
pub mod source_map;
pub mod strata;
pub mod syntax;
pub mod write;

pub use features::Features;
pub use formula::{Cost, Derived, Effect, Formula, FunctionDecl, NumericFact};
pub use read::{read_model, read_model_value, read_model_value_reusing, ReadOutcome};
pub use source_map::SourceMap;
pub use write::{to_json_string, to_json_value};

use std::fmt;

/// The implicit root of the type hierarchy.
pub const OBJECT: &str = "OBJECT";

/// The predicate name used for equality literals (`a == b`, PDDL `(= a b)`).
pub const EQUALITY: &str = "=";

/// A whole model: one domain and one problem.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Model {
    pub domain: String,
    pub types: Vec<TypeDecl>,
    pub constants: Vec<ObjectDecl>,
    pub predicates: Vec<PredicateDecl>,
    /// Numeric functions (for action costs); empty for a STRIPS model.
    pub functions: Vec<FunctionDecl>,
    /// Derived predicates' rules; empty for a STRIPS model.
    pub derived: Vec<Derived>,
    pub actions: Vec<Action>,
    pub problem: Problem,
    /// Where the model came from (imported from PDDL or not; `"origin": "pddl"` in the JSON). Not
    /// part of the model's meaning: ignored by `PartialEq`.
    pub origin: Origin,
    /// Where model list positions come from in the source JSON (only differs from identity when the
    /// reader skipped unreadable entries). Not part of the model's meaning: ignored by `PartialEq`.
    pub source_map: SourceMap,
}

/// `"CHILD: PARENT"` or `"ROOT"`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TypeDecl {
    pub name: String,
    pub parent: Option<String>,
}

/// `"name: TYPE"` — an object of the problem or a constant of the domain. `ty` is `None` when no type
/// was written (PDDL treats that as `object`).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ObjectDecl {
    pub name: String,
    pub ty: Option<String>,
}

/// A typed parameter `name: TYPE`. `types` is empty when untyped, and holds several entries for
/// PDDL's `(either A B)`, written `name: A | B`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Param {
    pub name: String,
    pub types: Vec<String>,
}

/// `"at(ball: BALL, room: ROOM)"`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PredicateDecl {
    pub name: String,
    pub params: Vec<Param>,
}

/// One action schema. Its precondition is the conjunction of `preconditions` (plain literals, the
/// cheap view the STRIPS paths read) and `precondition_formulas`; its effect is `effects` (plain
/// literals) together with `compound_effects`. The JSON lists hold both, literals first.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Action {
    pub name: String,
    pub params: Vec<Param>,
    pub description: Option<String>,
    pub preconditions: Vec<Literal>,
    pub effects: Vec<Literal>,
    /// Precondition entries that are not plain literals (conjoined with `preconditions`).
    pub precondition_formulas: Vec<Formula>,
    /// Effect entries that are not plain literals (`forall`, `when`, `and` inside them).
    pub compound_effects: Vec<Effect>,
    /// `(increase (total-cost) ...)`; `None` when the action has no cost.
    pub cost: Option<Cost>,
}

/// `name(arg, ...)`, possibly negated; equality is the predicate [`EQUALITY`] with two arguments.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Literal {
    pub negated: bool,
    pub predicate: String,
    pub args: Vec<String>,
}

/// The problem: objects, initial state and goal. The goal is the conjunction of `goal` (plain
/// literals) and `goal_formulas`; the initial state is `init` with the values of `numeric_init`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Problem {
    pub name: String,
    pub objects: Vec<ObjectDecl>,
    pub init: Vec<Literal>,
    pub goal: Vec<Literal>,
    /// Goal entries that are not plain literals.
    pub goal_formulas: Vec<Formula>,
    /// `road_length(a, b) = 7`: initial values of numeric functions.
    pub numeric_init: Vec<NumericFact>,
    /// `(:metric minimize (total-cost))`.
    pub minimize_total_cost: bool,
}

/// Where a model came from: `imported` when the PDDL importer built it (the checks then report
/// legal PDDL that the paper's rules reject, such as an object named like its type, as warnings).
/// `findings` are the faults the importer found in the PDDL files that the model, as built, no
/// longer shows (a problem naming another domain, a constant the domain uses but only the problem
/// declares): they travel with the model (`"origin": {"from": "pddl", "findings": [...]}` in the
/// JSON) and `check` reports them first, so every screen and report that checks the model lists them.
#[derive(Clone, Debug, Default)]
pub struct Origin {
    pub imported: bool,
    pub findings: Vec<crate::diagnostic::Diagnostic>,
}

impl PartialEq for Origin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
impl Eq for Origin {}

impl PartialEq for SourceMap {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
impl Eq for SourceMap {}

impl Param {
    pub fn new(name: impl Into<String>, ty: impl Into<String>) -> Param {
        Param {
            name: name.into(),
            types: vec![ty.into()],
        }
    }
    pub fn untyped(name: impl Into<String>) -> Param {
        Param {
            name: name.into(),
            types: Vec::new(),
        }
    }
    /// The single declared type, if exactly one.
    pub fn ty(&self) -> Option<&str> {
        match self.types.as_slice() {
            [t] => Some(t),
            _ => None,
        }
    }
}

impl ObjectDecl {
    pub fn new(name: impl Into<String>, ty: impl Into<String>) -> ObjectDecl {
        ObjectDecl {
            name: name.into(),
            ty: Some(ty.into()),
        }
    }
    /// The declared type, `OBJECT` when none was written.
    pub fn ty_or_object(&self) -> &str {
        self.ty.as_deref().unwrap_or(OBJECT)
    }
}

impl Literal {
    pub fn pos(predicate: impl Into<String>, args: &[&str]) -> Literal {
        Literal {
            negated: false,
            predicate: predicate.into(),
            args: args.iter().map(|s| s.to_string()).collect(),
        }
    }
    pub fn neg(predicate: impl Into<String>, args: &[&str]) -> Literal {
        Literal {
            negated: true,
            ..Literal::pos(predicate, args)
        }
    }
    pub fn is_equality(&self) -> bool {
        self.predicate == EQUALITY
    }
}

impl Model {
    /// The predicates some action's effect adds or deletes (conditional and quantified effects
    /// included): every other predicate keeps its initial state.
    pub fn changed_predicates(&self) -> std::collections::HashSet<&str> {
        let mut out: std::collections::HashSet<&str> = self
            .actions
            .iter()
            .flat_map(|a| a.effects.iter().map(|l| l.predicate.as_str()))
            .collect();
        for x in &self.actions {
            for e in &x.compound_effects {
                e.walk(&mut Vec::new(), &mut |l, is_effect, _| {
                    if is_effect {
                        out.insert(l.predicate.as_str());
                    }
                });
            }
        }
        out
    }

    /// The action with this name (first one, if duplicated).
    pub fn action(&self, name: &str) -> Option<&Action> {
        self.actions.iter().find(|a| a.name == name)
    }
    /// The predicate declaration with this name (first one, if duplicated).
    pub fn predicate(&self, name: &str) -> Option<&PredicateDecl> {
        self.predicates.iter().find(|p| p.name == name)
    }
    /// JSON pointer of entry `index` of the list at `list` (e.g. `/actions/2/effects`), in source positions.
    pub fn pointer(&self, list: &str, index: usize) -> String {
        format!("{list}/{}", self.source_map.original(list, index))
    }
    /// JSON pointer of action `i`'s field, e.g. `action_pointer(1, "signature")`.
    pub fn action_pointer(&self, action: usize, field: &str) -> String {
        format!("{}/{field}", self.pointer("/actions", action))
    }
    /// JSON pointer of formula entry `j` (an action's `precondition_formulas` or `compound_effects`,
    /// the problem's `goal_formulas` or `numeric_init`) of the list at `list`, which holds
    /// `literals` plain literals.
    pub fn adl_pointer(&self, list: &str, literals: usize, j: usize) -> String {
        format!(
            "{list}/{}",
            self.source_map.original_formula(list, literals, j)
        )
    }
    /// JSON pointer of literal `j` in action `i`'s `field` (`preconditions` or `effects`).
    pub fn literal_pointer(&self, action: usize, field: &str, j: usize) -> String {
        let list = self.action_pointer(action, field);
        self.pointer(&list, j)
    }
}

/// Lets callers walk the parent chain of declared types without cloning.
#[derive(Debug, Default, Clone)]
pub struct TypeTable {
    parent: std::collections::HashMap<String, Option<String>>,
}

impl TypeTable {
    /// Builds the table from declarations; the first declaration of a name wins.
    pub fn new(types: &[TypeDecl]) -> TypeTable {
        let mut parent = std::collections::HashMap::with_capacity(types.len() + 1);
        for t in types {
            parent
                .entry(t.name.clone())
                .or_insert_with(|| t.parent.clone());
        }
        parent.entry(OBJECT.to_string()).or_insert(None);
        TypeTable { parent }
    }
    /// Whether the type is declared (`OBJECT` always is).
    pub fn contains(&self, ty: &str) -> bool {
        self.parent.contains_key(ty)
    }
    /// Whether `sub` equals `sup` or descends from it. Every type descends from `OBJECT`. Safe on cycles.
    pub fn is_subtype(&self, sub: &str, sup: &str) -> bool {
        if sub == sup || sup == OBJECT {
            return true;
        }
        let mut cur = sub;
        for _ in 0..=self.parent.len() {
            match self.parent.get(cur) {
                Some(Some(p)) if p == sup => return true,
                Some(Some(p)) => cur = p,
                _ => return false,
            }
        }
        false
    }
    /// `ty` and the types it descends from, nearest first, as [`TypeTable::is_subtype`] walks them
    /// (without `OBJECT` unless declared on the way). Safe on cycles.
    pub fn ancestors<'a>(&'a self, ty: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        let mut cur = Some(ty);
        let mut left = self.parent.len() + 1;
        std::iter::from_fn(move || {
            let t = cur.take()?;
            if left > 0 {
                left -= 1;
                cur = self.parent.get(t).and_then(|p| p.as_deref());
            }
            Some(t)
        })
    }
    /// The declared names (including `OBJECT`), unordered.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.parent.keys().map(String::as_str)
    }
}

// ---- canonical text forms (what `write` emits and `syntax` reads back) ----

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name)?;
        if !self.types.is_empty() {
            write!(f, ": {}", self.types.join(" | "))?;
        }
        Ok(())
    }
}

fn write_params(f: &mut fmt::Formatter<'_>, name: &str, params: &[Param]) -> fmt::Result {
    write!(f, "{name}(")?;
    for (i, p) in params.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{p}")?;
    }
    f.write_str(")")
}

impl fmt::Display for PredicateDecl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_params(f, &self.name, &self.params)
    }
}

impl Action {
    /// The signature string, e.g. `pick(ball: BALL, room: ROOM)`.
    pub fn signature(&self) -> String {
        struct Sig<'a>(&'a Action);
        impl fmt::Display for Sig<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write_params(f, &self.0.name, &self.0.params)
            }
        }
        Sig(self).to_string()
    }
}

impl fmt::Display for Literal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_equality() && self.args.len() == 2 {
            let op = if self.negated { "!=" } else { "==" };
            return write!(f, "{} {op} {}", self.args[0], self.args[1]);
        }
        if self.negated {
            f.write_str("not ")?;
        }
        write!(f, "{}({})", self.predicate, self.args.join(", "))
    }
}

impl fmt::Display for TypeDecl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.parent {
            Some(p) => write!(f, "{}: {p}", self.name),
            None => f.write_str(&self.name),
        }
    }
}

impl fmt::Display for ObjectDecl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.ty {
            Some(t) => write!(f, "{}: {t}", self.name),
            None => f.write_str(&self.name),
        }
    }
}
