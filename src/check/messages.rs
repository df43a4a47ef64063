//! The words of every check finding: Table I's "description for LLM" and "suggestion for LLM" with
//! the names filled in (X, Y, Z in the table), and our own checks written in the same voice.

use crate::diagnostic::{Code, Diagnostic};

fn d(code: Code, path: String, message: String, suggestion: String) -> Diagnostic {
    Diagnostic::new(code, path, message, suggestion)
}

// ---------------------------------------------------------------- Table I

pub fn wrong_type_use(path: String, pred: &str, detail: &str) -> Diagnostic {
    d(
        Code::WrongTypeUse,
        path,
        format!("The type of the parameters used in the predicate '{pred}' do not match the definition: {detail}."),
        "Make sure to use parameters of correct type or create a new predicate.".into(),
    )
}

pub fn undeclared_parameter(path: String, arg: &str, action: &str, hint: &str) -> Diagnostic {
    d(
        Code::UndeclaredParameter,
        path,
        format!(
            "The parameter '{arg}' is not included in the signature of action '{action}'.{hint}"
        ),
        format!(
            "Use only parameter of the action or add a new parameter in the action '{action}'."
        ),
    )
}

pub fn type_as_parameter(
    path: String,
    arg: &str,
    ty: &str,
    pred: &str,
    action: &str,
    param: &str,
) -> Diagnostic {
    d(
        Code::TypeAsParameter,
        path,
        format!("In predicate '{pred}' the parameter '{arg}' is a type while a parameter name is expected."),
        format!("Either use one of the parameter name defined in the action signature '{action}' (such as '{param}') or create a new parameter with type '{ty}' in the action '{action}' and use it in this predicate '{pred}'."),
    )
}

pub fn undefined_type_in_predicate(path: String, ty: &str, pred: &str, hint: &str) -> Diagnostic {
    d(
        Code::UndefinedTypeInPredicate,
        path,
        format!("In predicate '{pred}' the type '{ty}' is undefined."),
        format!("Define a new type '{ty}' or use an existing one{hint}."),
    )
}

pub fn undefined_object(path: String, obj: &str) -> Diagnostic {
    d(
        Code::UndefinedObject,
        path,
        format!("In initial state or goal the parameter '{obj}' is not defined."),
        format!("Define a new object '{obj}' or use an existing one."),
    )
}

pub fn type_not_in_signature(
    path: String,
    arg: &str,
    ty: &str,
    pred: &str,
    action: &str,
) -> Diagnostic {
    d(
        Code::TypeNotInSignature,
        path,
        format!("In predicate '{pred}' the type '{arg}' is not defined as parameter name in the action signature '{action}'."),
        format!("Create the parameter name for the type '{ty}' and use it in the action signature '{action}'."),
    )
}

pub fn predicate_without_parameters(path: String, pred: &str, action: Option<&str>) -> Diagnostic {
    let from = match action {
        Some(a) => format!("the signature of action '{a}'"),
        None => "the signatures of the actions that use it".to_string(),
    };
    d(
        Code::PredicateWithoutParameters,
        path,
        format!("The predicate '{pred}' has no parameters."),
        format!("Review the need for predicate '{pred}' and either remove it if it is not mandatory or add the parameters from the variable available in {from}."),
    )
}

pub fn action_without_parameters(path: String, action: &str) -> Diagnostic {
    d(
        Code::ActionWithoutParameters,
        path,
        format!("The action '{action}' has no parameters."),
        "Review the need for this action and either remove the action if it is not mandatory, or add the parameters and their types from the variable available in the action's preconditions and effects.".into(),
    )
}

pub fn predicate_mismatch(path: String, pred: &str, detail: &str) -> Diagnostic {
    d(
        Code::PredicateMismatch,
        path,
        format!("The arguments of the predicate '{pred}' are not matching the types of the predicate definition: {detail}."),
        format!("Either remove the mismatched predicate if it is not mandatory or correct the parameter of the predicate '{pred}' or modify the predicate name to take in account the different type used for this predicate definition since polymorphism is not allowed."),
    )
}

pub fn wrong_type_form(path: String, ty: &str) -> Diagnostic {
    d(
        Code::WrongTypeForm,
        path,
        format!("The type '{ty}' is not written in upper case."),
        format!(
            "Rewrite the type using only upper case letters or underscore: '{}'.",
            ty.to_uppercase()
        ),
    )
}

