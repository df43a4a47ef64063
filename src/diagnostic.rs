//! Findings as data: the `Diagnostic` every reader and checker returns, its `Code` and `Severity`,
//! and the `Fix`es it proposes (JSON Patches on the model as written, with how sure each is).
//!
//! Checker findings are never `Err`: they are values the pipeline counts, shows and feeds back to the LLM.
//! Each code maps to one row (and variant) of the paper's Table I, or to a check of our own.

use serde::{Deserialize, Serialize};
use std::fmt;

/// How bad a finding is. Errors stop compilation; warnings and notes never do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
    Info,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Info => "info",
        })
    }
}

macro_rules! codes {
    ($( $(#[$doc:meta])* $variant:ident => $code:literal, $kind:literal, $sev:ident; )*) => {
        /// Every diagnostic code pddl-forge emits. `as_str` is the stable code, `kind` the Table I
        /// error type (or our own family name) used for per-type statistics.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum Code { $( $(#[$doc])* $variant, )* }

        impl Code {
            /// All codes, in declaration order (Table I order first).
            pub const ALL: &'static [Code] = &[ $( Code::$variant, )* ];

            /// The stable kebab-case code, e.g. `wrong-type-use`.
            pub fn as_str(self) -> &'static str {
                match self { $( Code::$variant => $code, )* }
            }

            /// The paper's Error Type name (Table I), or our own family name for extra checks.
            pub fn kind(self) -> &'static str {
                match self { $( Code::$variant => $kind, )* }
            }

            /// The severity this code is reported with.
            pub fn severity(self) -> Severity {
                match self { $( Code::$variant => Severity::$sev, )* }
            }

            /// Looks a code up by its stable string.
            pub fn parse(s: &str) -> Option<Code> {
                match s { $( $code => Some(Code::$variant), )* _ => None }
            }
        }
    };
}

codes! {
    // ---- Table I ----
    WrongTypeUse => "wrong-type-use", "Wrong Type Use", Error;
    UndeclaredParameter => "undeclared-parameter", "Undeclared Parameter Use", Error;
    TypeAsParameter => "type-as-parameter", "Wrong Parameter", Error;
    UndefinedTypeInPredicate => "undefined-type-in-predicate", "Wrong Parameter", Error;
    UndefinedObject => "undefined-object", "Wrong Parameter", Error;
    TypeNotInSignature => "type-not-in-signature", "Missing Parameters", Error;
    PredicateWithoutParameters => "predicate-without-parameters", "Missing Parameters", Warning;
    ActionWithoutParameters => "action-without-parameters", "Missing Parameters", Warning;
    PredicateMismatch => "predicate-mismatch", "Predicate Mismatch", Error;
    WrongTypeForm => "wrong-type-form", "Wrong Type Form", Error;
    MissingPredicate => "missing-predicate", "Missing Predicate", Error;
    DuplicatedPredicate => "duplicated-predicate", "Duplicated Predicate", Error;
    UnusableInitPredicate => "unusable-init-predicate", "Unusable Initial State Predicate", Warning;
    UntypedParameter => "untyped-parameter", "Missing Type", Error;
    UndefinedType => "undefined-type", "Missing Type", Error;
    ObjectMultipleTypes => "object-multiple-types", "Object With Multiple Types", Error;
    WrongObjectName => "wrong-object-name", "Wrong Object Name", Error;
    UnreachableGoalPredicate => "unreachable-goal-predicate", "Unreachable Goal Predicate", Error;
    DuplicatedAction => "duplicated-action", "Duplicated Action", Error;
    DuplicatedParameter => "duplicated-parameter", "Duplicated Parameter", Error;
    // ---- checks of our own (after L2P's validators) ----
    TypeCycle => "type-cycle", "Type Hierarchy", Error;
    DuplicatedType => "duplicated-type", "Type Hierarchy", Error;
    ReservedName => "reserved-name", "Invalid Name", Error;
    InvalidName => "invalid-name", "Invalid Name", Error;
    NameClash => "name-clash", "Name Clash", Error;
    CaseClash => "case-clash", "Name Clash", Error;
    DuplicatedObject => "duplicated-object", "Duplicated Object", Warning;
    UnusedPredicate => "unused-predicate", "Unused Predicate", Warning;
    GoalTrueInInit => "goal-true-in-init", "Trivial Goal", Warning;
    EmptyGoal => "empty-goal", "Trivial Goal", Warning;
    NegativeInit => "negative-init", "Initial State Form", Warning;
    EqualityEffect => "equality-effect", "Effect Form", Error;
    UndefinedFunction => "undefined-function", "Action Cost", Error;
    FunctionMismatch => "function-mismatch", "Action Cost", Error;
    MissingFunctionValue => "missing-function-value", "Action Cost", Error;
    TotalCostInCost => "total-cost-in-cost", "Action Cost", Error;
    ConflictingFunctionValue => "conflicting-function-value", "Action Cost", Error;
    CostOutOfRange => "cost-out-of-range", "Action Cost", Error;
    UnstratifiedDerived => "unstratified-derived", "Derived Predicate", Error;
    // ---- faults of the PDDL files a model was imported from ----
    DomainMismatch => "domain-mismatch", "Imported PDDL", Error;
    UndeclaredConstant => "undeclared-constant", "Imported PDDL", Warning;
    // ---- reachability analysis (step 4) ----
    UnreachableAction => "unreachable-action", "Reachability", Warning;
    UnreachableGoal => "unreachable-goal", "Reachability", Error;
    UnusedAction => "unused-action", "Reachability", Warning;
    NeverProducedPredicate => "never-produced-predicate", "Reachability", Warning;
    NeverRequiredPredicate => "never-required-predicate", "Reachability", Info;
    InvalidPlan => "invalid-plan", "Reachability", Error;
    DeadConditionalEffect => "dead-conditional-effect", "Reachability", Warning;
    // ---- reading the model ----
    InvalidJson => "invalid-json", "Unreadable Model", Error;
    WrongShape => "wrong-shape", "Unreadable Model", Error;
    SyntaxError => "syntax-error", "Unreadable Model", Error;
    UnknownField => "unknown-field", "Unreadable Model", Warning;
}

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Code {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Code::parse(&s)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown diagnostic code `{s}`")))
    }
}

