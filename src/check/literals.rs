//! Checks one atom against the declarations, shared by the checks of actions, formulas, costs and
//! the problem: its predicate and arity, each argument of a lifted literal (a parameter, a
//! constant, a type written in its place), each argument of a ground atom (a declared object of the
//! right type), and the detail sentences that list type mismatches.

use super::index::Index;
use super::messages;
use crate::diagnostic::Diagnostic;
use crate::model::{Action, Literal, Param, PredicateDecl, EQUALITY};

/// Looks the literal's predicate up and checks its arity. Returns the declaration when the
/// arguments can be matched one to one with its parameters. Shared with the problem checks.
pub(crate) fn predicate_of<'m>(
    ix: &Index<'m>,
    l: &Literal,
    path: &dyn Fn() -> String,
    out: &mut Vec<Diagnostic>,
) -> Option<&'m PredicateDecl> {
    if l.is_equality() {
        if l.args.len() != 2 {
            out.push(messages::predicate_mismatch(
                path(),
                EQUALITY,
                &format!(
                    "an equality compares exactly 2 arguments, here {}",
                    l.args.len()
                ),
            ));
        }
        return None;
    }
    let Some(&(_, decl)) = ix.predicates.get(l.predicate.as_str()) else {
        out.push(messages::missing_predicate(path(), &l.predicate));
        return None;
    };
    if decl.params.len() != l.args.len() {
        out.push(messages::predicate_mismatch(
            path(),
            &l.predicate,
            &format!(
                "it is defined with {} parameter{} but used with {} argument{}",
                decl.params.len(),
                plural(decl.params.len()),
                l.args.len(),
                plural(l.args.len())
            ),
        ));
        return None;
    }
    Some(decl)
}

pub(crate) fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// One mismatch for a detail sentence: `'room' of type 'ROOM' is argument 1 where 'BALL' is expected`.
pub(crate) fn mismatch<S: AsRef<str>>(
    detail: &mut String,
    arg: &str,
    arg_types: &[S],
    k: usize,
    slot: &[String],
) {
    if !detail.is_empty() {
        detail.push_str("; ");
    }
    let types: Vec<&str> = arg_types.iter().map(AsRef::as_ref).collect();
    detail.push_str(&format!(
        "'{arg}' of type '{}' is argument {} where '{}' is expected",
        types.join(" | "),
        k + 1,
        slot.join("' or '")
    ));
}

pub(crate) fn literal(
    ix: &Index,
    a: &Action,
    l: &Literal,
    path: &dyn Fn() -> String,
    out: &mut Vec<Diagnostic>,
) {
    let decl = predicate_of(ix, l, path, out);
    let mut detail = String::new();
    for (k, arg) in l.args.iter().enumerate() {
        let slot = decl.map(|d| d.params[k].types.as_slice());
        if let Some(p) = a.params.iter().find(|p| p.name == *arg) {
            if let Some(slot) = slot.filter(|s| !ix.types.fits(&p.types, s)) {
                mismatch(&mut detail, arg, &p.types, k, slot);
            }
            continue;
        }
        if let Some(&(_, c)) = ix.constants.get(arg.as_str()) {
            let ty = [c.ty_or_object()];
            if let Some(slot) = slot.filter(|s| !ix.types.fits(&ty, s)) {
                mismatch(&mut detail, arg, &ty, k, slot);
            }
            continue;
        }
        if l.args[..k].contains(arg) {
            continue; // the same undeclared name is reported once per literal
        }
        if let Some(ty) = ix.types.ignoring_case(arg) {
            let slot_ty = [ty];
            match a
                .params
                .iter()
                .find(|p| !p.types.is_empty() && ix.types.fits(&p.types, &slot_ty))
            {
                Some(p) => out.push(messages::type_as_parameter(
                    path(),
                    arg,
                    ty,
                    &l.predicate,
                    &a.name,
                    &p.name,
                )),
                None => out.push(messages::type_not_in_signature(
                    path(),
                    arg,
                    ty,
                    &l.predicate,
                    &a.name,
                )),
            }
            continue;
        }
        let hint = if ix.objects.contains_key(arg.as_str()) {
            format!(" '{arg}' is an object of the problem: an action can only use its parameters and the constants of the domain.")
        } else {
            String::new()
        };
        out.push(messages::undeclared_parameter(path(), arg, &a.name, &hint));
    }
    if !detail.is_empty() {
        out.push(messages::wrong_type_use(
            path(),
            &l.predicate,
            &format!("in action '{}', {detail}", a.name),
        ));
    }
}

/// Checks the arguments of a ground atom (a literal or a numeric value of the problem): each names
/// a declared object or constant (an undeclared one is reported where it first stands) whose type
/// fits its slot in `slots` (the atom's declared parameters, when known). Returns the type
/// mismatches as one detail sentence, empty when there are none.
pub(crate) fn ground_args(
    ix: &Index,
    args: &[String],
    slots: Option<&[Param]>,
    path: &dyn Fn() -> String,
    out: &mut Vec<Diagnostic>,
) -> String {
    let mut detail = String::new();
    for (k, arg) in args.iter().enumerate() {
        match ix.object(arg) {
            Some(o) => {
                let ty = [o.ty_or_object()];
                if let Some(slot) = slots
                    .and_then(|s| s.get(k))
                    .map(|p| p.types.as_slice())
                    .filter(|s| !ix.types.fits(&ty, s))
                {
                    mismatch(&mut detail, arg, &ty, k, slot);
                }
            }
            None if !args[..k].contains(arg) => {
                out.push(messages::undefined_object(path(), arg));
            }
            None => {}
        }
    }
    detail
}
