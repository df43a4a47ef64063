//! The entries of a model with their JSON pointers into the model as written and their canonical
//! text, and the patch that turns one model's entries into another's.

use crate::model::Model;
use crate::patch::Op;
use serde_json::Value;

/// What an entry is, with its index in the model's list (`action` for the action's own entries).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Place {
    Type(usize),
    Constant(usize),
    Predicate(usize),
    Function(usize),
    DerivedSignature(usize),
    DerivedFormula(usize),
    Signature(usize),
    /// Plain literal `j` of action `a`'s preconditions.
    Precondition(usize, usize),
    Effect(usize, usize),
    /// A precondition or effect entry that is not a plain literal.
    ActionFormula(usize),
    Cost(usize),
    Object(usize),
    Init(usize),
    NumericInit(usize),
    Goal(usize),
    GoalFormula(usize),
}

/// One entry: where it is in the file as written, what it is, and its text in canonical form.
#[derive(Clone, Debug)]
pub(crate) struct Entry {
    pub pointer: String,
    pub place: Place,
    pub value: Value,
}

fn text(s: impl ToString) -> Value {
    Value::String(s.to_string())
}

/// The parts of a model its entries are listed by: each declaration list, each action, the problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Section {
    Types,
    Constants,
    Predicates,
    Functions,
    Derived,
    Action(usize),
    Problem,
}

/// The section a pointer into the model as written points into.
pub(crate) fn section_of(m: &Model, pointer: &str) -> Option<Section> {
    let mut tokens = pointer.strip_prefix('/')?.split('/');
    Some(match tokens.next()? {
        "types" => Section::Types,
        "constants" => Section::Constants,
        "predicates" => Section::Predicates,
        "functions" => Section::Functions,
        "derived" => Section::Derived,
        "problem" => Section::Problem,
        "actions" => {
            let source: usize = tokens.next()?.parse().ok()?;
            let ai =
                (0..m.actions.len()).find(|&ai| m.source_map.original("/actions", ai) == source);
            Section::Action(if m.source_map.is_identity() {
                source
            } else {
                ai?
            })
        }
        _ => return None,
    })
}

/// Every entry of the model, in model order.
pub(crate) fn entries(m: &Model) -> Vec<Entry> {
    entries_in(m, &|_| true)
}

/// The entries of the sections `want` takes, in model order.
pub(crate) fn entries_in(m: &Model, want: &dyn Fn(Section) -> bool) -> Vec<Entry> {
    let mut out = Vec::new();
    let mut push = |pointer: String, place: Place, value: Value| {
        out.push(Entry {
            pointer,
            place,
            value,
        })
    };
    if want(Section::Types) {
        for (i, t) in m.types.iter().enumerate() {
            push(m.pointer("/types", i), Place::Type(i), text(t));
        }
    }
    if want(Section::Constants) {
        for (i, c) in m.constants.iter().enumerate() {
            push(m.pointer("/constants", i), Place::Constant(i), text(c));
        }
    }
    if want(Section::Predicates) {
        for (i, p) in m.predicates.iter().enumerate() {
            push(m.pointer("/predicates", i), Place::Predicate(i), text(p));
        }
    }
    if want(Section::Functions) {
        for (i, f) in m.functions.iter().enumerate() {
            push(m.pointer("/functions", i), Place::Function(i), text(f));
        }
    }
    if want(Section::Derived) {
        for (i, d) in m.derived.iter().enumerate() {
            let at = m.pointer("/derived", i);
            push(
                format!("{at}/signature"),
                Place::DerivedSignature(i),
                text(d.signature()),
            );
            push(
                format!("{at}/formula"),
                Place::DerivedFormula(i),
                text(&d.formula),
            );
        }
    }
    for (ai, a) in m.actions.iter().enumerate() {
        if !want(Section::Action(ai)) {
            continue;
        }
        push(
            m.action_pointer(ai, "signature"),
            Place::Signature(ai),
            text(a.signature()),
        );
        let pre = m.action_pointer(ai, "preconditions");
        for (j, l) in a.preconditions.iter().enumerate() {
            push(m.pointer(&pre, j), Place::Precondition(ai, j), text(l));
        }
        for (j, f) in a.precondition_formulas.iter().enumerate() {
            let at = m.adl_pointer(&pre, a.preconditions.len(), j);
            push(at, Place::ActionFormula(ai), text(f));
        }
        let eff = m.action_pointer(ai, "effects");
        for (j, l) in a.effects.iter().enumerate() {
            push(m.pointer(&eff, j), Place::Effect(ai, j), text(l));
        }
        for (j, e) in a.compound_effects.iter().enumerate() {
            let at = m.adl_pointer(&eff, a.effects.len(), j);
            push(at, Place::ActionFormula(ai), text(e));
        }
        if let Some(c) = &a.cost {
            let v = match c {
                crate::model::Cost::Number(n) => Value::from(*n),
                c => text(c),
            };
            push(m.action_pointer(ai, "cost"), Place::Cost(ai), v);
        }
    }
    let p = &m.problem;
    if !want(Section::Problem) {
        return out;
    }
    for (i, o) in p.objects.iter().enumerate() {
        push(m.pointer("/problem/objects", i), Place::Object(i), text(o));
    }
    for (i, l) in p.init.iter().enumerate() {
        push(m.pointer("/problem/init", i), Place::Init(i), text(l));
    }
    for (i, f) in p.numeric_init.iter().enumerate() {
        let at = m.adl_pointer("/problem/init", p.init.len(), i);
        push(at, Place::NumericInit(i), text(f));
    }
    for (i, l) in p.goal.iter().enumerate() {
        push(m.pointer("/problem/goal", i), Place::Goal(i), text(l));
    }
    for (i, f) in p.goal_formulas.iter().enumerate() {
        let at = m.adl_pointer("/problem/goal", p.goal.len(), i);
        push(at, Place::GoalFormula(i), text(f));
    }
    out
}

/// The `replace` operations that turn `before`'s entries into `after`'s, for two models with the
/// same entries in the same places (an edit that renames or retypes, adding or removing nothing).
/// `None` when the two differ in shape.
pub(crate) fn replacements(before: &Model, after: &Model) -> Option<Vec<Op>> {
    let (a, b) = (entries(before), entries(after));
    if a.len() != b.len() {
        return None;
    }
    let mut ops = Vec::new();
    for (x, y) in a.iter().zip(&b) {
        if x.place != y.place {
            return None;
        }
        if x.value != y.value {
            ops.push(Op::replace(x.pointer.clone(), y.value.clone()));
        }
    }
    Some(ops)
}

/// The pointer of the list an entry pointer is in and the entry's index (`/a/b/3` -> `/a/b`, 3).
pub(crate) fn list_of(pointer: &str) -> Option<(&str, usize)> {
    let (list, i) = pointer.rsplit_once('/')?;
    Some((list, i.parse().ok()?))
}