/// One finding: what is wrong, where, and how to fix it — phrased for an LLM as in Table I.
/// Its kind (the Table I Error Type) follows from its code: [`Diagnostic::kind`]. The JSON form
/// writes it after the code (`"kind": "Wrong Type Use"`) and reading ignores it.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    /// JSON pointer into the model, e.g. `/actions/1/preconditions/0` (empty for the whole document).
    pub path: String,
    /// Line in the source text (1-based), for unreadable JSON; `null` otherwise.
    #[serde(default)]
    pub line: Option<usize>,
    /// Column (1-based, in characters) inside the string at `path`, or in the source text for
    /// unreadable JSON; `null` when there is none.
    #[serde(default)]
    pub column: Option<usize>,
    /// The "description for LLM".
    pub message: String,
    /// The "suggestion for LLM".
    pub suggestion: String,
    /// Concrete edits that would resolve the finding, best first (empty when none can be proposed).
    #[serde(default)]
    pub fixes: Vec<Fix>,
}

/// How sure a fix is, as rustc and clippy say it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Applicability {
    /// Safe to apply unattended: applied and checked again, the finding's error is gone and no
    /// error was added.
    Machine,
    /// A real candidate a human should confirm.
    Maybe,
    /// Needs a value only the human knows; the patch marks it (`"placeholder"` on the operation).
    Placeholder,
}

impl fmt::Display for Applicability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Applicability::Machine => "machine",
            Applicability::Maybe => "maybe",
            Applicability::Placeholder => "placeholder",
        })
    }
}

/// One concrete edit: a JSON Patch (RFC 6902) on the model file as written, its title in words and
/// how sure it is.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fix {
    pub title: String,
    pub applicability: Applicability,
    pub patch: Vec<crate::patch::Op>,
}

impl Fix {
    /// A fix; one whose patch holds a placeholder is a placeholder fix whatever `applicability` says.
    pub fn new(
        title: impl Into<String>,
        applicability: Applicability,
        patch: Vec<crate::patch::Op>,
    ) -> Fix {
        let applicability = if patch.iter().any(crate::patch::Op::is_placeholder) {
            Applicability::Placeholder
        } else {
            applicability
        };
        Fix {
            title: title.into(),
            applicability,
            patch,
        }
    }
}

impl Diagnostic {
    /// A diagnostic with the code's own kind and severity.
    pub fn new(
        code: Code,
        path: impl Into<String>,
        message: impl Into<String>,
        suggestion: impl Into<String>,
    ) -> Self {
        Diagnostic {
            code,
            severity: code.severity(),
            path: path.into(),
            line: None,
            column: None,
            message: message.into(),
            suggestion: suggestion.into(),
            fixes: Vec::new(),
        }
    }

