//! What every family of fixes reads: the model, its index, its entries by pointer, and helpers to
//! type an argument and to turn an edited copy of the model into a patch.

use super::entries::{entries_in, replacements, section_of, Entry, Place, Section};
use crate::check::index::Index;
use crate::diagnostic::{Applicability, Fix};
use crate::model::{Literal, Model, PredicateDecl, OBJECT};
use crate::patch::Op;
use std::collections::HashMap;

pub(crate) struct Ctx<'m> {
    pub m: &'m Model,
    pub ix: &'m Index<'m>,
    pub entries: Vec<Entry>,
    by_pointer: HashMap<String, usize>,
}

impl<'m> Ctx<'m> {
    /// The context for fixing findings at `pointers`: only the sections they point into are
    /// listed (an action, a declaration list, the problem).
    pub fn new<'p>(
        m: &'m Model,
        ix: &'m Index<'m>,
        pointers: impl IntoIterator<Item = &'p str>,
    ) -> Ctx<'m> {
        let sections: std::collections::BTreeSet<Section> = pointers
            .into_iter()
            .filter_map(|p| section_of(m, p))
            .collect();
        let entries = entries_in(m, &|s| sections.contains(&s));
        let by_pointer = entries
            .iter()
            .enumerate()
            .map(|(i, e)| (e.pointer.clone(), i))
            .collect();
        Ctx {
            m,
            ix,
            entries,
            by_pointer,
        }
    }

    /// The entry at a finding's pointer (one of those the context was made for).
    pub fn at(&self, pointer: &str) -> Option<&Entry> {
        self.by_pointer.get(pointer).map(|&i| &self.entries[i])
    }

    /// The plain literal at a place, with the action it is in (`None` in the problem).
    pub fn literal(&self, place: Place) -> Option<(Option<usize>, &'m Literal)> {
        let m = self.m;
        match place {
            Place::Precondition(a, j) => Some((Some(a), &m.actions[a].preconditions[j])),
            Place::Effect(a, j) => Some((Some(a), &m.actions[a].effects[j])),
            Place::Init(i) => Some((None, &m.problem.init[i])),
            Place::Goal(i) => Some((None, &m.problem.goal[i])),
            _ => None,
        }
    }

    /// The types of an argument: a parameter's inside an action, else a constant's or object's.
    pub fn arg_types(&self, action: Option<usize>, arg: &str) -> Option<Vec<String>> {
        if let Some(a) = action {
            if let Some(p) = self.m.actions[a].params.iter().find(|p| p.name == arg) {
                return Some(if p.types.is_empty() {
                    vec![OBJECT.to_string()]
                } else {
                    p.types.clone()
                });
            }
            return self
                .ix
                .constants
                .get(arg)
                .map(|(_, c)| vec![c.ty_or_object().to_string()]);
        }
        self.ix
            .object(arg)
            .map(|o| vec![o.ty_or_object().to_string()])
    }

    /// The argument fits slot `k` of the declaration.
    pub fn arg_fits(
        &self,
        action: Option<usize>,
        arg: &str,
        decl: &PredicateDecl,
        k: usize,
    ) -> bool {
        let Some(slot) = decl.params.get(k) else {
            return false;
        };
        if slot.types.is_empty() {
            return self.arg_types(action, arg).is_some();
        }
        self.arg_types(action, arg)
            .is_some_and(|t| self.ix.types.fits(&t, &slot.types))
    }

    /// Every argument of the literal fits the declaration, in number and types.
    pub fn fits(&self, action: Option<usize>, args: &[String], decl: &PredicateDecl) -> bool {
        args.len() == decl.params.len()
            && args
                .iter()
                .enumerate()
                .all(|(k, x)| self.arg_fits(action, x, decl, k))
    }

    /// A fix that edits a copy of the model and replaces the entries that changed.
    pub fn edit(
        &self,
        title: String,
        applicability: Applicability,
        f: impl FnOnce(&mut Model),
    ) -> Option<Fix> {
        let mut copy = self.m.clone();
        f(&mut copy);
        let ops = replacements(self.m, &copy)?;
        (!ops.is_empty()).then(|| Fix::new(title, applicability, ops))
    }

    /// A fix that replaces the literal at `e` with `lit`.
    pub fn replace_literal(
        &self,
        e: &Entry,
        lit: &Literal,
        title: String,
        app: Applicability,
    ) -> Fix {
        Fix::new(
            title,
            app,
            vec![Op::replace(e.pointer.clone(), lit.to_string())],
        )
    }

    /// Every name declared anywhere (types, constants, objects, predicates, actions, parameters),
    /// compared ignoring case, for picking a fresh one.
    pub fn taken(&self) -> std::collections::HashSet<String> {
        let m = self.m;
        m.types
            .iter()
            .map(|t| t.name.clone())
            .chain(
                m.constants
                    .iter()
                    .chain(&m.problem.objects)
                    .map(|o| o.name.clone()),
            )
            .chain(m.predicates.iter().map(|p| p.name.clone()))
            .chain(m.actions.iter().map(|a| a.name.clone()))
            .chain(
                m.actions
                    .iter()
                    .flat_map(|a| a.params.iter().map(|p| p.name.clone())),
            )
            .map(|s| s.to_lowercase())
            .collect()
    }

    /// `base` followed by the smallest index that makes it a name nothing else has.
    pub fn fresh(&self, base: &str) -> String {
        let taken = self.taken();
        (1..)
            .map(|n| format!("{base}{n}"))
            .find(|c| !taken.contains(&c.to_lowercase()))
            .unwrap_or_else(|| format!("{base}_new"))
    }
}

/// Removes entries by pointer: the removals of one list go from the highest index down, so each
/// pointer still names the entry as written when it is applied.
pub(crate) fn removals(mut pointers: Vec<String>) -> Vec<Op> {
    pointers.sort_by(|a, b| {
        let key = |p: &str| super::entries::list_of(p).map(|(l, i)| (l.to_string(), i));
        key(b).cmp(&key(a))
    });
    pointers.dedup();
    pointers.into_iter().map(Op::remove).collect()
}
