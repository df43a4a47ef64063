//! The README and the pages under docs/ stay true: every key in the keymap table appears in the
//! README's key table, the commands the CLI reference shows exist, each screen they show is a
//! snapshot of `tests/tui/snapshots.rs` (a block after `<!-- screen: NAME -->`;
//! `README_UPDATE=1 cargo test --test project readme::` writes them in again), and every page is
//! linked from the README and every relative link goes to a file that exists.
#![allow(clippy::unwrap_used)]

use pddl_forge::tui::keymap::BINDINGS;

fn readme() -> String {
    page("README.md")
}

/// A documentation file by its path from the repository root.
fn page(rel: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The README and every page under docs/, by path from the repository root.
fn pages() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    let mut out: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    out.sort();
    assert!(out.len() >= 5, "docs/ has its pages: {out:?}");
    out.insert(0, "README.md".into());
    out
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
        "tui", "check", "compile", "import", "plan", "analyze", "validate", "test", "run", "bench",
    ] {
        assert!(
            help.contains(&format!("  {cmd} ")),
            "{cmd} missing from --help"
        );
        assert!(
            page("docs/cli.md").contains(&format!("pddl-forge {cmd}")) || cmd == "tui",
            "{cmd} missing from docs/cli.md"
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
    let mut all = Vec::new();
    let mut stale = Vec::new();
    for rel in pages() {
        let text = page(&rel);
        let (want, names) = with_screens(&text);
        all.extend(names);
        if text != want {
            if std::env::var_os("README_UPDATE").is_some() {
                std::fs::write(
                    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(&rel),
                    &want,
                )
                .unwrap();
            } else {
                stale.push(rel);
            }
        }
    }
    assert!(
        all.len() >= 3,
        "the README and docs show their screens: {all:?}"
    );
    assert!(
        stale.is_empty(),
        "a screen in {stale:?} differs from its snapshot; run README_UPDATE=1 cargo test --test project readme::"
    );
}

/// `[text](target)` links of a Markdown page whose target is a relative path.
fn relative_links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let Some(end) = after.find(')') else { break };
        let target = &after[..end];
        if !target.contains("://") && !target.starts_with('#') && !target.starts_with("mailto:") {
            out.push(target.split('#').next().unwrap_or(target).to_string());
        }
        rest = &after[end..];
    }
    out
}

#[test]
fn every_page_is_linked_and_every_link_resolves() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let from_readme = relative_links(&readme());
    let mut broken = Vec::new();
    for rel in pages() {
        if rel != "README.md" && !from_readme.iter().any(|l| l == &rel) {
            broken.push(format!("{rel} is not linked from the README"));
        }
        let dir = root.join(&rel).parent().unwrap().to_path_buf();
        for link in relative_links(&page(&rel)) {
            if !dir.join(&link).exists() {
                broken.push(format!("{rel} links to {link}, which does not exist"));
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}
