//! The paper's five scenarios as ready goals: gripper, logistics, tyreworld, household, pizza.
//!
//! The goals are short user requests in our own words, in the spirit of the natural-language material
//! in `../shared/benchmarks` (gripper and logistics from the IPC descriptions, tyreworld from LLM+P's
//! problem texts, household from Guan et al., pizza from the kitchen domains).

/// One ready-made scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scenario {
    pub name: &'static str,
    pub title: &'static str,
    pub goal: &'static str,
}

pub const SCENARIOS: &[Scenario] = &[
    Scenario {
        name: "gripper",
        title: "Gripper: a two-handed robot moves balls between rooms",
        goal: "A robot with two grippers stands in room A together with three balls. It can move between \
               room A and room B and carry one ball in each gripper. All three balls must end up in room B.",
    },
    Scenario {
        name: "pizza",
        title: "Pizza: a cook prepares and bakes a pizza",
        goal: "A cook in a kitchen must prepare a margherita pizza: take dough, tomato sauce and cheese from \
               the fridge, roll the dough on the counter, put sauce and cheese on it, bake it in the oven and \
               serve it on a plate on the table.",
    },
    Scenario {
        name: "logistics",
        title: "Logistics: trucks and an airplane deliver packages between cities",
        goal: "Two cities each have a post office and an airport, connected within the city by a truck. One \
               airplane flies between the airports. Package 1 is at the post office of city 1 and must be \
               delivered to the post office of city 2; package 2 is at the airport of city 2 and must reach \
               the post office of city 1.",
    },
    Scenario {
        name: "household",
        title: "Household: a one-gripper robot tidies up and heats food",
        goal: "A household robot with one gripper is in the living room. A mug is in a closed kitchen cabinet \
               and an apple lies on the dining table. The robot must put the apple into the fridge, close the \
               fridge, and place the mug on the dining table, leaving the cabinet closed.",
    },
    Scenario {
        name: "tyreworld",
        title: "Tyreworld: replace a flat tyre",
        goal: "A car has a flat tyre on its hub. The boot is closed but unlocked and holds a jack, a pump, a \
               wrench and an intact but deflated spare tyre. Replace the flat tyre with the spare: the spare \
               must be inflated and on the hub with the nuts tight, the flat tyre and all tools back in the \
               boot, and the boot closed.",
    },
];

/// The scenario with this name (case-insensitive).
pub fn scenario(name: &str) -> Option<&'static Scenario> {
    SCENARIOS.iter().find(|s| s.name.eq_ignore_ascii_case(name))
}

/// The names, for error messages and `--help`.
pub fn names() -> Vec<&'static str> {
    SCENARIOS.iter().map(|s| s.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_five_paper_scenarios_exist() {
        for n in ["gripper", "pizza", "logistics", "household", "tyreworld"] {
            assert!(scenario(n).is_some(), "{n}");
        }
        assert_eq!(scenario("GRIPPER").map(|s| s.name), Some("gripper"));
        assert!(scenario("chess").is_none());
    }
}
