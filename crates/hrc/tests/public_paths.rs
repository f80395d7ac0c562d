//! One path per public item (issue #25, docs/ARCHITECTURE.md, "One path per public item"): parses
//! every `crates/*/src/lib.rs` and fails
//! - on a `pub mod` that [`NAMESPACES`] does not name (a module is private and its items are
//!   exported once, at the crate root), and on a kept namespace whose items are also exported at
//!   the root or that re-exports (`pub use`) anything itself;
//! - on a glob re-export (`pub use a::*`) at a crate root (its names cannot be checked);
//! - when two crates export the same name at their roots for two different items, except the
//!   names of [`SHARED_NAMES`]. A re-export of another workspace crate's item (the `hrc` facade's
//!   `pub use hrc_sim::RunStatus`, also through one of its private modules) is the same item, so
//!   it is no clash.
//!
//! Every failure names the crate, the item and the file (with its line).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[path = "module_graph/lexer.rs"]
mod lexer;
use lexer::strip;

/// The `pub mod`s kept as namespaces, with why: their items have generic names that read well
/// only with the module's name in front. Their items are not exported at the crate root.
const NAMESPACES: &[(&str, &str, &str)] = &[
    (
        "hrc-model",
        "bounded",
        "`bounded::singular_values`, `bounded::check_magnitudes`: numerics that always terminate",
    ),
    (
        "hrc-model",
        "linalg",
        "`linalg::Lu`, `linalg::norm1`, `linalg::inv_small`: small dense linear algebra",
    ),
    (
        "hrc-model",
        "rk4",
        "`rk4::step`, `rk4::Scratch`, `rk4::STAGE_OFFSETS`: the one RK4",
    ),
    (
        "hrc-model",
        "simd",
        "`simd::dispatch`, `simd::dispatch_with`: the one runtime target-feature dispatch",
    ),
    (
        "hrc-robot",
        "sample_models",
        "`sample_models::panda()`, `sample_models::PANDA_URDF`: the built-in robots",
    ),
    (
        "hrc-ros",
        "msg",
        "`msg::JointState`, `msg::Header`: ROS 2 messages under their ROS names (`sensor_msgs/msg`)",
    ),
    (
        "hrc-ros",
        "schema",
        "`schema::JOINT_STATE`: the `ros2msg` schema texts under the ROS names",
    ),
    (
        "hrc-ros-node",
        "msg",
        "`msg::JointState`, `msg::Wrench`: the node's DDS messages under their ROS names",
    ),
];

/// Names that several crates give different items on purpose, with why.
const SHARED_NAMES: &[(&str, &str)] = &[(
    "Result",
    "each crate's `Result<T>` alias of its own error enum, the `std::io::Result` convention",
)];

/// One crate's root, parsed.
struct Crate {
    /// Package name, `hrc-robot`.
    package: String,
    /// Rust name, `hrc_robot`.
    ident: String,
    /// Its `src/` folder.
    src: PathBuf,
    /// `src/lib.rs`, relative to the workspace (for the messages).
    lib: String,
    /// Its root exports.
    exports: Vec<Export>,
    /// Its `pub mod`s: name and line.
    pub_mods: Lines,
    /// Its glob re-exports: the path and line.
    globs: Lines,
}

/// Names with the line they are on.
type Lines = Vec<(String, usize)>;

/// An item: the crate (or namespace) that defines it and its name there.
type ItemId = (String, String);

/// One root export met in the name check, with the item it names.
struct Seen<'a> {
    krate: &'a Crate,
    export: &'a Export,
    id: ItemId,
}

/// One name a crate root exports.
#[derive(Clone, Debug)]
struct Export {
    /// The exported name.
    name: String,
    /// The `use` path (`model::RobotModel`, `hrc_sim::RunStatus`), or `self` for an item
    /// defined in `lib.rs`.
    path: Vec<String>,
    /// Line in `lib.rs`.
    line: usize,
}

