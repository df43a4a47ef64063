//! The crate's module graph as the source text spells it: one node per file under `src/`, an edge
//! for every `crate::` or `super::` path that names another module (through the re-exports of a
//! parent's `mod.rs`), and the circles (strongly connected groups of files) in it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path (`plan::task`; the crate root is the empty string).
pub type Module = String;

pub struct Graph {
    /// Every module and the source file it lives in.
    pub files: BTreeMap<Module, PathBuf>,
    /// `from -> to`: `from` names something of `to` (never its own ancestor or itself).
    pub edges: BTreeMap<Module, BTreeSet<Module>>,
}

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

/// `src/plan/task.rs` -> `plan::task`, `src/plan/mod.rs` -> `plan`, `src/lib.rs` -> ``.
fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file
        .strip_prefix(src)
        .expect("under src")
        .with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts == ["lib"] || parts == ["main"] {
        parts.clear();
    }
    parts.join("::")
}

/// The code of a file without comments, string contents and its trailing unit-test module (whose
/// imports are the tests' business, not the module's).
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '"' => {
                let mut escaped = false;
                for c in chars.by_ref() {
                    if escaped {
                        escaped = false;
                    } else if c == '\\' {
                        escaped = true;
                    } else if c == '"' {
                        break;
                    }
                }
                out.push_str("\"\"");
            }
            // A char literal such as '"' or '{' (lifetimes have no closing quote soon after).
            '\'' => {
                let rest: String = chars.clone().take(4).collect();
                if let Some(end) = rest.find('\'').filter(|&e| e > 0) {
                    for _ in 0..=end {
                        chars.next();
                    }
                    out.push_str("' '");
                } else {
                    out.push(c);
                }
            }
            _ => out.push(c),
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The full paths a piece of code names from `at` (`crate::a::{b, c::d}` gives `a::b` and `a::c::d`),
/// as segment lists relative to the crate root.
fn paths_named(code: &str, at: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let starts = (i == 0 || !is_ident(bytes[i - 1]))
            && (code_at(&bytes, i, "crate::") || code_at(&bytes, i, "super::"));
        if !starts {
            i += 1;
            continue;
        }
        let mut base: Vec<String> = Vec::new();
        if code_at(&bytes, i, "crate::") {
            i += "crate::".len();
        } else {
            base = at.to_vec();
            while code_at(&bytes, i, "super::") {
                base.pop();
                i += "super::".len();
            }
        }
        let (tree, end) = use_tree(&bytes, i);
        i = end;
        for t in tree {
            let mut p = base.clone();
            p.extend(t);
            out.push(p);
        }
    }
    out
}

fn code_at(chars: &[char], i: usize, s: &str) -> bool {
    s.chars()
        .enumerate()
        .all(|(k, c)| chars.get(i + k) == Some(&c))
}

/// Reads `a::b::{c, d::e}` from `i`: the paths it names and where it ends.
fn use_tree(chars: &[char], mut i: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    loop {
        let start = i;
        while i < chars.len() && is_ident(chars[i]) {
            i += 1;
        }
        if i > start {
            prefix.push(chars[start..i].iter().collect::<String>());
        }
        if code_at(chars, i, "::{") {
            i += 3;
            let mut out = Vec::new();
            loop {
                while i < chars.len() && (chars[i].is_whitespace() || chars[i] == ',') {
                    i += 1;
                }
                if i >= chars.len() || chars[i] == '}' {
                    return (if out.is_empty() { vec![prefix] } else { out }, i + 1);
                }
                let (inner, end) = use_tree(chars, i);
                if end == i {
                    i += 1; // `*`, `self` as a keyword already read, or stray text
                    continue;
                }
                for t in inner {
                    let mut p = prefix.clone();
                    p.extend(t.into_iter().filter(|s| s != "self"));
                    out.push(p);
                }
                i = end;
                // skip `as name`
                while i < chars.len() && !matches!(chars[i], ',' | '}') {
                    i += 1;
                }
            }
        }
        if code_at(chars, i, "::") && chars.get(i + 2).is_some_and(|&c| is_ident(c)) {
            i += 2;
            continue;
        }
        return (vec![prefix], i);
    }
}

/// `pub use child::{A, B}` and `pub(crate) use child::A` in a module: name -> the child's path.
fn re_exports(code: &str, at: &[String]) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for stmt in code.split(';') {
        let s = stmt.trim();
        let Some(rest) = s
            .strip_prefix("pub use ")
            .or_else(|| s.strip_prefix("pub(crate) use "))
        else {
            continue;
        };
        let chars: Vec<char> = rest.chars().collect();
        let (tree, _) = use_tree(&chars, 0);
        for mut path in tree {
            let Some(name) = path.pop() else { continue };
            let full: Vec<String> = if path.first().is_some_and(|s| s == "crate") {
                path[1..].to_vec()
            } else {
                at.iter().cloned().chain(path).collect()
            };
            out.insert(name, full);
        }
    }
    out
}

