//! The README stays true: every key in the keymap table appears in its key table, and the commands it
//! shows exist.
#![allow(clippy::unwrap_used)]

use pddl_forge::tui::keymap::BINDINGS;

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap()
}

#[test]
fn every_bound_key_is_documented() {
    let r = readme();
    let missing: Vec<&str> = BINDINGS
        .iter()
        .filter(|b| !b.keys.is_empty())
        .map(|b| b.keys)
        .filter(|k| !r.contains(&format!("`{k}`")))
        .collect();
    assert!(missing.is_empty(), "README lacks keys: {missing:?}");
}

#[test]
fn documented_subcommands_exist() {
    let help = std::process::Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&help.stdout).to_string();
    for cmd in [
        "tui", "check", "compile", "import", "plan", "analyze", "validate", "run", "bench",
    ] {
        assert!(
            help.contains(&format!("  {cmd} ")),
            "{cmd} missing from --help"
        );
        assert!(
            readme().contains(&format!("pddl-forge {cmd}")) || cmd == "tui",
            "{cmd} missing from README"
        );
    }
}