pub fn missing_predicate(path: String, pred: &str) -> Diagnostic {
    d(
        Code::MissingPredicate,
        path,
        format!("The predicate '{pred}' has not been defined."),
        format!("Define the predicate '{pred}'."),
    )
}

pub fn duplicated_predicate(path: String, pred: &str, identical: bool) -> Diagnostic {
    let also = if identical {
        " or remove this copy, which repeats the first definition"
    } else {
        ""
    };
    d(
        Code::DuplicatedPredicate,
        path,
        format!("The predicate '{pred}' has already been defined."),
        format!("Define a new predicate with a name that take in account the semantic of its argument types{also}."),
    )
}

pub fn unusable_init_predicate(path: String, pred: &str) -> Diagnostic {
    d(
        Code::UnusableInitPredicate,
        path,
        format!("The Initial State predicate '{pred}' is not present in the preconditions of any action."),
        format!("Either remove the predicate from Initial State if is not necessary, or add the predicate in the preconditions of an action that would require this precondition, or create a new action that can have this predicate '{pred}' as precondition."),
    )
}

pub fn untyped_parameter(path: String, param: &str, action: &str) -> Diagnostic {
    d(
        Code::UntypedParameter,
        path,
        format!(
            "The parameter '{param}' do not have a type in the signature of action '{action}'."
        ),
        format!("Add the type of the parameter '{param}' in the action signature."),
    )
}

pub fn undefined_type(path: String, ty: &str, hint: &str) -> Diagnostic {
    d(
        Code::UndefinedType,
        path,
        format!("The type name '{ty}' is not defined."),
        format!("Either create a new type '{ty}' or use an existing one{hint}."),
    )
}

pub fn object_multiple_types(path: String, obj: &str, first: &str, second: &str) -> Diagnostic {
    d(
        Code::ObjectMultipleTypes,
        path,
        format!("The object '{obj}' is at least of type '{first}' and '{second}'."),
        "Reorganize the type hierarchy of objects to avoid multiple types for an object, or add semantic in the object name to differentiate their belonging types.".into(),
    )
}

pub fn wrong_object_name(path: String, obj: &str, ty: &str) -> Diagnostic {
    d(
        Code::WrongObjectName,
        path,
        format!("The object '{obj}' has the same name as type '{ty}'."),
        format!("Change the name of the object '{obj}' to avoid multiple types for an object for example by adding an index to its name ('{obj}1')."),
    )
}

pub fn unreachable_goal_predicate(path: String, pred: &str, negated: bool) -> Diagnostic {
    let (message, effect) = if negated {
        (
            format!("The goal predicate 'not {pred}' is not present in the effect of any action: no action makes '{pred}' false."),
            format!("not {pred}"),
        )
    } else {
        (
            format!("The goal predicate '{pred}' is not present in the effect of any action."),
            pred.to_string(),
        )
    };
    d(
        Code::UnreachableGoalPredicate,
        path,
        message,
        format!("Either remove the predicate from the goal states if is not necessary, or add the predicate in the effect of an action that could produce that effect '{effect}', or create a new action that can have this predicate '{effect}' as an effect."),
    )
}

pub fn duplicated_action(path: String, action: &str, identical: bool) -> Diagnostic {
    let also = if identical {
        " (this copy repeats the first definition exactly)"
    } else {
        ""
    };
    d(
        Code::DuplicatedAction,
        path,
        format!("The action '{action}' has already been defined{also}."),
        format!("Define a new name for the action '{action}' if it is different, or remove this action if it is redundant."),
    )
}

pub fn duplicated_parameter(path: String, param: &str, action: &str) -> Diagnostic {
    d(
        Code::DuplicatedParameter,
        path,
        format!("The parameter '{param}' is duplicated in signature of action '{action}'."),
        "Change the parameter names to avoid duplicates in the action.".into(),
    )
}

/// A quantified variable (`forall(x: T): ...`) named like a parameter or an outer variable.
pub fn variable_shadows(path: String, var: &str, place: &str) -> Diagnostic {
    d(
        Code::DuplicatedParameter,
        path,
        format!("The quantified variable '{var}' has the name of a parameter or variable already in scope in {place}."),
        format!("Rename the quantified variable '{var}' so that every parameter and variable in {place} has its own name."),
    )
}

