//! Concrete fixes for check findings: each finding gets JSON Patches on the model as written, best
//! first, built from the model itself (the nearest declared name that fits, the type the uses imply,
//! the declaration an undeclared use needs, the copy to remove), then checked by applying them
//! ([`verify`]): a fix is `machine` only when the re-checked result lost the finding's error and
//! gained none.
//!
//! One file per family: [`names`] (undeclared and misspelled references), [`args`] (the number and
//! types of arguments), [`types`] (the type hierarchy and typed parameters), [`duplicates`] (copies and
//! clashes), [`problem`] (the initial state, the goal and unused declarations), [`rename`] (a name
//! changed everywhere it is used), [`costs`] (action costs), [`fields`] (unknown fields and shapes
//! of the JSON), [`reach`] (step 4's findings); [`apply`] applies the `machine` ones for
//! `check --fix`.

pub mod apply;
mod args;
mod costs;
mod ctx;
mod duplicates;
mod entries;
mod fields;
mod names;
mod nearest;
mod problem;
mod reach;
mod rename;
mod trial;
mod types;
pub(crate) mod verify;

use super::index::Index;
use crate::diagnostic::{Code, Diagnostic, Fix};
use crate::model::Model;
pub use apply::{apply_machine_fixes, Applied, FixRun};
pub(crate) use ctx::Ctx;
pub use fields::propose_for_reader;
pub use reach::propose_for_step4;
pub(crate) use trial::{AsWritten, Canonical};
pub(crate) use types::implied_type;

/// At most this many fixes per finding.
pub const MAX_FIXES: usize = 4;

/// True when the two models' entries sit at the same pointers (a model's source positions against
/// its canonical ones).
pub(crate) fn pointers_match(a: &Model, b: &Model) -> bool {
    let (x, y) = (entries::entries(a), entries::entries(b));
    x.len() == y.len() && x.iter().zip(&y).all(|(p, q)| p.pointer == q.pointer)
}

/// Fills in the fixes of the check findings in `diags` (found on `model`), unverified: the
/// applicability is what the fix claims, [`verify`] decides.
pub(crate) fn propose(model: &Model, ix: &Index, diags: &mut [Diagnostic]) {
    if diags.is_empty() {
        return;
    }
    let ctx = Ctx::new(model, ix, diags.iter().map(|d| d.path.as_str()));
    for d in diags.iter_mut() {
        let mut fixes = for_finding(&ctx, d);
        fixes.truncate(MAX_FIXES);
        d.fixes = fixes;
    }
}

fn for_finding(ctx: &Ctx, d: &Diagnostic) -> Vec<Fix> {
    if d.code == Code::EmptyGoal {
        return problem::empty_goal();
    }
    let Some(e) = ctx.at(&d.path) else {
        return Vec::new();
    };
    let q = quoted(&d.message);
    use Code::*;
    match d.code {
        MissingPredicate => names::missing_predicate(ctx, e),
        UndeclaredParameter => names::undeclared_parameter(ctx, e, q.first().copied()),
        UndefinedObject => names::undefined_object(ctx, e, q.first().copied()),
        TypeAsParameter | TypeNotInSignature => names::type_as_argument(ctx, e, q.get(1).copied()),
        PredicateMismatch => args::predicate_mismatch(ctx, e),
        WrongTypeUse => args::wrong_type_use(ctx, e),
        UndefinedType => types::undefined_type(ctx, e, q.first().copied()),
        UndefinedTypeInPredicate => types::undefined_type(ctx, e, q.get(1).copied()),
        WrongTypeForm => types::wrong_type_form(ctx, e),
        UntypedParameter => types::untyped_parameter(ctx, e, q.first().copied()),
        TypeCycle => types::type_cycle(ctx, e),
        DuplicatedType => duplicates::remove_entry(ctx, e, "the later declaration of the type"),
        DuplicatedPredicate => duplicates::duplicated_predicate(ctx, e),
        DuplicatedAction => duplicates::duplicated_action(ctx, e),
        DuplicatedParameter => duplicates::duplicated_parameter(ctx, e, q.first().copied()),
        DuplicatedObject => duplicates::remove_entry(ctx, e, "the repeated declaration"),
        ObjectMultipleTypes | CaseClash => duplicates::clashing_declaration(ctx, e),
        NameClash => duplicates::name_clash(ctx, e, q.first().copied()),
        WrongObjectName | ReservedName | InvalidName => rename::bad_name(ctx, e, d.code),
        NegativeInit => problem::negative_init(ctx, e),
        GoalTrueInInit => problem::goal_true_in_init(ctx, e),
        UnusableInitPredicate => problem::unusable_init(ctx, e),
        UnusedPredicate => problem::unused_predicate(ctx, e),
        EqualityEffect => problem::equality_effect(ctx, e),
        UnreachableGoalPredicate => problem::unreachable_goal(ctx, e),
        UndefinedFunction => names::undefined_function(ctx, e, q.first().copied()),
        MissingFunctionValue => problem::missing_function_value(ctx, e, &q),
        FunctionMismatch => costs::function_mismatch(ctx, e),
        TotalCostInCost => costs::total_cost_in_cost(ctx, e),
        ConflictingFunctionValue => costs::conflicting_value(ctx, e),
        CostOutOfRange => costs::out_of_range(ctx, e),
        _ => Vec::new(),
    }
}

/// The names a message quotes (`'name'`), in order.
fn quoted(message: &str) -> Vec<&str> {
    message
        .split('\'')
        .skip(1)
        .step_by(2)
        .filter(|s| !s.is_empty())
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn quoted_names_come_in_order() {
        assert_eq!(
            super::quoted("In predicate 'at' the type 'Ball' is undefined."),
            vec!["at", "Ball"]
        );
    }
}
