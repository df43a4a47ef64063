//! Why a model's task cannot be compiled: the construct whose formula cannot be normalised and
//! why, an invalid entry, or a limit; rendered once, in the terms of the reader that shows it (the
//! built-in planner, or the reachability analysis over its relaxed model).

pub(crate) use super::construct::Construct;
use super::outcome::StopReason;
use crate::model::Model;
use std::fmt;

/// Why a formula (or the whole model) cannot be put in normal form.
#[derive(Clone, Debug, thiserror::Error)]
pub(crate) enum NormalizeError {
    /// A quantifier of `what` would expand to about `combinations` bindings, more than `max`.
    #[error(
        "{what} quantifies over about {combinations:.1e} combinations of objects, more than the {max:.0e} the normalisation expands; give its variables narrower types or fewer objects"
    )]
    TooLarge {
        what: Part,
        combinations: f64,
        max: f64,
    },
    /// An argument of `literal` names neither a variable in scope nor an object.
    #[error("'{literal}': '{name}' is neither a variable in scope nor an object")]
    UnknownTerm { literal: String, name: String },
    /// An equality literal without exactly two arguments.
    #[error("'{0}': equality needs two arguments")]
    EqualityArity(String),
    /// An equality literal as an effect.
    #[error("'{0}': equality in an effect")]
    EqualityInEffect(String),
    /// The normal form would have more than `max` disjuncts.
    #[error("its normal form has more than {max} disjuncts")]
    TooManyDisjuncts { max: usize },
    /// A limit of the guard was reached while normalising.
    #[error("{}", .0.message())]
    Stopped(StopReason),
}

/// Where in a construct a quantifier is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Part {
    Precondition(Construct),
    Effect(Construct),
    Whole(Construct),
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Part::Precondition(c) => write!(f, "a precondition of {c}"),
            Part::Effect(c) => write!(f, "an effect of {c}"),
            Part::Whole(c) => c.fmt(f),
        }
    }
}

impl NormalizeError {
    /// The error of the relaxed model of `model` in `model`'s terms ([`Construct::of_relaxed`]).
    fn of_relaxed(self, model: &Model) -> NormalizeError {
        let named = |c: Construct| c.of_relaxed(model);
        match self {
            NormalizeError::TooLarge {
                what,
                combinations,
                max,
            } => NormalizeError::TooLarge {
                what: match what {
                    Part::Precondition(c) => Part::Precondition(named(c)),
                    Part::Effect(c) => Part::Effect(named(c)),
                    Part::Whole(c) => Part::Whole(named(c)),
                },
                combinations,
                max,
            },
            e => e,
        }
    }
}

/// Why a task was not compiled. `Display` says it as the built-in planner does.
#[derive(Clone, Debug, thiserror::Error)]
pub(crate) enum CompileError {
    /// The normal form of `what` cannot be built (or is too large).
    #[error(
        "the built-in planner cannot normalise {what}: {why}; `--planner fast-downward` plans this model"
    )]
    CannotNormalise {
        what: Construct,
        why: NormalizeError,
    },
    /// An invalid or unsupported entry of the model, named in the model's terms.
    #[error("{0}")]
    Invalid(String),
    /// A limit of the guard was reached while compiling.
    #[error("{}", .0.message())]
    Stopped(StopReason),
}

impl From<StopReason> for CompileError {
    fn from(stop: StopReason) -> CompileError {
        CompileError::Stopped(stop)
    }
}

impl CompileError {
    /// The error said of the reachability analysis of `model`, which compiled its relaxed model
    /// (`relaxed_model.rs`: the derived rules as actions after the model's own) and has no other
    /// planner to point to.
    pub(crate) fn said_of_the_analysis(&self, model: &Model) -> String {
        match self {
            CompileError::CannotNormalise { what, why } => format!(
                "the reachability analysis cannot normalise {}: {}",
                what.clone().of_relaxed(model),
                why.clone().of_relaxed(model)
            ),
            e => e.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(what: Construct) -> CompileError {
        CompileError::CannotNormalise {
            what,
            why: NormalizeError::TooManyDisjuncts { max: 512 },
        }
    }

    /// The planner's and the analysis's words for each construct; a derived rule's relaxed action
    /// (after the model's own actions) is named by its predicate, never by its hidden name.
    #[test]
    fn a_refusal_is_said_for_its_reader() {
        let model = crate::plan::construct::one_action_one_rule();
        let why = "its normal form has more than 512 disjuncts";
        let move_ = refused(Construct::Action {
            index: 0,
            name: "move".into(),
        });
        assert_eq!(
            move_.to_string(),
            format!("the built-in planner cannot normalise action 'move': {why}; `--planner fast-downward` plans this model")
        );
        assert_eq!(
            move_.said_of_the_analysis(&model),
            format!("the reachability analysis cannot normalise action 'move': {why}")
        );
        let rule = refused(Construct::Action {
            index: 1,
            name: "__rule 0".into(),
        });
        assert_eq!(
            rule.said_of_the_analysis(&model),
            format!("the reachability analysis cannot normalise the rule of derived predicate 'above': {why}")
        );
        assert_eq!(
            refused(Construct::Hidden(crate::plan::construct::Hidden::Goal))
                .said_of_the_analysis(&model),
            format!("the reachability analysis cannot normalise the goal: {why}")
        );
        assert_eq!(
            refused(Construct::Model).to_string(),
            format!("the built-in planner cannot normalise this model: {why}; `--planner fast-downward` plans this model")
        );
        assert_eq!(
            refused(Construct::Derived("above".into())).to_string(),
            format!("the built-in planner cannot normalise the derived predicate 'above': {why}; `--planner fast-downward` plans this model")
        );
        let invalid = CompileError::Invalid("invalid model: goal entry 0 'x'".into());
        assert_eq!(invalid.said_of_the_analysis(&model), invalid.to_string());
    }
}