// ---------------------------------------------------------------- our own checks

/// Two declarations of one PDDL namespace whose names differ only in case. `first_at` is the
/// first one's JSON pointer.
pub fn case_clash(
    path: String,
    kind: &str,
    name: &str,
    first_kind: &str,
    first: &str,
    first_at: &str,
) -> Diagnostic {
    d(
        Code::CaseClash,
        path,
        format!("The {kind} '{name}' differs from the {first_kind} '{first}' (at {first_at}) only in case: PDDL reads names ignoring case, so both are one name there."),
        format!("Rename the {kind} '{name}' so that it differs from '{first}' in more than case; if both mean the same {first_kind}, keep only '{first}'."),
    )
}

/// A variable named like a parameter or an outer variable in another case.
pub fn variable_case_clash(path: String, var: &str, first: &str, place: &str) -> Diagnostic {
    d(
        Code::CaseClash,
        path,
        format!("The variable '{var}' differs from the parameter or variable '{first}' in scope in {place} only in case: PDDL reads names ignoring case, so both are one variable there."),
        format!("Rename the variable '{var}' so that it differs from '{first}' in more than case; write '{first}' wherever that one is meant."),
    )
}

pub fn type_cycle(path: String, ty: &str, cycle: &[&str]) -> Diagnostic {
    d(
        Code::TypeCycle,
        path,
        format!(
            "The type '{ty}' is its own ancestor: the type hierarchy has the cycle {}.",
            cycle.join(" -> ")
        ),
        "Remove one of the parent links in the cycle so that every chain of parents ends in a type without parent.".into(),
    )
}

pub fn duplicated_type(path: String, ty: &str, first: &str, second: &str) -> Diagnostic {
    d(
        Code::DuplicatedType,
        path,
        format!("The type '{ty}' has already been defined with the parent '{first}', and is defined again with the parent '{second}'."),
        format!("Keep a single definition of the type '{ty}' with one parent, or give one of the two types a different name."),
    )
}

pub fn reserved_name(path: String, kind: &str, name: &str) -> Diagnostic {
    d(
        Code::ReservedName,
        path,
        format!("The {kind} '{name}' has the name of a PDDL keyword."),
        format!("Rename the {kind} '{name}' to a name that is not a PDDL keyword (such as and, or, not, either, forall, exists, when, object, define, domain, problem)."),
    )
}

pub fn object_type_with_parent(path: String, parent: &str) -> Diagnostic {
    d(
        Code::ReservedName,
        path,
        format!("The type 'OBJECT' is the root of the type hierarchy and cannot have the parent '{parent}'."),
        "Remove the declaration of 'OBJECT', or declare a new type with another name under the parent.".into(),
    )
}

pub fn invalid_name(path: String, kind: &str, name: &str) -> Diagnostic {
    d(
        Code::InvalidName,
        path,
        format!("The {kind} '{name}' is not a valid PDDL name."),
        format!("Rename the {kind} '{name}' with a letter first, then only letters, digits, '-' or '_' (no spaces, '?' or other signs)."),
    )
}

pub fn object_clashes_with_constant(
    path: String,
    obj: &str,
    constant_ty: &str,
    obj_ty: &str,
) -> Diagnostic {
    d(
        Code::NameClash,
        path,
        format!("The object '{obj}' of type '{obj_ty}' has the name of the constant '{obj}' of type '{constant_ty}'."),
        format!("Either use the constant '{obj}' without declaring it again as an object, or give the object a different name."),
    )
}

pub fn parameter_shadows_constant(path: String, param: &str, action: &str) -> Diagnostic {
    d(
        Code::NameClash,
        path,
        format!("The parameter '{param}' of action '{action}' has the name of the constant '{param}', so the action cannot use that constant."),
        format!("Rename the parameter '{param}' in the action signature '{action}', or remove it if the constant is meant."),
    )
}

pub fn duplicated_object(path: String, kind: &str, obj: &str, ty: &str) -> Diagnostic {
    d(
        Code::DuplicatedObject,
        path,
        format!("The {kind} '{obj}' of type '{ty}' has already been declared."),
        format!("Remove the repeated declaration of the {kind} '{obj}'."),
    )
}

