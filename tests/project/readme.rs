//! The README stays true: every key in the keymap table appears in its key table, the commands it
//! shows exist, and each screen it shows is a snapshot of `tests/tui/snapshots.rs` (a block after
//! `<!-- screen: NAME -->`); `README_UPDATE=1 cargo test --test project readme::` writes them in again.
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

/// A snapshot's text without insta's header, lines without trailing blanks.
fn snapshot(name: &str) -> String {
    let path = format!(
        "{}/tests/tui/snapshots/tui__snapshots__{name}.snap",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let body = text
        .splitn(3, "---\n")
        .nth(2)
        .unwrap_or_else(|| panic!("{path}: no header"));
    body.lines()
        .map(str::trim_end)
        .collect::<Vec<_>>()
        .join("\n")
        .trim_end()
        .to_string()
}

/// The README with every marked screen block replaced by its snapshot, and the names found.
fn with_screens(readme: &str) -> (String, Vec<String>) {
    const MARK: &str = "<!-- screen: ";
    let mut out = String::new();
    let mut names = Vec::new();
    let mut rest = readme;
    while let Some(at) = rest.find(MARK) {
        let (before, after) = rest.split_at(at);
        out.push_str(before);
        let end = after.find(" -->").expect("a screen marker ends with -->");
        let name = after[MARK.len()..end].to_string();
        let open = after
            .find("```\n")
            .expect("a screen marker is followed by a ``` block");
        // From the opening line's newline, so an empty block closes at once.
        let close = open
            + 3
            + after[open + 3..]
                .find("\n```")
                .expect("the screen block is closed");
        out.push_str(&after[..open + 4]);
        out.push_str(&snapshot(&name));
        rest = &after[close..];
        names.push(name);
    }
    out.push_str(rest);
    (out, names)
}

#[test]
fn the_readme_screens_are_the_snapshots() {
    let r = readme();
    let (want, names) = with_screens(&r);
    assert!(names.len() >= 3, "the README shows its screens: {names:?}");
    if std::env::var_os("README_UPDATE").is_some() {
        std::fs::write(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"), &want).unwrap();
        return;
    }
    assert!(
        r == want,
        "a README screen differs from its snapshot; run README_UPDATE=1 cargo test --test project readme::"
    );
}