    /// Sets the column (1-based) inside the string at `path`.
    pub fn at_column(mut self, column: usize) -> Self {
        self.column = Some(column);
        self
    }

    /// Sets line and column in the source text.
    pub fn at_line_column(mut self, line: usize, column: usize) -> Self {
        self.line = Some(line);
        self.column = Some(column);
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Table I Error Type name (for per-type statistics), the code's [`Code::kind`].
    pub fn kind(&self) -> &'static str {
        self.code.kind()
    }

    /// `path:line:col` style location, for humans.
    pub fn location(&self) -> String {
        let mut s = if self.path.is_empty() {
            "/".to_string()
        } else {
            self.path.clone()
        };
        match (self.line, self.column) {
            (Some(l), Some(c)) => s.push_str(&format!(" (line {l}, column {c})")),
            (None, Some(c)) => s.push_str(&format!(" (column {c})")),
            _ => {}
        }
        s
    }
}

impl Serialize for Diagnostic {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut o = s.serialize_struct("Diagnostic", 9)?;
        o.serialize_field("code", &self.code)?;
        o.serialize_field("kind", self.kind())?;
        o.serialize_field("severity", &self.severity)?;
        o.serialize_field("path", &self.path)?;
        o.serialize_field("line", &self.line)?;
        o.serialize_field("column", &self.column)?;
        o.serialize_field("message", &self.message)?;
        o.serialize_field("suggestion", &self.suggestion)?;
        o.serialize_field("fixes", &self.fixes)?;
        o.end()
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}[{}] at {}: {}\n  suggestion: {}",
            self.severity,
            self.code,
            self.location(),
            self.message,
            self.suggestion
        )
    }
}

/// Counts of diagnostics by severity and by code, as printed in `check --format json`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    pub errors: usize,
    pub warnings: usize,
    pub infos: usize,
    pub by_code: std::collections::BTreeMap<String, usize>,
    pub by_kind: std::collections::BTreeMap<String, usize>,
}

impl Counts {
    pub fn of(diags: &[Diagnostic]) -> Counts {
        let mut c = Counts::default();
        for d in diags {
            match d.severity {
                Severity::Error => c.errors += 1,
                Severity::Warning => c.warnings += 1,
                Severity::Info => c.infos += 1,
            }
            *c.by_code.entry(d.code.as_str().to_string()).or_default() += 1;
            *c.by_kind.entry(d.kind().to_string()).or_default() += 1;
        }
        c
    }
}

/// True when any diagnostic is an error.
pub fn has_errors(diags: &[Diagnostic]) -> bool {
    diags.iter().any(Diagnostic::is_error)
}

#[cfg(test)]
mod tests {

    /// Every Table I kind is written in title case, as most of the paper's rows are (it writes
    /// "Wrong type use" and "Undeclared parameter use" in lower case; one style reads better in a
    /// grouped list).
    #[test]
    fn every_kind_is_in_title_case() {
        for c in Code::ALL {
            let kind = c.kind();
            assert!(
                kind.split(' ')
                    .all(|w| w.starts_with(|ch: char| ch.is_uppercase())),
                "{}: {kind}",
                c.as_str()
            );
        }
    }

    use super::*;

    #[test]
    fn json_writes_the_kind_of_the_code_and_reading_takes_it_from_the_code() {
        let d = Diagnostic::new(Code::UndefinedType, "/types/0", "m", "s").at_column(3);
        let text = serde_json::to_string(&d).unwrap();
        assert_eq!(
            text,
            r#"{"code":"undefined-type","kind":"Missing Type","severity":"error","path":"/types/0","line":null,"column":3,"message":"m","suggestion":"s","fixes":[]}"#
        );
        let back: Diagnostic = serde_json::from_str(&text).unwrap();
        assert_eq!(back, d);
        // A stored kind that disagrees with the code does not survive: the code decides.
        let stale = text.replace("Missing Type", "Something Else");
        let back: Diagnostic = serde_json::from_str(&stale).unwrap();
        assert_eq!(back.kind(), "Missing Type");
        let without: Diagnostic =
            serde_json::from_str(&text.replace(r#""kind":"Missing Type","#, "")).unwrap();
        assert_eq!(without, d);
    }
}