pub fn unused_predicate(path: String, pred: &str) -> Diagnostic {
    d(
        Code::UnusedPredicate,
        path,
        format!("The predicate '{pred}' is not used in any action, initial state or goal."),
        format!("Either remove the predicate '{pred}' if it is not necessary, or use it in the preconditions or effects of the actions that need it."),
    )
}

pub fn goal_true_in_init(path: String, goal: &str) -> Diagnostic {
    d(
        Code::GoalTrueInInit,
        path,
        format!("The goal predicate '{goal}' already holds in the Initial State."),
        "Either remove the predicate from the goal if it is not necessary, or change the Initial State so that reaching the goal needs actions.".into(),
    )
}

pub fn empty_goal(path: String) -> Diagnostic {
    d(
        Code::EmptyGoal,
        path,
        "The goal has no predicates, so every state satisfies it.".into(),
        "Add to the goal the predicates that must hold once the task is done.".into(),
    )
}

pub fn negative_init(path: String, lit: &str) -> Diagnostic {
    d(
        Code::NegativeInit,
        path,
        format!("The Initial State predicate '{lit}' is negated, but the Initial State lists only what is true: everything it does not list is false."),
        "Remove the negated predicate from the Initial State.".into(),
    )
}

/// An equality (`a == b`, `a != b`) among the effects: PDDL cannot make two names equal or
/// different, and no planner reads such an effect.
pub fn equality_effect(path: String, lit: &str, action: &str) -> Diagnostic {
    d(
        Code::EqualityEffect,
        path,
        format!("The effect '{lit}' of {action} is an equality: an action cannot make two objects equal or different."),
        format!("Remove '{lit}' from the effects, or move it to the preconditions (or a `when` condition) if it is a condition."),
    )
}

// ---------------------------------------------------------------- action costs (our own)

/// A cost term or numeric value naming a function that is not declared.
pub fn undefined_function(path: String, function: &str, place: &str) -> Diagnostic {
    d(
        Code::UndefinedFunction,
        path,
        format!("The function '{function}' used in {place} has not been defined."),
        format!("Define the function '{function}' in the functions with the parameters it takes (such as \"{function}(from: LOCATION, to: LOCATION)\"), or use a whole number as the cost."),
    )
}

/// A function used with the wrong number of arguments, or a numeric value of the initial state
/// whose objects do not fit the function's parameter types.
pub fn function_mismatch(path: String, function: &str, detail: &str) -> Diagnostic {
    d(
        Code::FunctionMismatch,
        path,
        format!("The arguments of the function '{function}' are not matching its definition: {detail}."),
        format!("Correct the arguments of the function '{function}' so that they match its definition in number and types, or change the definition of '{function}'."),
    )
}

/// Table I's wrong type use, in an action's cost term.
pub fn cost_wrong_type_use(path: String, function: &str, action: &str, detail: &str) -> Diagnostic {
    d(
        Code::WrongTypeUse,
        path,
        format!("The type of the parameters used in the function '{function}' in the cost of action '{action}' do not match the definition: {detail}."),
        format!("Make sure to use parameters of correct type in the cost of action '{action}' or define a new function."),
    )
}

/// An instance without a value: a ground term, the binding that needs it, how many more.
pub(crate) struct Missing {
    pub example: String,
    pub binding: String,
    pub more: usize,
    pub stopped: bool,
    /// Other allowed instances have a value.
    pub partial: bool,
}

/// An action instance its static preconditions allow whose cost term has no value in the
/// initial state.
pub fn missing_function_value(path: String, action: &str, term: &str, m: &Missing) -> Diagnostic {
    let Missing {
        example,
        binding,
        more,
        stopped,
        partial,
    } = m;
    let others = match more {
        0 => String::new(),
        1 => " (and 1 other term)".to_string(),
        n => format!(" (and {n} other terms)"),
    };
    let stopped = if *stopped {
        " The search for such instances stopped at its limit, so there may be more."
    } else {
        ""
    };
    let (needs, none) = if *partial {
        ("would need if it can be applied", "")
    } else {
        (
            "needs",
            " No instance of the action its static preconditions allow has a value, so the action can never have its cost.",
        )
    };
    let mut diag = d(
        Code::MissingFunctionValue,
        path,
        format!("The cost of action '{action}' is '{term}', but the Initial State gives no value to '{example}'{others}, which the action {needs} when {binding}.{none}{stopped}"),
        format!("Add the value to the Initial State (such as \"{example} = 1\") for every instance the action can take, or add to the action '{action}' a static precondition that rules such instances out."),
    );
    if *partial {
        diag.severity = crate::diagnostic::Severity::Warning;
    }
    diag
}

