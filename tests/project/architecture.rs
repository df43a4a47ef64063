//! The shape rule from STYLE.md: the core never touches the terminal. Only `src/tui/` and `src/main.rs`
//! may name ratatui, crossterm or tui_textarea; and every module file opens with a `//!` line.
#![allow(clippy::unwrap_used)]

use crate::module_graph;
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read src dir").flatten() {
        let p = entry.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn src_files() -> Vec<PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(
        files.len() > 3,
        "found too few source files under {}",
        src.display()
    );
    files
}

#[test]
fn only_the_tui_imports_terminal_crates() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut offenders = Vec::new();
    for f in src_files() {
        let rel = f
            .strip_prefix(&src)
            .expect("under src")
            .to_string_lossy()
            .replace('\\', "/");
        if rel.starts_with("tui/") || rel == "main.rs" {
            continue;
        }
        let text = std::fs::read_to_string(&f).expect("read source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for krate in ["ratatui", "crossterm", "tui_textarea"] {
                if code.contains(&format!("{krate}::")) || code.contains(&format!("use {krate}")) {
                    offenders.push(format!("src/{rel}:{}: {}", n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "terminal crates used outside src/tui/:\n{}",
        offenders.join("\n")
    );
}

#[test]
fn every_module_says_what_it_owns() {
    let missing: Vec<String> = src_files()
        .into_iter()
        .filter(|f| {
            let text = std::fs::read_to_string(f).unwrap_or_default();
            !text.trim_start().starts_with("//!")
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        missing.is_empty(),
        "files without a leading //! line:\n{}",
        missing.join("\n")
    );
}

/// The app (state and update) never reaches into the view: geometry, the step-4 row model and the
/// JSON line finder live beside it, and the view draws from what the app holds.
#[test]
fn the_app_does_not_import_the_view() {
    let app_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/tui/app");
    let mut files = Vec::new();
    rust_files(&app_dir, &mut files);
    assert!(
        files.len() > 3,
        "found too few files under {}",
        app_dir.display()
    );
    let mut offenders = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("read source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if code.contains("view::") || code.contains("use super::super::view") {
                offenders.push(format!("{}:{}: {}", f.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "src/tui/app/ imports the view:\n{}",
        offenders.join("\n")
    );
}

/// The layer map (docs/development.md): the modules each top-level module builds on directly; it
/// may import those and, through them, everything they may import. A module missing from the map
/// fails the test. The binary's `src/cli/` sits on top (it names the library as `pddl_forge::`,
/// which this graph does not follow).
const LAYERS: &[(&str, &[&str])] = &[
    ("text", &[]),
    ("digest", &[]),
    ("atomic", &[]),
    ("planner_kind", &[]),
    ("patch", &[]),
    ("diagnostic", &["text", "patch"]),
    ("model", &["diagnostic"]),
    ("check", &["model"]),
    ("pddl", &["model"]),
    ("plan", &["pddl", "atomic", "digest", "planner_kind"]),
    ("llm", &["model"]),
    ("behaviour", &["plan", "check"]),
    ("pipeline", &["llm", "behaviour"]),
    ("tui", &["pipeline"]),
    ("cli", &[]),
];

/// What `module` may import: the layers below it, transitively.
fn allowed_below(module: &str) -> std::collections::BTreeSet<&'static str> {
    let direct = |m: &str| -> &'static [&'static str] {
        LAYERS
            .iter()
            .find(|(n, _)| *n == m)
            .map(|(_, a)| *a)
            .unwrap_or_else(|| {
                panic!("src/{m} is not in the layer map of tests/project/architecture.rs")
            })
    };
    let mut out = std::collections::BTreeSet::new();
    let mut todo: Vec<&'static str> = direct(module).to_vec();
    while let Some(m) = todo.pop() {
        if out.insert(m) {
            todo.extend_from_slice(direct(m));
        }
    }
    out
}

#[test]
fn the_layer_map_reads_as_documented() {
    let pipeline = allowed_below("pipeline");
    for m in [
        "llm",
        "behaviour",
        "plan",
        "check",
        "pddl",
        "model",
        "diagnostic",
        "text",
    ] {
        assert!(
            pipeline.contains(m),
            "pipeline may import {m}: {pipeline:?}"
        );
    }
    assert!(
        !allowed_below("plan").contains("check"),
        "plan builds on pddl, not on check"
    );
    assert!(!allowed_below("model").contains("pddl"));
}

#[test]
fn no_module_imports_a_layer_above_it() {
    let graph = module_graph::Graph::of_crate();
    let mut offenders = Vec::new();
    for (from, targets) in &graph.edges {
        let top = from.split("::").next().unwrap_or("");
        if top.is_empty() {
            continue; // lib.rs declares the modules
        }
        let allowed = allowed_below(top);
        for to in targets {
            let to_top = to.split("::").next().unwrap_or("");
            if to_top != top && !allowed.contains(&to_top) {
                offenders.push(format!("{from} imports {to}"));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "imports against the layer map:\n{}",
        offenders.join("\n")
    );
}

#[test]
fn no_files_import_each_other_in_a_circle() {
    let graph = module_graph::Graph::of_crate();
    // The graph sees real imports: task compilation and its users, as the lib spells them.
    assert!(
        graph
            .edges
            .get("plan::search")
            .is_some_and(|t| !t.is_empty())
            && graph.edges.values().flatten().any(|t| t == "model"),
        "the module graph found too few imports: {:?}",
        graph.edges.get("plan::search")
    );
    let circles: Vec<String> = graph
        .circles()
        .into_iter()
        .map(|c| format!("{} files: {}", c.len(), c.join(", ")))
        .collect();
    assert!(
        circles.is_empty(),
        "modules that import each other in a circle (split shared types or helpers into a module \
         both can import):\n{}",
        circles.join("\n")
    );
}