impl Graph {
    pub fn of_crate() -> Graph {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut paths = Vec::new();
        rust_files(&src, &mut paths);
        let mut files = BTreeMap::new();
        let mut code = BTreeMap::new();
        for p in paths {
            if p.ends_with("main.rs") && p.parent() == Some(src.as_path()) {
                continue; // the binary crate names the library as `pddl_forge::`
            }
            let m = module_of(&src, &p);
            let text = std::fs::read_to_string(&p).expect("read source");
            code.insert(m.clone(), code_of(&text));
            files.insert(m, p);
        }
        let split = |m: &str| -> Vec<String> {
            if m.is_empty() {
                Vec::new()
            } else {
                m.split("::").map(String::from).collect()
            }
        };
        let exports: BTreeMap<Module, BTreeMap<String, Vec<String>>> = code
            .iter()
            .map(|(m, c)| (m.clone(), re_exports(c, &split(m))))
            .collect();
        let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
        for (m, c) in &code {
            let at = split(m);
            // a file module's own path is its module; `super` counts from the module itself
            for path in paths_named(c, &at) {
                let Some(target) = resolve(&files, &exports, path) else {
                    continue;
                };
                let ancestor =
                    target.is_empty() || m == &target || m.starts_with(&format!("{target}::"));
                if !ancestor {
                    edges.entry(m.clone()).or_default().insert(target);
                }
            }
        }
        Graph { files, edges }
    }

    /// Groups of two or more modules that import each other, each sorted, largest first.
    pub fn circles(&self) -> Vec<Vec<Module>> {
        let nodes: Vec<&Module> = self.files.keys().collect();
        let index: BTreeMap<&Module, usize> =
            nodes.iter().enumerate().map(|(i, m)| (*m, i)).collect();
        let adj: Vec<Vec<usize>> = nodes
            .iter()
            .map(|m| {
                self.edges
                    .get(*m)
                    .map(|t| t.iter().filter_map(|x| index.get(x).copied()).collect())
                    .unwrap_or_default()
            })
            .collect();
        let mut out: Vec<Vec<Module>> = tarjan(&adj)
            .into_iter()
            .filter(|c| c.len() > 1)
            .map(|c| {
                let mut v: Vec<Module> = c.into_iter().map(|i| nodes[i].clone()).collect();
                v.sort();
                v
            })
            .collect();
        out.sort_by(|a, b| b.len().cmp(&a.len()).then(a.cmp(b)));
        out
    }
}

/// The module a path names: its longest prefix that is a module, followed through re-exports of
/// that module when the next segment is re-exported from a child.
fn resolve(
    files: &BTreeMap<Module, PathBuf>,
    exports: &BTreeMap<Module, BTreeMap<String, Vec<String>>>,
    mut path: Vec<String>,
) -> Option<Module> {
    for _ in 0..8 {
        let (module, len) = (0..=path.len())
            .rev()
            .map(|n| (path[..n].join("::"), n))
            .find(|(m, _)| files.contains_key(m))?;
        let Some(next) = path.get(len) else {
            return Some(module);
        };
        match exports.get(&module).and_then(|e| e.get(next)) {
            Some(target) if target.len() > len || target[..] != path[..len] => {
                let mut p = target.clone();
                p.push(next.clone());
                p.extend(path[len + 1..].iter().cloned());
                path = p;
            }
            _ => return Some(module),
        }
    }
    None
}

/// Strongly connected components (iterative Tarjan).
fn tarjan(adj: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = adj.len();
    let (mut index, mut low) = (vec![usize::MAX; n], vec![0; n]);
    let (mut on, mut stack, mut out, mut next) = (vec![false; n], Vec::new(), Vec::new(), 0);
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut work = vec![(root, 0usize)];
        while let Some(&mut (v, ref mut k)) = work.last_mut() {
            if *k == 0 {
                index[v] = next;
                low[v] = next;
                next += 1;
                stack.push(v);
                on[v] = true;
            }
            if let Some(&w) = adj[v].get(*k) {
                *k += 1;
                if index[w] == usize::MAX {
                    work.push((w, 0));
                } else if on[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            work.pop();
            if let Some(&(u, _)) = work.last() {
                low[u] = low[u].min(low[v]);
            }
            if low[v] == index[v] {
                let mut comp = Vec::new();
                while let Some(w) = stack.pop() {
                    on[w] = false;
                    comp.push(w);
                    if w == v {
                        break;
                    }
                }
                out.push(comp);
            }
        }
    }
    out
}
