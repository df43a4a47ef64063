//! Fuzz target: the JSON model reader (and the writer on whatever it reads) never panics; neither
//! do the checks, nor the compiler on what was read (models beyond STRIPS included: seed the corpus
//! with `fuzz/seed-adl.sh`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let out = pddl_forge::model::read_model(text);
        if let Some(m) = out.model {
            let again = pddl_forge::model::read_model(&pddl_forge::model::to_json_string(&m));
            assert_eq!(again.model.as_ref(), Some(&m), "write then read changed the model");
            let _ = pddl_forge::check::check(&m);
            let _ = pddl_forge::pddl::compile_domain(&m);
            let _ = pddl_forge::pddl::compile_problem(&m);
        }
    }
});
