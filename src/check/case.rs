//! Declarations that differ only in case. PDDL reads names ignoring case, so `at` and `At`,
//! `ball1` and `Ball1`, or the parameters `from` and `From` are one name in the exported PDDL
//! however the model keeps them apart: each such pair is a case-clash error at the later
//! declaration, naming both. Declarations spelled exactly alike are left to the duplicate checks.

use super::messages;
use crate::diagnostic::Diagnostic;
use crate::model::Model;
use rustc_hash::FxHashMap as HashMap;

/// One declaration: its name, what it is ("predicate"), and where it is: entry `index` of the
/// model's list `list`, or that entry's field `field` (its pointer is written only for a message).
pub(crate) struct Decl<'a> {
    pub name: &'a str,
    pub kind: &'a str,
    pub model: &'a Model,
    pub list: &'static str,
    pub index: usize,
    pub field: Option<&'static str>,
}

impl Decl<'_> {
    fn path(&self) -> String {
        let entry = self.model.pointer(self.list, self.index);
        match self.field {
            Some(f) => format!("{entry}/{f}"),
            None => entry,
        }
    }
}

/// Reports every declaration whose name equals an earlier one's ignoring case but not exactly.
/// The first `seeds` declarations are only compared with (they were reported elsewhere).
pub(crate) fn clashes<'a>(
    decls: impl IntoIterator<Item = Decl<'a>>,
    seeds: usize,
    out: &mut Vec<Diagnostic>,
) {
    let mut first: HashMap<String, Decl<'a>> = HashMap::default();
    for (i, d) in decls.into_iter().enumerate() {
        match first.get(&d.name.to_ascii_lowercase()) {
            Some(f) if f.name != d.name => {
                if i >= seeds {
                    out.push(messages::case_clash(
                        d.path(),
                        d.kind,
                        d.name,
                        f.kind,
                        f.name,
                        &f.path(),
                    ));
                }
            }
            Some(_) => {}
            None => {
                first.insert(d.name.to_ascii_lowercase(), d);
            }
        }
    }
}

/// A variable (parameter or quantified variable) whose name equals one already in scope ignoring
/// case but not exactly.
pub(crate) fn variable_clash<'s>(
    scope: impl IntoIterator<Item = &'s str>,
    name: &str,
) -> Option<&'s str> {
    scope
        .into_iter()
        .find(|v| *v != name && v.eq_ignore_ascii_case(name))
}
