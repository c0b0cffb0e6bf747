//! The shape of the source tree, checked on every run: no source file over 700 lines, no
//! import cycle between the modules of a crate, and nothing that points outside the
//! repository (it must stand alone for whoever clones it).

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

/// Top-level module of a file below a crate's src/: `foo.rs`, `foo/mod.rs`, `foo/bar.rs` are
/// all `foo`; lib.rs and main.rs are the crate root.
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// Edges A -> B where a file of module A names `crate::B`.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut sources = Vec::new();
    files(src, &[".rs"], &mut sources);
    let modules: BTreeSet<String> = sources.iter().map(|f| module_of(src, f)).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &sources {
        let from = module_of(src, file);
        if from == "lib" || from == "main" {
            continue;
        }
        // Code only: a doc link `[crate::x]` is no dependency.
        let text: String = fs::read_to_string(file)
            .unwrap()
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .map(|l| format!("{l}\n"))
            .collect();
        // `crate::x`, and `crate::{x, y::z}` groups.
        let mut named = BTreeSet::new();
        for (i, _) in text.match_indices("crate::") {
            let rest = &text[i + "crate::".len()..];
            if let Some(group) = rest.strip_prefix('{') {
                let end = group.find("};").or_else(|| group.find('}')).unwrap_or(0);
                for item in group[..end].split(',') {
                    named.insert(item.trim().split("::").next().unwrap_or("").to_string());
                }
            } else {
                let end = rest
                    .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                named.insert(rest[..end].to_string());
            }
        }
        for to in named {
            if to != from && modules.contains(&to) && to != "lib" && to != "main" {
                graph.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    graph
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

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let mut edges = 0;
    for src in source_roots() {
        let graph = module_graph(&src);
        edges += graph.values().map(|v| v.len()).sum::<usize>();
        if let Some(cycle) = find_cycle(&graph) {
            panic!("{}: import cycle {}", src.display(), cycle.join(" -> "));
        }
    }
    assert!(
        edges > 20,
        "only {edges} module dependencies found: the scan is broken"
    );
    // Planted: the check sees a cycle where there is one.
    let mut planted = BTreeMap::new();
    planted.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    planted.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert!(find_cycle(&planted).is_some());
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
