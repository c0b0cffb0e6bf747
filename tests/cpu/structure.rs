//! The shape of the source tree, checked on every run: no source file over 700 lines, no
//! import cycle between the modules of a crate (top-level ones, or sibling modules inside a
//! directory, whether named by `crate::`, `super::` or `self::` paths), and nothing that
//! points outside the repository (it must stand alone for whoever clones it).

use std::{
    collections::{BTreeMap, BTreeSet},
    fs,
    path::{Path, PathBuf},
};

const MAX_LINES: usize = 700;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every file below `dir` whose name ends with one of `exts`, skipping target/ and .git/.
fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().to_string();
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') {
                files(&path, exts, out);
            }
        } else if exts.iter().any(|e| name.ends_with(e)) {
            out.push(path);
        }
    }
}

/// The source roots: the CLI package's src/ and each crate's src/.
fn source_roots() -> Vec<PathBuf> {
    let mut roots = vec![root().join("src")];
    for entry in fs::read_dir(root().join("crates")).unwrap().flatten() {
        roots.push(entry.path().join("src"));
    }
    roots
}

#[test]
fn no_source_file_is_over_700_lines() {
    let mut all = Vec::new();
    files(&root(), &[".rs", ".wgsl"], &mut all);
    let long: Vec<String> = all
        .iter()
        .filter_map(|p| {
            let n = fs::read_to_string(p).ok()?.lines().count();
            (n > MAX_LINES).then(|| format!("{} ({n} lines)", p.display()))
        })
        .collect();
    assert!(all.len() > 50, "only {} files found", all.len());
    assert!(long.is_empty(), "files over {MAX_LINES} lines: {long:?}");
}

/// A module's path below its crate root: empty for lib.rs and main.rs, `["load", "usage"]`
/// for load/usage.rs, `["load"]` for load/mod.rs (or load.rs), and an inline module's name
/// appended to its file's.
type ModPath = Vec<String>;

/// The module a file at `rel` (relative to its crate's src/) holds.
fn file_module(rel: &Path) -> ModPath {
    let mut parts: ModPath = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let name = parts.pop().unwrap_or_default();
    let stem = name.trim_end_matches(".rs");
    let root = parts.is_empty() && (stem == "lib" || stem == "main");
    if stem != "mod" && !root {
        parts.push(stem.to_string());
    }
    parts
}

/// A token of Rust code: an identifier (or keyword, or number), `::`, or any other
/// character that is not white space.
#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Path,
    Punct(char),
}