/// A cost or cost value Fast Downward cannot read (above `max`, the largest cost it reads). `what`
/// starts the sentence: "The cost 4294967296 of action 'move'".
pub fn cost_out_of_range(path: String, what: &str, value: u64, max: u64) -> Diagnostic {
    let why = if value == max + 1 {
        "Fast Downward reads 2147483647 as an infinite cost, so the action can never be used"
    } else {
        "Fast Downward reads costs as 32-bit numbers and refuses the task"
    };
    d(
        Code::CostOutOfRange,
        path,
        format!("{what} is above the largest action cost {max}: {why}."),
        format!("Use costs of at most {max} (scale every cost down by the same factor if they are that large)."),
    )
}

/// An action whose cost is the accumulated `total-cost` itself.
pub fn total_cost_in_cost(path: String, action: &str) -> Diagnostic {
    d(
        Code::TotalCostInCost,
        path,
        format!("The cost of action '{action}' is 'total-cost()', the plan's accumulated cost itself, which no planner can read as the cost of one step."),
        format!("Give the action '{action}' a whole number as its cost, or a term of a function declared in the functions (such as \"distance(from, to)\")."),
    )
}

/// A ground function term given two different values in the initial state.
pub fn conflicting_function_value(
    path: String,
    term: &str,
    first: u64,
    first_at: &str,
    second: u64,
) -> Diagnostic {
    d(
        Code::ConflictingFunctionValue,
        path,
        format!("The Initial State gives '{term}' the value {second}, but it already gives it the value {first} (at {first_at}): a function has one value per instance."),
        format!("Keep a single value for '{term}' in the Initial State: remove either '{term} = {first}' or '{term} = {second}'."),
    )
}

/// Derived predicates that cannot be stratified: `pred`'s rule reads `e.through` negated (or inside
/// a universal condition), and `e.through` depends on `pred` (or is it).
pub fn unstratified_derived(
    path: String,
    pred: &str,
    e: &crate::model::strata::Unstratified,
) -> Diagnostic {
    let through = &e.through;
    let reads = if e.universal {
        format!("reads '{through}' inside a forall, which Fast Downward compiles into a negation")
    } else {
        format!("uses 'not {through}'")
    };
    let from = if pred == through {
        String::new()
    } else {
        format!(", and '{through}' is derived from '{pred}'")
    };
    d(
        Code::UnstratifiedDerived,
        path,
        format!("The derived predicate '{pred}' depends on its own negation (its rule {reads}{from}), so its rules cannot be stratified and Fast Downward refuses them."),
        format!("Rewrite the rules so that no derived predicate depends on its own negation: define '{through}' from predicates that do not depend on '{pred}', or make one of them a predicate the actions change."),
    )
}

/// Table I's unreachable goal predicate, for a goal formula that cannot hold without the literals
/// named (predicate, negated).
pub fn unreachable_goal_in_formula(path: String, culprits: &[(String, bool)]) -> Diagnostic {
    let named: Vec<String> = culprits
        .iter()
        .map(|(p, neg)| if *neg { format!("not {p}") } else { p.clone() })
        .collect();
    let list = named.join("', '");
    let why: Vec<String> = culprits
        .iter()
        .map(|(p, neg)| {
            if *neg {
                format!("no action makes '{p}' false and it holds in the Initial State")
            } else {
                format!("no action makes '{p}' true and the Initial State does not give it")
            }
        })
        .collect();
    d(
        Code::UnreachableGoalPredicate,
        path,
        format!(
            "The goal predicate '{list}' is not present in the effect of any action, and this goal formula cannot hold without it: {}.",
            why.join("; ")
        ),
        format!("Either remove the predicate from the goal states if is not necessary, or add the predicate in the effect of an action that could produce that effect '{list}', or create a new action that can have this predicate '{list}' as an effect."),
    )
}
