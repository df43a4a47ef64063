//! Fuzz target: the PDDL importer never panics on any domain and problem text (the input is split
//! at the first NUL byte into the two files), and compiling what it imports never panics either.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pddl_forge::pddl::{compile_domain, compile_problem, import, Source};

fuzz_target!(|data: &[u8]| {
    let (d, p) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let domain = Source::from_bytes("domain.pddl", d);
    let problem = p.map(|p| Source::from_bytes("problem.pddl", p));
    if let Ok(imported) = import(&domain, problem.as_ref()) {
        let _ = compile_domain(&imported.model);
        let _ = compile_problem(&imported.model);
    }
});
