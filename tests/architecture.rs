//! The rooms of the crate stay in layers: no module uses one that uses it
//! back, among the top-level modules and among the files of one folder.
//! Read from the sources, so that a new `use` that closes a circle fails here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src is readable") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The file's module path below `src`: `format/build.rs` is `["format",
/// "build"]`, `format/mod.rs` is `["format"]`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The code of a file without its comments, so that a doc comment naming a
/// module is no use of it.
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The names that follow `prefix` in `text` as paths (`crate::math::…`,
/// `crate::{a, b}`, `super::x`).
fn names_after(text: &str, prefix: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    for (i, _) in text.match_indices(prefix) {
        let before = text[..i].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &text[i + prefix.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // The first name of each entry of a `{...}` group, nesting aside.
            let mut depth = 0;
            let mut start = true;
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && (c.is_alphanumeric() || c == '_') => {
                        names.insert(ident(&group[k..]));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            names.insert(ident(rest));
        }
    }
    names
}

/// A circle in `edges`, as the modules along it, if there is one.
fn find_cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(node.to_owned(), 1);
        stack.push(node.to_owned());
        for next in edges.get(node).into_iter().flatten() {
            match state.get(next.as_str()).copied().unwrap_or(0) {
                0 => {
                    if let Some(cycle) = visit(next, edges, state, stack) {
                        return Some(cycle);
                    }
                }
                1 => {
                    let from = stack.iter().position(|n| n == next).expect("on the stack");
                    let mut cycle = stack[from..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.to_owned(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in edges.keys() {
        if state.get(node.as_str()).copied().unwrap_or(0) == 0
            && let Some(cycle) = visit(node, edges, &mut state, &mut Vec::new())
        {
            return Some(cycle);
        }
    }
    None
}

/// The uses between modules: top-level modules by their `crate::` paths, and
/// the files of each folder by their `super::` paths to each other.
fn module_graphs() -> BTreeMap<String, BTreeMap<String, BTreeSet<String>>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let modules: Vec<(Vec<String>, String)> = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).expect("readable source");
            (module_of(&src, f), code(&text))
        })
        .filter(|(m, _)| !m.is_empty() && m[0] != "lib" && m[0] != "bin")
        .collect();
    let top: BTreeSet<String> = modules.iter().map(|(m, _)| m[0].clone()).collect();
    let mut graphs: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (module, text) in &modules {
        let crate_level = graphs.entry("crate".to_owned()).or_default();
        let uses = crate_level.entry(module[0].clone()).or_default();
        for name in names_after(text, "crate::") {
            if top.contains(&name) && name != module[0] {
                uses.insert(name);
            }
        }
        // A file's siblings: the other files of its folder.
        if module.len() >= 2 {
            let folder = module[..module.len() - 1].join("/");
            let siblings: BTreeSet<String> = modules
                .iter()
                .filter(|(m, _)| {
                    m.len() == module.len() && m[..m.len() - 1] == module[..module.len() - 1]
                })
                .map(|(m, _)| m[m.len() - 1].clone())
                .collect();
            let me = module[module.len() - 1].clone();
            let uses = graphs
                .entry(folder)
                .or_default()
                .entry(me.clone())
                .or_default();
            for name in names_after(text, "super::") {
                if siblings.contains(&name) && name != me {
                    uses.insert(name);
                }
            }
        }
    }
    graphs
}

#[test]
fn no_module_uses_one_that_uses_it_back() {
    let graphs = module_graphs();
    // The reader must see the rooms it is meant to guard.
    let crate_level = &graphs["crate"];
    assert!(crate_level.len() >= 15, "{:?}", crate_level.keys());
    assert!(crate_level["format"].contains("scene"));
    assert!(graphs["format"]["build"].contains("shapes"));
    for (folder, edges) in &graphs {
        if let Some(cycle) = find_cycle(edges) {
            panic!(
                "modules of {folder} use each other in a circle: {}",
                cycle.join(" -> ")
            );
        }
    }
}

#[test]
fn the_cycle_finder_finds_circles() {
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    edges.entry("a".into()).or_default().insert("b".into());
    edges.entry("b".into()).or_default().insert("c".into());
    assert_eq!(find_cycle(&edges), None);
    edges.entry("c".into()).or_default().insert("a".into());
    assert_eq!(
        find_cycle(&edges),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
    let grouped = names_after("use crate::{math::{DVec3, Ray}, scene};", "crate::");
    assert_eq!(grouped, ["math", "scene"].map(String::from).into());
}
