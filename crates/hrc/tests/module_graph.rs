//! No new module cycles (issue #25): parses the `use crate::…`, `use super::…`, `use self::…` trees
//! and the inline `crate::…` / `super::…` paths of every crate's `src/` into a module graph, finds its
//! strongly connected components, prints one cycle of each (with the file and line of every edge),
//! and fails on any cycle that `module_cycles_allowed.txt` does not name. Re-exports (`pub use`)
//! are not edges: a path through one resolves to the module that defines the item. Test modules
//! (`#[cfg(test)] mod … { … }`) are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

#[path = "module_graph/lexer.rs"]
mod lexer;
use crate::source_files::rust_files;
use lexer::{ident_char, strip};

/// One module of one crate, `a::b` (the crate root is the empty path).
type Module = String;

/// Where a module uses another: file and line of the first reference.
#[derive(Clone, Debug)]
struct Site {
    file: String,
    line: usize,
}

/// The module graph of one crate.
#[derive(Default)]
struct Graph {
    /// Every module of the crate and its file.
    files: BTreeMap<Module, PathBuf>,
    /// `pub use` re-exports: module → item name → the module path it names (unresolved).
    reexports: BTreeMap<Module, BTreeMap<String, Vec<String>>>,
    /// Edges `from → to` with the first place `from` refers to `to`.
    edges: BTreeMap<Module, BTreeMap<Module, Site>>,
}

/// A `use` tree flattened into full paths, or an inline path, found in a module.
struct Reference {
    /// Module (file module plus inline modules) in which the path is written.
    scope: Vec<String>,
    /// The path's segments, `crate`/`super`/`self` included.
    path: Vec<String>,
    line: usize,
    reexport: bool,
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The module path of a file under `src/` (`lib.rs` → root, `a/mod.rs` and `a.rs` → `a`).
fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts.join("::")
}

/// Line number (1-based) of byte offset `at` in `text`.
fn line_at(text: &str, at: usize) -> usize {
    text[..at].bytes().filter(|&c| c == b'\n').count() + 1
}

/// Expands a `use` tree (`a::{b, c::{d, e as f}, self}`) into paths of segments.
fn expand_tree(tree: &str, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let mut base = prefix.to_vec();
        base.extend(segments(&tree[..open]));
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let (mut depth, mut start) = (0, 0);
        for (k, ch) in inner.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand_tree(&inner[start..k], &base, out);
                    start = k + 1;
                }
                _ => {}
            }
        }
        expand_tree(&inner[start..], &base, out);
    } else if !tree.is_empty() {
        let mut p = prefix.to_vec();
        p.extend(segments(tree.split(" as ").next().unwrap()));
        if p.last().is_some_and(|s| s == "self") {
            p.pop();
        }
        out.push(p);
    }
}

fn segments(s: &str) -> Vec<String> {
    s.split("::")
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(String::from)
        .collect()
}

/// The references of one file's code (comments and literals stripped), with their scopes.
fn references(code: &str, file_module: &[String]) -> Vec<Reference> {
    let mut refs = Vec::new();
    // Inline modules: (name, brace depth at which the block closes); test modules are skipped.
    let mut scope: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let bytes = code.as_bytes();
    let mut i = 0;
    let mut skip_until: Option<usize> = None;
    while i < bytes.len() {
        let rest = &code[i..];
        let boundary = i == 0 || !ident_char(code[..i].chars().last().as_ref());
        if bytes[i] == b'{' {
            depth += 1;
        } else if bytes[i] == b'}' {
            depth -= 1;
            if skip_until == Some(depth) {
                skip_until = None;
            }
            if scope.last().is_some_and(|(_, d)| *d == depth) {
                scope.pop();
            }
        } else if skip_until.is_some() {
        } else if boundary && rest.starts_with("#[cfg(test)]") {
            let after = rest["#[cfg(test)]".len()..].trim_start();
            let after = after.strip_prefix("pub ").unwrap_or(after).trim_start();
            // An inline `mod tests { .. }`, not `mod tests;` (a file: `None < Some` would
            // take a file module at the end of its parent for an inline one).
            let inline = match (after.find('{'), after.find(';')) {
                (Some(open), semi) => semi.is_none_or(|semi| open < semi),
                (None, _) => false,
            };
            if after.starts_with("mod ") && inline {
                skip_until = Some(depth);
                i += rest.find('{').unwrap();
                depth += 1;
            }
        } else if boundary && rest.starts_with("mod ") {
            let head = &rest[4..rest.find(['{', ';']).unwrap_or(rest.len())];
            if rest[4 + head.len()..].starts_with('{') {
                scope.push((head.trim().to_string(), depth));
            }
        } else if boundary
            && (rest.starts_with("use ")
                || rest.starts_with("pub use ")
                || rest.starts_with("pub(crate) use "))
        {
            let end = rest.find(';').unwrap_or(rest.len());
            let stmt = &rest[..end];
            let reexport = stmt.starts_with("pub");
            let tree = &stmt[stmt.find("use ").unwrap() + 4..];
            let mut paths = Vec::new();
            expand_tree(tree, &[], &mut paths);
            let here = full_scope(file_module, &scope);
            for path in paths {
                refs.push(Reference {
                    scope: here.clone(),
                    path,
                    line: line_at(code, i),
                    reexport,
                });
            }
            i += end;
            continue;
        } else if boundary && (rest.starts_with("crate::") || rest.starts_with("super::")) {
            let len = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(rest.len());
            let path = segments(&rest[..len]);
            refs.push(Reference {
                scope: full_scope(file_module, &scope),
                path,
                line: line_at(code, i),
                reexport: false,
            });
            i += len;
            continue;
        }
        i += 1;
    }
    refs
}

