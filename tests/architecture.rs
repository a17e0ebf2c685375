//! The crates' files import one another without cycles (docs/ARCHITECTURE.md): a file of
//! the core, the protocol or the tasks crate never uses, through `crate::` or `super::`,
//! a file that uses it back. A module's items are named by the file that defines them;
//! names the crate root re-exports count as the file they come from.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module path (`sim::telemetry`, `` for the root) → the file's text, comments and unit
/// tests left out.
fn modules(src: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut dirs = vec![src.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path.strip_prefix(src).unwrap().with_extension("");
            let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
            if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
                parts.pop();
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let text = match text.find("#[cfg(test)]\nmod tests") {
                Some(i) => text[..i].to_string(),
                None => text,
            };
            let code: String =
                text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
            out.insert(parts.join("::"), code);
        }
    }
    out
}

/// The names the crate root re-exports, with the module each comes from.
fn reexports(root: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for stmt in root.split(';') {
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else { continue };
        let first = rest.split("::").next().unwrap_or("").trim().to_string();
        let names = match (rest.find('{'), rest.rfind('}')) {
            (Some(a), Some(b)) => rest[a + 1..b].to_string(),
            _ => rest.rsplit("::").next().unwrap_or("").to_string(),
        };
        for name in names.split(',') {
            let name = name.split(" as ").last().unwrap_or("").trim();
            if !name.is_empty() {
                out.insert(name.to_string(), first.clone());
            }
        }
    }
    out
}

/// The edges `file → file it uses` of one crate.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let modules = modules(src);
    let reexported = reexports(modules.get("").map_or("", String::as_str));
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, text) in &modules {
        let here: Vec<&str> = if module.is_empty() { Vec::new() } else { module.split("::").collect() };
        let starts = text.match_indices("crate::").chain(text.match_indices("super::")).map(|(i, _)| i);
        for start in starts {
            // A path, not the end of a longer word.
            if text[..start].chars().next_back().is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let word = &text[start..];
            let (base, rest) = if let Some(r) = word.strip_prefix("crate::") {
                (Vec::new(), r)
            } else if let Some(r) = word.strip_prefix("super::") {
                (here[..here.len().saturating_sub(1)].to_vec(), r)
            } else {
                continue;
            };
            // The path's segments, then any `{a, b}` group of names.
            let path: String =
                rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect();
            let mut targets: Vec<Vec<String>> = Vec::new();
            let segments: Vec<String> =
                path.split("::").filter(|s| !s.is_empty()).map(str::to_string).collect();
            let after = &rest[path.len()..];
            if after.starts_with('{') {
                let group = &after[1..after.find('}').unwrap_or(after.len())];
                for name in group.split(',') {
                    let first = name.trim().split("::").next().unwrap_or("").to_string();
                    let mut t = segments.clone();
                    if first != "self" && !first.is_empty() {
                        t.push(first);
                    }
                    targets.push(t);
                }
            } else {
                targets.push(segments);
            }
            for t in targets {
                let full: Vec<String> = base.iter().map(|s| s.to_string()).chain(t).collect();
                // The longest prefix that is a file; else a name the root re-exports.
                let target = (1..=full.len())
                    .rev()
                    .map(|k| full[..k].join("::"))
                    .find(|m| modules.contains_key(m))
                    .or_else(|| full.first().and_then(|n| reexported.get(n).cloned()));
                if let Some(target) = target
                    && !target.is_empty()
                    && target != *module
                    && !module.starts_with(&format!("{target}::"))
                {
                    edges.entry(module.clone()).or_default().insert(target);
                }
            }
        }
    }
    edges
}

/// A cycle of `edges`, if there is one.
fn cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        done: &mut BTreeSet<String>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == node) {
            let mut c = path[i..].to_vec();
            c.push(node.to_string());
            return Some(c);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, edges, done, path) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges.keys().find_map(|n| visit(n, edges, &mut done, &mut Vec::new()))
}

#[test]
fn no_file_of_the_core_the_protocol_or_the_tasks_crate_imports_its_importer() {
    for krate in ["rms-core", "rms-protocol", "rms-tasks"] {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates").join(krate).join("src");
        let edges = graph(&src);
        assert!(edges.values().map(BTreeSet::len).sum::<usize>() > 5, "{krate}: the imports were read");
        assert_eq!(cycle(&edges), None, "{krate}: a cycle of files");
    }
}

#[test]
fn a_cycle_is_found() {
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    edges.entry("sim".into()).or_default().insert("fault".into());
    edges.entry("fault".into()).or_default().insert("task".into());
    assert_eq!(cycle(&edges), None);
    edges.entry("task".into()).or_default().insert("sim".into());
    assert_eq!(cycle(&edges).map(|c| c.len()), Some(4));
}
