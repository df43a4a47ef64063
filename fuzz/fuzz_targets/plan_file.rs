//! Fuzz target: the plan-file parser (Fast Downward's `sas_plan` format) never panics, and a plan it
//! reads prints back to text it reads as the same plan.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(plan) = pddl_forge::plan::parse_plan(text) {
            let again = pddl_forge::plan::parse_plan(&plan.to_string());
            assert_eq!(again.as_ref().ok(), Some(&plan), "print then parse changed the plan");
        }
    }
});