fn full_scope(file_module: &[String], inline: &[(String, usize)]) -> Vec<String> {
    file_module
        .iter()
        .cloned()
        .chain(inline.iter().map(|(n, _)| n.clone()))
        .collect()
}

/// The absolute path (from the crate root) that `r` names, or `None` for an extern path.
fn absolute(r: &Reference, g: &Graph) -> Option<Vec<String>> {
    let mut base = r.scope.clone();
    let mut segs = r.path.iter().peekable();
    match segs.peek().map(|s| s.as_str()) {
        Some("crate") => {
            segs.next();
            base.clear();
        }
        Some("self") => {
            segs.next();
        }
        Some("super") => {
            while segs.peek().is_some_and(|s| *s == "super") {
                segs.next();
                base.pop();
            }
        }
        Some(first) => {
            // A 2018 relative path to a child module (`use model::Model;` in lib.rs).
            let mut child = base.clone();
            child.push(first.to_string());
            if !g.files.contains_key(&child.join("::")) {
                return None;
            }
        }
        None => return None,
    }
    base.extend(segs.cloned());
    Some(base)
}

/// The module that defines what `path` names: its longest module prefix, followed through
/// re-exports (a bounded number of hops).
fn resolve(g: &Graph, mut path: Vec<String>) -> Module {
    for _ in 0..8 {
        let mut k = path.len();
        while k > 0 && !g.files.contains_key(&path[..k].join("::")) {
            k -= 1;
        }
        let module = path[..k].join("::");
        let Some(name) = path.get(k) else {
            return module;
        };
        match g.reexports.get(&module).and_then(|m| m.get(name)) {
            Some(target) if *target != path => {
                let mut next = target.clone();
                next.extend(path[k + 1..].iter().cloned());
                path = next;
            }
            _ => return module,
        }
    }
    path.join("::")
}

fn graph_of(src: &Path) -> Graph {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut g = Graph::default();
    for f in &files {
        g.files.insert(module_of(src, f), f.clone());
    }
    let mut all = Vec::new();
    for f in &files {
        let m = module_of(src, f);
        let code = strip(&std::fs::read_to_string(f).unwrap());
        let scope = segments(&m);
        let rel = f
            .strip_prefix(workspace())
            .unwrap_or(f)
            .display()
            .to_string();
        for r in references(&code, &scope) {
            all.push((m.clone(), rel.clone(), r));
        }
    }
    for (m, _, r) in &all {
        if let (true, Some(abs)) = (r.reexport, absolute(r, &g)) {
            if let Some(name) = abs.last() {
                g.reexports
                    .entry(m.clone())
                    .or_default()
                    .insert(name.clone(), abs.clone());
            }
        }
    }
    for (m, file, r) in &all {
        if r.reexport {
            continue;
        }
        let Some(mut abs) = absolute(r, &g) else {
            continue;
        };
        if abs.last().is_some_and(|s| s == "*") {
            abs.pop();
        }
        let to = resolve(&g, abs);
        if to != *m && g.files.contains_key(&to) {
            let site = Site {
                file: file.clone(),
                line: r.line,
            };
            g.edges
                .entry(m.clone())
                .or_default()
                .entry(to)
                .or_insert(site);
        }
    }
    g
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(g: &Graph) -> Vec<BTreeSet<Module>> {
    struct St<'a> {
        g: &'a Graph,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<BTreeSet<Module>>,
    }
    fn visit<'a>(s: &mut St<'a>, v: &'a str) {
        let k = s.index.len();
        s.index.insert(v, k);
        s.low.insert(v, k);
        s.stack.push(v);
        s.on.insert(v);
        if let Some(next) = s.g.edges.get(v) {
            for w in next.keys() {
                if !s.index.contains_key(w.as_str()) {
                    visit(s, w);
                    let lw = s.low[w.as_str()];
                    let lv = s.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if s.on.contains(w.as_str()) {
                    let iw = s.index[w.as_str()];
                    let lv = s.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = BTreeSet::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                comp.insert(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                s.out.push(comp);
            }
        }
    }
    let mut s = St {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.files.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out
}

/// One cycle through the component's smallest module, each edge with its site.
fn one_cycle(g: &Graph, comp: &BTreeSet<Module>) -> String {
    let start = comp.iter().next().unwrap().clone();
    // Breadth-first from start's successors back to start, inside the component.
    let mut prev: BTreeMap<Module, Module> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([start.clone()]);
    'search: while let Some(v) = queue.pop_front() {
        for w in g.edges.get(&v).into_iter().flat_map(|e| e.keys()) {
            if !comp.contains(w) || prev.contains_key(w) {
                continue;
            }
            prev.insert(w.clone(), v.clone());
            if *w == start {
                break 'search;
            }
            queue.push_back(w.clone());
        }
    }
    let mut path = vec![start.clone()];
    let mut at = prev[&start].clone();
    while at != start {
        path.push(at.clone());
        at = prev[&at].clone();
    }
    path.push(start);
    path.reverse();
    let hops: Vec<String> = path
        .windows(2)
        .map(|w| {
            let s = &g.edges[&w[0]][&w[1]];
            format!("{} -> {} ({}:{})", name(&w[0]), name(&w[1]), s.file, s.line)
        })
        .collect();
    hops.join(", ")
}

fn name(m: &str) -> &str {
    if m.is_empty() {
        "lib"
    } else {
        m
    }
}

/// The allowed cycles: one a line, `crate: module module …` (the component's members).
fn allowed() -> Vec<(String, BTreeSet<Module>)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/module_cycles_allowed.txt");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .map(|l| l.trim())
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (krate, mods) = l.split_once(':').unwrap_or_else(|| {
                panic!(
                    "{}: `{l}`: expected `crate: module module ...`",
                    path.display()
                )
            });
            (
                krate.trim().to_string(),
                mods.split_whitespace().map(String::from).collect(),
            )
        })
        .collect()
}

