//! The modules form layers: no module depends, directly or through others, on a module that
//! depends on it. A dependency is a name one file takes from another (a `use` or a
//! `crate::`/`super::` path), resolved to the file that defines the item, through re-exports,
//! so a folder's `mod.rs` that only re-exports its files is no part of a circle, while a file
//! that takes a type its parent defines (and the parent that uses the file) is.
//!
//! No crate reads Rust module graphs from a test (cargo-modules is a cargo subcommand built on
//! rust-analyzer), so this reads the sources as text: enough for this crate's plain `use`
//! style, which the test also checks it understood (every `use crate::` name resolves).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use regex::Regex;

/// A module path, e.g. `["contact", "curve"]`; the crate root is empty.
type ModulePath = Vec<String>;

/// The source files of one crate root (`lib.rs` or `main.rs`) whose top-level module is
/// `belongs`, by module path, with comments and test modules removed.
fn crate_sources(
    src: &Path,
    root: &str,
    belongs: impl Fn(&str) -> bool,
) -> BTreeMap<ModulePath, String> {
    let mut sources = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    let test_module = Regex::new(r"(?s)#\[cfg\(test\)\]\s*mod tests\s*\{.*").unwrap();
    let line_comment = Regex::new(r"//[^\n]*").unwrap();
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let relative = path.strip_prefix(src).unwrap().with_extension("");
            let mut module: ModulePath = relative
                .iter()
                .map(|p| p.to_string_lossy().into_owned())
                .collect();
            if module.last().is_some_and(|m| m == "mod") {
                module.pop();
            }
            let is_root = module.len() == 1 && (module[0] == "lib" || module[0] == "main");
            if is_root {
                if module[0] != root.trim_end_matches(".rs") {
                    continue;
                }
                module.clear();
            }
            if module.first().is_some_and(|m| !belongs(m)) {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let text = test_module.replace(&text, "");
            sources.insert(module, line_comment.replace_all(&text, "").into_owned());
        }
    }
    sources
}

/// Every path a `use` tree names, e.g. `a::{b, c::{d, e as f}}` → `a::b`, `a::c::d`, `a::c::e`.
fn expand_use_tree(tree: &str) -> Vec<String> {
    let tree: String = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    let Some(open) = tree.find('{') else {
        let path = tree.split(" as ").next().unwrap_or("").trim();
        return vec![path.to_string()];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .flat_map(|p| expand_use_tree(&format!("{prefix}{p}")))
        .collect()
}

struct Crate {
    sources: BTreeMap<ModulePath, String>,
}

impl Crate {
    /// The module a path's leading segments name, seen from `from`, and the segments left.
    fn module_of<'a>(
        &self,
        from: &ModulePath,
        path: &'a [&'a str],
    ) -> Option<(ModulePath, &'a [&'a str])> {
        let (mut module, mut rest) = match path.first().copied() {
            Some("crate") => (Vec::new(), &path[1..]),
            Some("self") => (from.clone(), &path[1..]),
            Some("super") => (from[..from.len().saturating_sub(1)].to_vec(), &path[1..]),
            Some(child) => {
                let mut as_child = from.clone();
                as_child.push(child.to_string());
                if !self.sources.contains_key(&as_child) {
                    return None;
                }
                (from.clone(), path)
            }
            None => return None,
        };
        while rest.first() == Some(&"super") {
            module.pop();
            rest = &rest[1..];
        }
        while let Some(next) = rest.first() {
            let mut deeper = module.clone();
            deeper.push(next.to_string());
            if !self.sources.contains_key(&deeper) {
                break;
            }
            module = deeper;
            rest = &rest[1..];
        }
        Some((module, rest))
    }

    /// The file that defines `item` in `module` or below it, following `pub use`.
    fn definer(&self, module: &ModulePath, item: &str, depth: usize) -> Option<ModulePath> {
        let definition = Regex::new(&format!(
            r"\b(struct|enum|fn|trait|const|type|static|macro_rules!)\s+{}\b",
            regex::escape(item)
        ))
        .unwrap();
        let below: Vec<&ModulePath> = self
            .sources
            .keys()
            .filter(|m| m.starts_with(module))
            .collect();
        if let Some(m) = below
            .iter()
            .find(|m| definition.is_match(&self.sources[**m]))
        {
            return Some((*m).clone());
        }
        if depth > 4 {
            return None;
        }
        let reexport = Regex::new(r"(?s)pub use ([^;]+);").unwrap();
        for m in below {
            for tree in reexport.captures_iter(&self.sources[m]) {
                for path in expand_use_tree(&tree[1]) {
                    let segments: Vec<&str> = path.split("::").collect();
                    if segments.last() != Some(&item) {
                        continue;
                    }
                    let Some((target, _)) = self.module_of(m, &segments) else {
                        continue;
                    };
                    if let Some(found) = self.definer(&target, item, depth + 1) {
                        return Some(found);
                    }
                }
            }
        }
        None
    }

    /// The files each file takes names from.
    fn dependencies(&self) -> BTreeMap<ModulePath, BTreeSet<ModulePath>> {
        let use_statement = Regex::new(r"(?s)\buse\s+([^;]+);").unwrap();
        let inline_path = Regex::new(r"\b(?:crate|super)(?:::\w+)+").unwrap();
        let mut edges: BTreeMap<ModulePath, BTreeSet<ModulePath>> = BTreeMap::new();
        for (from, text) in &self.sources {
            let mut paths: Vec<String> = use_statement
                .captures_iter(text)
                .flat_map(|c| expand_use_tree(&c[1]))
                .collect();
            paths.extend(inline_path.find_iter(text).map(|m| m.as_str().to_string()));
            for path in paths {
                let segments: Vec<&str> = path.split("::").collect();
                let Some((module, rest)) = self.module_of(from, &segments) else {
                    continue;
                };
                let target = match rest.first() {
                    Some(&item) if item != "self" && item != "*" => {
                        let found = self.definer(&module, item, 0);
                        assert!(
                            found.is_some() || !path.starts_with("crate::"),
                            "{}: `{path}` names nothing this test can find",
                            from.join("::")
                        );
                        found.unwrap_or(module)
                    }
                    _ => module,
                };
                if &target != from {
                    edges.entry(from.clone()).or_default().insert(target);
                }
            }
        }
        edges
    }
}

