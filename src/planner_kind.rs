//! Which planner runs: the built-in one or the real Fast Downward, named as the command line takes
//! it (`--planner builtin|fast-downward`) and as reports and journals write it (`built-in`,
//! `fast-downward`).

use serde::{Deserialize, Serialize};

#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize,
)]
pub enum PlannerKind {
    /// The embedded planner: lazy greedy best-first search as Fast Downward's lama-first (FF and
    /// landmark heuristics, helpful actions); satisficing, action costs ignored.
    #[default]
    #[serde(rename = "built-in")]
    Builtin,
    /// The real Fast Downward (`--alias lama-first`), found through $FAST_DOWNWARD or PATH.
    #[serde(rename = "fast-downward")]
    FastDownward,
}

impl PlannerKind {
    /// The planner's name as reports give it: `built-in` or `fast-downward`.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Builtin => "built-in",
            PlannerKind::FastDownward => "fast-downward",
        }
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::PlannerKind;
    use clap::ValueEnum;

    #[test]
    fn reports_and_journals_name_it_as_before() {
        for k in [PlannerKind::Builtin, PlannerKind::FastDownward] {
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{}\"", k.name()));
            assert_eq!(serde_json::from_str::<PlannerKind>(&json).unwrap(), k);
        }
        let names: Vec<_> = PlannerKind::value_variants()
            .iter()
            .map(|v| v.to_possible_value().unwrap().get_name().to_string())
            .collect();
        assert_eq!(names, ["builtin", "fast-downward"]);
    }
}