#[test]
fn no_module_cycles_beyond_the_allow_list() {
    let allow = allowed();
    let mut crates: Vec<PathBuf> = std::fs::read_dir(workspace().join("crates"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    crates.sort();
    let (mut found, mut new) = (Vec::new(), Vec::new());
    for c in crates {
        let src = c.join("src");
        if !src.is_dir() {
            continue;
        }
        let krate = c.file_name().unwrap().to_string_lossy().into_owned();
        let g = graph_of(&src);
        for comp in cycles(&g) {
            let members: Vec<&str> = comp.iter().map(|m| name(m)).collect();
            let line = format!("{krate}: {}", members.join(" "));
            println!("cycle {line}\n    {}", one_cycle(&g, &comp));
            let named: BTreeSet<Module> = comp.iter().map(|m| name(m).to_string()).collect();
            if !allow.iter().any(|(k, a)| *k == krate && named.is_subset(a)) {
                new.push(format!("{line}\n    {}", one_cycle(&g, &comp)));
            }
            found.push((krate.clone(), named));
        }
    }
    for (k, a) in &allow {
        if !found
            .iter()
            .any(|(fk, f)| fk == k && f.is_subset(a) && !f.is_empty())
        {
            println!(
                "allow-list entry no longer a cycle (remove it): {k}: {}",
                a.iter().cloned().collect::<Vec<_>>().join(" ")
            );
        }
    }
    println!("{} module cycles (allowed: {})", found.len(), allow.len());
    assert!(
        new.is_empty(),
        "module cycles not in tests/module_cycles_allowed.txt:\n{}",
        new.join("\n")
    );
    assert!(
        found.len() <= allow.len(),
        "{} cycles, allow-list names {}",
        found.len(),
        allow.len()
    );
}

/// The parser on a small crate: grouped trees, re-exports, inline and test modules.
#[test]
fn the_parser_finds_a_cycle_through_a_reexport_and_ignores_test_modules() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    std::fs::create_dir_all(src.join("d")).unwrap();
    let w = |p: &str, t: &str| std::fs::write(src.join(p), t).unwrap();
    w("lib.rs", "mod a; mod b; mod c; mod d; pub use b::Bee;\n");
    w("a.rs", "use crate::{Bee, c::{self, Sea as S}};\n// use crate::d::X;\nfn f() { let _ = \"crate::d::X\"; }\n");
    w("b.rs", "pub struct Bee;\nfn g() { super::a::f(); }\n");
    w(
        "c.rs",
        "#[cfg(test)]\nmod tests { use crate::d::X; }\nmod inner { use super::super::d::X; }\n",
    );
    w("d/mod.rs", "mod e;\npub use self::e::X;\n");
    w("d/e.rs", "pub struct X; use crate::c::Sea;\n");
    let g = graph_of(&src);
    let comps = cycles(&g);
    let want: BTreeSet<Module> = ["a", "b"].map(String::from).into();
    let want2: BTreeSet<Module> = ["c", "d::e"].map(String::from).into();
    assert_eq!(comps.len(), 2, "{comps:?} {:?}", g.edges);
    assert!(comps.contains(&want) && comps.contains(&want2), "{comps:?}");
    assert!(
        !g.edges["a"].contains_key("d"),
        "comments and strings are not references"
    );
    assert!(
        !g.edges.contains_key("d"),
        "re-exports are not edges: {:?}",
        g.edges
    );
}