/// The strongly connected components with more than one module (Tarjan).
fn circles(edges: &BTreeMap<ModulePath, BTreeSet<ModulePath>>) -> Vec<Vec<ModulePath>> {
    struct Search<'a> {
        edges: &'a BTreeMap<ModulePath, BTreeSet<ModulePath>>,
        index: BTreeMap<ModulePath, usize>,
        low: BTreeMap<ModulePath, usize>,
        stack: Vec<ModulePath>,
        found: Vec<Vec<ModulePath>>,
    }
    impl Search<'_> {
        fn visit(&mut self, v: &ModulePath) {
            let i = self.index.len();
            self.index.insert(v.clone(), i);
            self.low.insert(v.clone(), i);
            self.stack.push(v.clone());
            for w in self.edges.get(v).into_iter().flatten() {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let low = self.low[v].min(self.low[w]);
                    self.low.insert(v.clone(), low);
                } else if self.stack.contains(w) {
                    let low = self.low[v].min(self.index[w]);
                    self.low.insert(v.clone(), low);
                }
            }
            if self.low[v] == self.index[v] {
                let at = self.stack.iter().rposition(|m| m == v).unwrap();
                let component = self.stack.split_off(at);
                if component.len() > 1 {
                    self.found.push(component);
                }
            }
        }
    }
    let mut search = Search {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        found: Vec::new(),
    };
    for v in edges.keys() {
        if !search.index.contains_key(v) {
            search.visit(v);
        }
    }
    search.found
}

/// The top-level modules of the binary (`src/main.rs`); every other one is the library's.
const BINARY_MODULES: [&str; 2] = ["cli", "tui"];

fn assert_layered(root: &str, belongs: impl Fn(&str) -> bool) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let krate = Crate {
        sources: crate_sources(&src, root, belongs),
    };
    assert!(
        krate.sources.len() > 10,
        "read {} files",
        krate.sources.len()
    );
    let found = circles(&krate.dependencies());
    let names: Vec<String> = found
        .iter()
        .map(|c| {
            c.iter()
                .map(|m| {
                    if m.is_empty() {
                        "crate".into()
                    } else {
                        m.join("::")
                    }
                })
                .collect::<Vec<_>>()
                .join(" <-> ")
        })
        .collect();
    assert!(
        names.is_empty(),
        "{root}: import circles:\n{}",
        names.join("\n")
    );
}

#[test]
fn the_library_has_no_import_circle() {
    assert_layered("lib.rs", |m| !BINARY_MODULES.contains(&m));
}

#[test]
fn the_binary_has_no_import_circle() {
    assert_layered("main.rs", |m| BINARY_MODULES.contains(&m));
}

#[test]
fn a_circle_is_found() {
    let module = |m: &str| m.split("::").map(str::to_string).collect::<ModulePath>();
    let mut sources = BTreeMap::new();
    sources.insert(Vec::new(), "mod a; mod b;".to_string());
    sources.insert(
        module("a"),
        "use crate::b::Plate; pub struct Soil;".to_string(),
    );
    sources.insert(
        module("b"),
        "use super::a::Soil; pub struct Plate;".to_string(),
    );
    sources.insert(module("b::c"), "pub use super::Plate;".to_string());
    let krate = Crate { sources };
    let found = circles(&krate.dependencies());
    assert_eq!(found.len(), 1);
    assert_eq!(found[0].len(), 2);
}

#[test]
fn use_trees_expand_to_every_path() {
    assert_eq!(
        expand_use_tree("crate::a::{b, c::{d, e as f}, self}"),
        [
            "crate::a::b",
            "crate::a::c::d",
            "crate::a::c::e",
            "crate::a::self"
        ]
    );
}