/// The tokens of `text`, without its comments (doc comments included: a doc link is no
/// dependency), string literals and character literals (a `{` in a format string would
/// otherwise open a block, and `"crate::x"` is no path).
fn tokens(text: &str) -> Vec<Tok> {
    let c: Vec<char> = text.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            // Block comments nest.
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if ch == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else if ch == '\'' {
            // A character literal ('x', '\n', '\''), else a lifetime's or label's quote.
            if at(i + 1) == '\\' {
                i += 3;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if at(i + 2) == '\'' {
                i += 3;
            } else {
                i += 1;
            }
        } else if ident(ch) {
            let start = i;
            while i < c.len() && ident(c[i]) {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            // A raw string: r"..", r#".."#, br#".."#.
            let mut hashes = 0;
            while (word == "r" || word == "br") && at(i + hashes) == '#' {
                hashes += 1;
            }
            if (word == "r" || word == "br") && at(i + hashes) == '"' {
                let close: Vec<char> = std::iter::once('"')
                    .chain(std::iter::repeat_n('#', hashes))
                    .collect();
                i += hashes + 1;
                while i < c.len() && !c[i..].starts_with(&close) {
                    i += 1;
                }
                i += close.len();
            } else {
                out.push(Tok::Ident(word));
            }
        } else if ch == ':' && at(i + 1) == ':' {
            out.push(Tok::Path);
            i += 2;
        } else {
            if !ch.is_whitespace() {
                out.push(Tok::Punct(ch));
            }
            i += 1;
        }
    }
    out
}

/// Parses the path or use tree at `t[i..]` below `prefix` (`a::b`, `a::{b, c::{self, d}}`,
/// `a::*`, `a as b`) into `out`, one full path per leaf; returns the index after it.
fn use_tree(t: &[Tok], mut i: usize, mut prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    loop {
        match t.get(i) {
            Some(Tok::Ident(s)) => {
                prefix.push(s.clone());
                i += 1;
            }
            Some(Tok::Punct('{')) => {
                i += 1;
                while i < t.len() && t[i] != Tok::Punct('}') {
                    let next = use_tree(t, i, prefix.clone(), out);
                    i = if next == i { i + 1 } else { next };
                    if t.get(i) == Some(&Tok::Punct(',')) {
                        i += 1;
                    }
                }
                return i + 1;
            }
            _ => break,
        }
        if t.get(i) == Some(&Tok::Path) {
            i += 1;
        } else {
            break;
        }
    }
    if t.get(i) == Some(&Tok::Ident("as".into())) {
        i += 2;
    }
    if !prefix.is_empty() {
        out.push(prefix);
    }
    i
}

/// What a file's code names: each path that starts with `crate::`, `super::` or `self::`
/// (in a `use`, or anywhere in the code), resolved to a path from the crate root, with the
/// module it is named in (the file's, or an inline module's inside it). Also the inline
/// modules (`mod tests { .. }`) the file declares.
fn named_paths(module: &ModPath, text: &str) -> (Vec<(ModPath, Vec<String>)>, Vec<ModPath>) {
    let t = tokens(text);
    let mut named = Vec::new();
    let mut inline = Vec::new();
    // The inline modules open at this point, each with the brace depth it opened at.
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut depth = 0;
    let mut i = 0;
    while i < t.len() {
        let here = |open: &[(String, usize)]| {
            let mut m = module.clone();
            m.extend(open.iter().map(|(name, _)| name.clone()));
            m
        };
        match &t[i] {
            Tok::Punct('{') => {
                depth += 1;
            }
            Tok::Punct('}') => {
                depth -= 1;
                if open.last().is_some_and(|(_, d)| *d == depth) {
                    open.pop();
                }
            }
            Tok::Ident(m) if m == "mod" => {
                if let (Some(Tok::Ident(name)), Some(Tok::Punct('{'))) =
                    (t.get(i + 1), t.get(i + 2))
                {
                    open.push((name.clone(), depth));
                    inline.push(here(&open));
                    depth += 1;
                    i += 3;
                    continue;
                }
            }
            Tok::Ident(k)
                if (k == "crate" || k == "super" || k == "self")
                    && t.get(i + 1) == Some(&Tok::Path)
                    && (i == 0 || t[i - 1] != Tok::Path) =>
            {
                let mut paths = Vec::new();
                let next = use_tree(&t, i, Vec::new(), &mut paths);
                let from = here(&open);
                for path in paths {
                    let mut resolved = Vec::new();
                    let mut rest = path.iter().peekable();
                    match rest.peek().map(|s| s.as_str()) {
                        Some("crate") => {
                            rest.next();
                        }
                        Some("self") => {
                            rest.next();
                            resolved = from.clone();
                        }
                        _ => {
                            resolved = from.clone();
                            while rest.peek().is_some_and(|s| *s == "super") {
                                rest.next();
                                resolved.pop();
                            }
                        }
                    }
                    // `a::{self, b}` names `a` itself.
                    resolved.extend(rest.filter(|s| *s != "self").cloned());
                    named.push((from.clone(), resolved));
                }
                i = next;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    (named, inline)
}

/// The import graph of a crate whose src/ holds `files` (each path relative to src/, with
/// its text). A node is a module by its full path (`load::usage`); an edge A -> B says that
/// code in module A (or a module inside it) names something in its sibling B (or inside B),
/// where siblings are modules of one parent (top-level modules are the crate root's). A
/// module naming its own ancestor (`super::Loader`) or descendant is no edge: a parent
/// declares its children, and its re-exports and shared items are theirs to use.
fn module_graph_of(files: &[(PathBuf, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let mut modules: BTreeSet<ModPath> = BTreeSet::new();
    let mut named = Vec::new();
    for (rel, text) in files {
        let module = file_module(rel);
        let (paths, inline) = named_paths(&module, text);
        modules.insert(module);
        modules.extend(inline);
        named.extend(paths);
    }
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (from, path) in named {
        // The module the path names: its longest prefix that is a module.
        let Some(to) = (0..=path.len())
            .rev()
            .map(|n| path[..n].to_vec())
            .find(|p| modules.contains(p))
        else {
            continue;
        };
        let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
        if common < from.len() && common < to.len() {
            graph
                .entry(from[..=common].join("::"))
                .or_default()
                .insert(to[..=common].join("::"));
        }
    }
    graph
}

/// The import graph of the crate whose sources are below `src`.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut sources = Vec::new();
    files(src, &[".rs"], &mut sources);
    let files: Vec<(PathBuf, String)> = sources
        .iter()
        .map(|f| {
            let rel = f.strip_prefix(src).unwrap().to_path_buf();
            (rel, fs::read_to_string(f).unwrap())
        })
        .collect();
    module_graph_of(&files)
}

/// A cycle in `graph`, if there is one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == node) {
            let mut cycle = path[i..].to_vec();
            cycle.push(node.to_string());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for node in graph.keys() {
        if let Some(c) = visit(node, graph, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

/// Every set of two or more modules of `graph` that all reach each other (its strongly
/// connected components): each holds a cycle, and naming them all at once shows every cycle
/// to break, not only the first found.
fn tangles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.to_string()];
        while let Some(n) = todo.pop() {
            for next in graph.get(&n).into_iter().flatten() {
                if seen.insert(next.clone()) {
                    todo.push(next.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> =
        graph.keys().map(|n| (n, reach(n))).collect();
    let mut out: Vec<Vec<String>> = Vec::new();
    for (n, r) in &reached {
        let tangle: Vec<String> = r
            .iter()
            .filter(|m| reached.get(m).is_some_and(|back| back.contains(*n)))
            .cloned()
            .collect();
        if tangle.len() > 1 && !out.contains(&tangle) {
            out.push(tangle);
        }
    }
    out
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let mut edges = 0;
    let mut nested = 0;
    let mut cycles = Vec::new();
    for src in source_roots() {
        let graph = module_graph(&src);
        edges += graph.values().map(|v| v.len()).sum::<usize>();
        nested += graph.keys().filter(|m| m.contains("::")).count();
        for cycle in tangles(&graph) {
            cycles.push(format!("{}: {}", src.display(), cycle.join(" <-> ")));
        }
    }
    assert!(
        edges > 20 && nested > 5,
        "only {edges} module dependencies found ({nested} between nested modules): the scan is broken"
    );
    assert!(cycles.is_empty(), "import cycles: {cycles:#?}");
}

/// The planted crate of the graph tests: `files` as (path below src/, text).
fn planted(files: &[(&str, &str)]) -> BTreeMap<String, BTreeSet<String>> {
    let files: Vec<(PathBuf, String)> = files
        .iter()
        .map(|(p, t)| (PathBuf::from(p), t.to_string()))
        .collect();
    module_graph_of(&files)
}

#[test]
fn a_planted_super_cycle_between_sibling_modules_is_found() {
    // load/a.rs and load/b.rs name each other through `super::` only: one in a use group,
    // one in a path in code.
    let graph = planted(&[
        ("lib.rs", "pub mod load;\nuse crate::load::Loader;\n"),
        (
            "load/mod.rs",
            "mod a;\nmod b;\npub struct Loader;\nuse a::f;\n",
        ),
        (
            "load/a.rs",
            "use super::{b::{self, Thing}, Loader};\npub fn f() {}\n",
        ),
        (
            "load/b.rs",
            "pub struct Thing;\nfn g() -> u32 { super::a::f(); 1 }\n",
        ),
    ]);
    let edge = |a: &str, b: &str| graph.get(a).is_some_and(|to| to.contains(b));
    assert!(
        edge("load::a", "load::b") && edge("load::b", "load::a"),
        "{graph:?}"
    );
    let cycle = find_cycle(&graph).expect("the planted cycle");
    assert!(cycle.contains(&"load::a".to_string()), "{cycle:?}");
    assert_eq!(tangles(&graph), [["load::a", "load::b"]]);
    // A parent naming its child (`use a::f`), a child its parent (`super::Loader`) and the
    // root its modules are no edges.
    assert_eq!(graph.len(), 2, "{graph:?}");
}

#[test]
fn the_graph_resolves_self_nested_files_and_inline_modules_and_skips_comments_and_strings() {
    let graph = planted(&[
        ("lib.rs", "pub mod gen;\npub mod scene;\n"),
        (
            "gen.rs",
            "pub mod city;\npub mod density;\npub mod shared;\n",
        ),
        (
            // `self::` is the file's own module; `super::super` climbs two levels.
            "gen/city.rs",
            "mod inner { use super::super::shared::X; }\nuse self::inner as _;\n",
        ),
        (
            // A test module's `super::*` is its file's module, not the parent's; comments,
            // doc links and strings are no dependency.
            "gen/density.rs",
            "/// [crate::scene::Scene]\n// use super::city::Y;\n/* super::city::Z */\n\
             const S: &str = \"super::city::W {\";\nconst R: &str = r#\"crate::scene\"#;\n\
             const C: char = '{';\nfn f<'a>(x: &'a str) {}\n\
             #[cfg(test)]\nmod tests { use super::*; use crate::gen::shared; }\n",
        ),
        (
            "gen/shared.rs",
            "use crate::{scene::{self}, gen::city as _};\n",
        ),
        ("scene.rs", "pub struct Scene;\n"),
    ]);
    let expected: BTreeMap<String, BTreeSet<String>> = [
        ("gen::city", vec!["gen::shared"]),
        ("gen::density", vec!["gen::shared"]),
        ("gen", vec!["scene"]),
        ("gen::shared", vec!["gen::city"]),
    ]
    .into_iter()
    .map(|(a, b)| (a.to_string(), b.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(graph, expected);
    // gen::city <-> gen::shared.
    assert!(find_cycle(&graph).is_some());
    // Without shared's use of city: no cycle.
    let acyclic = planted(&[
        ("lib.rs", "pub mod gen;\n"),
        ("gen/mod.rs", "pub mod city;\npub mod shared;\n"),
        ("gen/city.rs", "use super::shared::X;\n"),
        ("gen/shared.rs", "pub struct X;\n"),
    ]);
    assert_eq!(acyclic.len(), 1);
    assert!(find_cycle(&acyclic).is_none());
}

/// What a reference to the (unshipped) background folder beside the repository looks like;
/// built at run time so that this file does not itself contain one.
fn outside_needles() -> Vec<String> {
    let folder = ["sha", "red"].concat();
    vec![format!("{folder}/"), format!("../{folder}")]
}

#[test]
fn nothing_refers_outside_the_repository() {
    let mut all = Vec::new();
    files(
        &root(),
        &[".rs", ".wgsl", ".md", ".sh", ".toml", ".sbatch"],
        &mut all,
    );
    let outside: Vec<String> = all
        .iter()
        .filter_map(|p| {
            let text = fs::read_to_string(p).ok()?;
            let hit = text
                .lines()
                .position(|l| outside_needles().iter().any(|n| l.contains(n.as_str())))?;
            Some(format!("{}:{}", p.display(), hit + 1))
        })
        .collect();
    assert!(
        outside.is_empty(),
        "references outside the repository: {outside:?}"
    );
}