/// A statement at brace depth 0 of stripped source: its text and first line.
fn top_level_statements(text: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let (mut depth, mut cur, mut start, mut line) = (0i32, String::new(), 1usize, 1usize);
    for c in text.chars() {
        if cur.trim().is_empty() {
            start = line;
        }
        if c == '\n' {
            line += 1;
        }
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        cur.push(c);
        if depth == 0 && (c == ';' || c == '}') {
            let stmt = std::mem::take(&mut cur);
            if stmt.trim() != ";" {
                // The line of the item itself, after its attributes.
                let skipped = stmt.len() - without_attributes(&stmt).len();
                let at = start + stmt[..skipped].trim_start().matches('\n').count();
                out.push((stmt, at));
            }
        }
    }
    out
}

/// The text after the attributes (`#[…]`, `#![…]`) and the leading space of a statement.
fn without_attributes(s: &str) -> &str {
    let mut s = s.trim_start();
    while s.starts_with('#') {
        let Some(end) = s.find(']') else { return s };
        s = s[end + 1..].trim_start();
    }
    s
}

/// The leaves of a `use` tree (`a::{b, c::D as E}`): each full path and the name it binds.
fn use_leaves(tree: &str, prefix: &[String], out: &mut Vec<(Vec<String>, String)>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let head: Vec<String> = split_path(tree[..open].trim_end_matches(':'));
        let mut base = prefix.to_vec();
        base.extend(head);
        let body = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let (mut depth, mut part) = (0, String::new());
        for c in body.chars().chain(std::iter::once(',')) {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    if !part.trim().is_empty() {
                        use_leaves(&part, &base, out);
                    }
                    part.clear();
                    continue;
                }
                _ => {}
            }
            part.push(c);
        }
        return;
    }
    let (path, alias) = match tree.split_once(" as ") {
        Some((p, a)) => (p, Some(a.trim().to_string())),
        None => (tree, None),
    };
    let mut full = prefix.to_vec();
    full.extend(split_path(path));
    let name = alias.unwrap_or_else(|| full.last().cloned().unwrap_or_default());
    if full.last().is_some_and(|l| l == "self") {
        full.pop();
    }
    out.push((full, name));
}

fn split_path(p: &str) -> Vec<String> {
    p.split("::")
        .map(|s| s.split_whitespace().collect::<String>())
        .filter(|s| !s.is_empty())
        .collect()
}

/// The item kind keywords a `pub` item at a crate root may start with.
const ITEM_KINDS: &[&str] = &[
    "fn", "struct", "enum", "trait", "type", "const", "static", "union", "mod",
];

/// The `pub` name a statement defines (`pub const fn f` → `f`), if it is a `pub` item.
fn pub_item(stmt: &str) -> Option<(String, String)> {
    let rest = without_attributes(stmt).strip_prefix("pub ")?;
    let mut words = rest.split(|c: char| c.is_whitespace() || "(<:;{=".contains(c));
    let mut kind = words.next()?;
    while matches!(kind, "const" | "unsafe" | "async" | "extern" | "") || kind.starts_with('"') {
        let next = words.next()?;
        if kind == "const" && !ITEM_KINDS.contains(&next) && !matches!(next, "unsafe" | "async") {
            return Some(("const".into(), next.to_string()));
        }
        kind = next;
    }
    ITEM_KINDS
        .contains(&kind)
        .then(|| Some((kind.to_string(), words.find(|w| !w.is_empty())?.to_string())))
        .flatten()
}

