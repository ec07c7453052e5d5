//! The module graph of a crate, read from its sources, to check that no module imports
//! a module that imports it back (directly or around a loop).
//!
//! A module is a source file (`a/b.rs` or `a/b/mod.rs` is `a::b`). It *uses* another
//! module when its text names it through `crate::` or `super::` (in a `use`, or a path
//! in the code). A parent and its own descendants are left out of the graph: a parent
//! declares its children, and a child reaching for its parent's items is what nesting
//! is for; what must not happen is two siblings, or two modules of different branches,
//! leaning on each other. Comments are skipped; strings are not parsed, so the checker
//! errs on the side of seeing an edge.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module paths (`["app", "events"]`, `[]` for the crate root) and the modules each uses.
pub type Graph = BTreeMap<Vec<String>, BTreeSet<Vec<String>>>;

/// Reads every `.rs` file under `src` (a crate's `src/` folder) into its module graph.
pub fn read_crate(src: &Path) -> std::io::Result<Graph> {
    let mut files = Vec::new();
    collect(src, src, &mut files)?;
    let modules: BTreeSet<Vec<String>> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut graph = Graph::new();
    for (module, text) in &files {
        let mut uses = BTreeSet::new();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            for target in references(code, module) {
                // The longest prefix of the path that is a module of this crate.
                let found = (1..=target.len()).rev().map(|n| target[..n].to_vec()).find(|p| modules.contains(p));
                if let Some(t) = found {
                    if !t.starts_with(module) && !module.starts_with(&t) {
                        uses.insert(t);
                    }
                }
            }
        }
        graph.insert(module.clone(), uses);
    }
    Ok(graph)
}

/// The loops of the graph: each a list of modules, the first using the second and so
/// on, the last using the first. Empty when the graph has none.
pub fn cycles(graph: &Graph) -> Vec<Vec<Vec<String>>> {
    // Tarjan's strongly connected components; each component of more than one module
    // holds a loop.
    struct State<'g> {
        graph: &'g Graph,
        index: BTreeMap<&'g Vec<String>, usize>,
        low: BTreeMap<&'g Vec<String>, usize>,
        stack: Vec<&'g Vec<String>>,
        on_stack: BTreeSet<&'g Vec<String>>,
        found: Vec<Vec<Vec<String>>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g Vec<String>) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            let Some((w, _)) = s.graph.get_key_value(w) else { continue };
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if s.on_stack.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.clone());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.reverse();
                s.found.push(component);
            }
        }
    }
    let mut state = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !state.index.contains_key(v) {
            visit(&mut state, v);
        }
    }
    state.found
}

/// A module path as Rust writes it: `crate::a::b`.
pub fn display(module: &[String]) -> String {
    std::iter::once("crate").chain(module.iter().map(String::as_str)).collect::<Vec<_>>().join("::")
}

fn collect(root: &Path, dir: &Path, out: &mut Vec<(Vec<String>, String)>) -> std::io::Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.path());
    for entry in entries {
        let path = entry.path();
        if path.is_dir() {
            collect(root, &path, out)?;
        } else if path.extension().is_some_and(|e| e == "rs") {
            let relative = path.strip_prefix(root).expect("under the root").with_extension("");
            let mut module: Vec<String> =
                relative.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
            if matches!(module.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                module.pop();
            }
            out.push((module, std::fs::read_to_string(&path)?));
        }
    }
    Ok(())
}

/// The module paths a line of code names, resolved against `module`: `crate::a::b`
/// and `super::c` (with `use crate::{a, b::c}` groups opened one level).
fn references(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    let mut i = 0;
    while i < code.len() {
        let rest = &code[i..];
        let before_ok =
            i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b':');
        let (base, skip) = if before_ok && rest.starts_with("crate::") {
            (Vec::new(), "crate::".len())
        } else if before_ok && rest.starts_with("super::") {
            // `super::super::x` climbs once per `super`.
            let mut base = module.to_vec();
            let mut skip = 0;
            while code[i + skip..].starts_with("super::") {
                base.pop();
                skip += "super::".len();
            }
            (base, skip)
        } else {
            i += rest.chars().next().map_or(1, char::len_utf8);
            continue;
        };
        let tail = &code[i + skip..];
        if let Some(group) = tail.strip_prefix('{') {
            let inner = group.split('}').next().unwrap_or("");
            for item in inner.split(',') {
                let segments = path_segments(item.trim());
                if !segments.is_empty() {
                    out.push(base.iter().cloned().chain(segments).collect());
                }
            }
        } else {
            let segments = path_segments(tail);
            out.push(base.into_iter().chain(segments).collect());
        }
        i += skip;
    }
    out
}

/// The leading `a::b::c` of `text`, as segments (a `{` group or a non-identifier ends it).
fn path_segments(text: &str) -> Vec<String> {
    let mut segments = Vec::new();
    let mut rest = text;
    loop {
        let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(rest.len());
        if end == 0 {
            break;
        }
        segments.push(rest[..end].to_string());
        match rest[end..].strip_prefix("::") {
            Some(next) => rest = next,
            None => break,
        }
    }
    segments
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(path: &str) -> Vec<String> {
        path.split("::").filter(|s| !s.is_empty()).map(String::from).collect()
    }

    #[test]
    fn references_resolve_crate_super_and_groups() {
        let here = m("app::events");
        assert_eq!(references("use crate::gpu_scene::GpuScene;", &here), vec![m("gpu_scene::GpuScene")]);
        assert_eq!(references("use super::ui::Panel;", &here), vec![m("app::ui::Panel")]);
        assert_eq!(references("use crate::{a::X, b};", &here), vec![m("a::X"), m("b")]);
        assert!(references("let x = mycrate::foo;", &here).is_empty());
    }

    #[test]
    fn a_loop_of_three_is_found_and_a_chain_is_not() {
        let mut graph = Graph::new();
        graph.insert(m("a"), [m("b")].into());
        graph.insert(m("b"), [m("c")].into());
        graph.insert(m("c"), BTreeSet::new());
        assert!(cycles(&graph).is_empty());
        graph.insert(m("c"), [m("a")].into());
        assert_eq!(cycles(&graph), vec![vec![m("a"), m("b"), m("c")]]);
    }
}
