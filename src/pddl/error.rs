//! What the PDDL importer reports: `PddlError` (syntax or unsupported feature, each with
//! `file:line:col`, from a token's `Pos`) and the `Warning`s for things it accepted but changed or
//! dropped.

use std::fmt;

/// A 1-based line and column (in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Pos {
    pub line: usize,
    pub col: usize,
}

/// `file:line:col` of a token.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    pub line: usize,
    pub col: usize,
}

impl Location {
    pub fn new(file: &str, pos: Pos) -> Location {
        Location {
            file: file.to_string(),
            line: pos.line,
            col: pos.col,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.col)
    }
}

/// Why a PDDL text could not be imported.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PddlError {
    /// The text is not (well-formed) PDDL.
    #[error("{location}: expected {expected}, found {found}")]
    Syntax {
        location: Location,
        expected: String,
        found: String,
    },
    /// Valid PDDL that uses a feature outside the supported subset (STRIPS, typing, negative
    /// preconditions, equality, constants, action costs). `feature` names it, e.g. `or`.
    #[error("{location}: unsupported PDDL feature `{feature}`: {detail}")]
    Unsupported {
        location: Location,
        feature: String,
        detail: String,
    },
}

impl PddlError {
    pub fn syntax(
        location: Location,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> PddlError {
        PddlError::Syntax {
            location,
            expected: expected.into(),
            found: found.into(),
        }
    }
    pub fn unsupported(
        location: Location,
        feature: impl Into<String>,
        detail: impl Into<String>,
    ) -> PddlError {
        PddlError::Unsupported {
            location,
            feature: feature.into(),
            detail: detail.into(),
        }
    }
    pub fn location(&self) -> &Location {
        match self {
            PddlError::Syntax { location, .. } | PddlError::Unsupported { location, .. } => {
                location
            }
        }
    }
    /// The unsupported feature's name, when this is an `Unsupported` error.
    pub fn unsupported_feature(&self) -> Option<&str> {
        match self {
            PddlError::Unsupported { feature, .. } => Some(feature),
            PddlError::Syntax { .. } => None,
        }
    }
}

/// Something the importer accepted but changed, merged or dropped (action costs, a type declared
/// twice, objects promoted to constants, ...).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    pub location: Location,
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: warning: {}", self.location, self.message)
    }
}