/// Root exports, `pub mod`s and globs of one `lib.rs` text.
fn parse_root(text: &str) -> (Vec<Export>, Lines, Lines) {
    let (mut exports, mut mods, mut globs) = (Vec::new(), Vec::new(), Vec::new());
    for (stmt, line) in top_level_statements(&strip(text)) {
        let s = without_attributes(&stmt);
        if let Some(tree) = s.strip_prefix("pub use ") {
            let mut leaves = Vec::new();
            use_leaves(tree.trim_end_matches(';'), &[], &mut leaves);
            for (path, name) in leaves {
                if name == "*" {
                    globs.push((path[..path.len() - 1].join("::"), line));
                } else {
                    exports.push(Export { name, path, line });
                }
            }
        } else if let Some((kind, name)) = pub_item(s) {
            if kind == "mod" {
                mods.push((name.clone(), line));
            }
            exports.push(Export {
                name,
                path: vec!["self".into()],
                line,
            });
        }
    }
    (exports, mods, globs)
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn crates() -> Vec<Crate> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(workspace().join("crates"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("src/lib.rs").is_file())
        .collect();
    dirs.sort();
    dirs.into_iter()
        .map(|dir| {
            let package = dir.file_name().unwrap().to_string_lossy().into_owned();
            let text = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap();
            let (exports, pub_mods, globs) = parse_root(&text);
            Crate {
                ident: package.replace('-', "_"),
                lib: format!("crates/{package}/src/lib.rs"),
                package,
                src: dir.join("src"),
                exports,
                pub_mods,
                globs,
            }
        })
        .collect()
}

/// The text of module `m` of a crate (`src/m.rs` or `src/m/mod.rs`), stripped.
fn module_text(src: &Path, m: &str) -> Option<String> {
    let a = src.join(format!("{m}.rs"));
    let b = src.join(m).join("mod.rs");
    std::fs::read_to_string(a)
        .or_else(|_| std::fs::read_to_string(b))
        .ok()
        .map(|t| strip(&t))
}

/// The item an export names: `(crate, name)` of its definition. A path into another workspace
/// crate, directly or through a `pub use` of a private module, resolves to that crate's export.
fn identity(
    all: &[Crate],
    c: &Crate,
    path: &[String],
    name: &str,
    depth: usize,
) -> (String, String) {
    let own = (c.ident.clone(), name.to_string());
    if depth > 8 || path.first().is_some_and(|s| s == "self") {
        return own;
    }
    let segs: Vec<&str> = path
        .iter()
        .map(String::as_str)
        .skip_while(|s| *s == "crate" || *s == "self")
        .collect();
    let Some(first) = segs.first() else {
        return own;
    };
    let last = segs.last().copied().unwrap_or(name);
    if let Some(other) = all.iter().find(|o| o.ident == *first && o.ident != c.ident) {
        return match other.exports.iter().find(|e| e.name == last) {
            Some(e) if segs.len() == 2 => identity(all, other, &e.path, &e.name, depth + 1),
            _ => (segs[..segs.len() - 1].join("::"), last.to_string()),
        };
    }
    // A private module of this crate: follow its own `pub use` of the item, if any.
    if segs.len() == 2 {
        if let Some(text) = module_text(&c.src, first) {
            for (stmt, _) in top_level_statements(&text) {
                if let Some(tree) = without_attributes(&stmt).strip_prefix("pub use ") {
                    let mut leaves = Vec::new();
                    use_leaves(tree.trim_end_matches(';'), &[], &mut leaves);
                    if let Some((p, _)) = leaves.iter().find(|(_, n)| n == last) {
                        let p = if p.first().is_some_and(|s| s == "super" || s == "crate") {
                            p[1..].to_vec()
                        } else {
                            p.clone()
                        };
                        return identity(all, c, &p, last, depth + 1);
                    }
                }
            }
        }
    }
    own
}

/// Everything [`crates`] breaks of the rules above, one message each.
fn problems(all: &[Crate]) -> Vec<String> {
    let mut out = Vec::new();
    for c in all {
        for (m, line) in &c.pub_mods {
            let kept = NAMESPACES.iter().any(|(p, n, _)| p == &c.package && n == m);
            if !kept {
                out.push(format!(
                    "crate {}: `pub mod {m}` ({}:{line}): make it `mod {m}` and export its items \
                     once at the crate root, or name it in NAMESPACES with why",
                    c.package, c.lib
                ));
                continue;
            }
            for e in &c.exports {
                let through: Vec<&str> = e
                    .path
                    .iter()
                    .map(String::as_str)
                    .skip_while(|s| *s == "crate" || *s == "self")
                    .collect();
                if through.len() > 1 && through[0] == m {
                    out.push(format!(
                        "crate {}: `{}` is exported at the root ({}:{}) and in its namespace \
                         `{}::{m}`: keep one path",
                        c.package, e.name, c.lib, e.line, c.ident
                    ));
                }
            }
            if let Some(text) = module_text(&c.src, m) {
                for (stmt, _) in top_level_statements(&text) {
                    if without_attributes(&stmt).starts_with("pub use ") {
                        out.push(format!(
                            "crate {}: the namespace `{}::{m}` re-exports `{}`: a second path",
                            c.package,
                            c.ident,
                            stmt.split_whitespace().collect::<Vec<_>>().join(" ")
                        ));
                    }
                }
            }
        }
        for (g, line) in &c.globs {
            out.push(format!(
                "crate {}: glob re-export `pub use {g}::*` ({}:{line}): name the items",
                c.package, c.lib
            ));
        }
    }
    let mut by_name: BTreeMap<&str, Vec<Seen<'_>>> = BTreeMap::new();
    for c in all {
        for e in &c.exports {
            if c.pub_mods.iter().any(|(m, _)| *m == e.name) && e.path == ["self"] {
                continue; // a kept namespace is a module, not an item
            }
            let id = identity(all, c, &e.path, &e.name, 0);
            by_name.entry(&e.name).or_default().push(Seen {
                krate: c,
                export: e,
                id,
            });
        }
    }
    for (name, list) in by_name {
        if SHARED_NAMES.iter().any(|(n, _)| *n == name) {
            continue;
        }
        let first = &list[0];
        for other in &list[1..] {
            if other.id != first.id {
                out.push(format!(
                    "`{name}` names two different items: crate {} ({}:{}, `{}::{}`) and crate {} \
                     ({}:{}, `{}::{}`): rename one",
                    first.krate.package,
                    first.krate.lib,
                    first.export.line,
                    first.id.0,
                    first.id.1,
                    other.krate.package,
                    other.krate.lib,
                    other.export.line,
                    other.id.0,
                    other.id.1,
                ));
            }
        }
    }
    out
}

#[test]
fn every_public_item_has_one_path_and_no_two_crates_share_a_name() {
    let all = crates();
    assert!(all.len() >= 15, "found only {} library crates", all.len());
    assert!(
        all.iter()
            .any(|c| c.package == "hrc" && c.exports.len() > 100),
        "the facade's root exports were not parsed"
    );
    for (p, n, _) in NAMESPACES {
        assert!(
            all.iter()
                .any(|c| c.package == *p && c.pub_mods.iter().any(|(m, _)| m == n)),
            "NAMESPACES names {p}::{n}, which is no longer a `pub mod`: remove it from the list"
        );
    }
    assert_eq!(
        NAMESPACES.len(),
        8,
        "docs/ARCHITECTURE.md (\"One path per public item\") says eight namespaces: update it"
    );
    let found = problems(&all);
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The checks catch what they are for, on two made-up crates.
#[test]
fn the_guard_names_the_crate_item_and_file_of_each_break() {
    let fake = |package: &str, lib: &str| {
        let (exports, pub_mods, globs) = parse_root(lib);
        Crate {
            ident: package.replace('-', "_"),
            lib: format!("crates/{package}/src/lib.rs"),
            package: package.into(),
            src: PathBuf::from("/nonexistent"),
            exports,
            pub_mods,
            globs,
        }
    };
    let a = fake(
        "hrc-a",
        "//! A.\npub mod model;\nmod x;\npub use x::{Loop, y::{Step as Tick}};\n\
         pub use model::*;\npub fn run() {}\nimpl Loop { pub fn run(&self) {} }\n",
    );
    let b = fake(
        "hrc-b",
        "mod z;\npub use z::Loop;\npub use hrc_a::Tick;\n/// Doc.\n#[inline]\npub const fn run() {}\n",
    );
    let names: Vec<&str> = a.exports.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["model", "Loop", "Tick", "run"]);
    let found = problems(&[a, b]).join("\n");
    for part in [
        "crate hrc-a: `pub mod model` (crates/hrc-a/src/lib.rs:2)",
        "crate hrc-a: glob re-export `pub use model::*` (crates/hrc-a/src/lib.rs:5)",
        "`Loop` names two different items: crate hrc-a (crates/hrc-a/src/lib.rs:4",
        "crate hrc-b (crates/hrc-b/src/lib.rs:2",
        "`run` names two different items",
    ] {
        assert!(found.contains(part), "missing `{part}` in:\n{found}");
    }
    assert!(
        !found.contains("`Tick`"),
        "a re-export is the same item:\n{found}"
    );
}
