//! docs/DESIGN.md's code map ("## 9. Code map") names every crate (`crates/NAME`), every Rust
//! module file under `src/` and `crates/*/src/`, and every WGSL file of `shaders/passes/` and
//! `shaders/lib/`, and nothing that does not exist. The map's convention: a table row whose
//! first cell is the path relative to the repository root in backticks,
//! `` | `crates/restir-gpu/src/renderer.rs` | the frame loop | ``; only the rows of that
//! section are read. A failure names each file to add to the map (or each row to remove).

use std::path::{Path, PathBuf};

const DESIGN: &str = include_str!("../../docs/DESIGN.md");
const HEADING: &str = "## 9. Code map";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The paths (relative to `root`, with `/`) of the files under `dir` ending in `ext`;
/// recursively when `deep`.
fn files_in(root: &Path, dir: &str, ext: &str, deep: bool, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let rel = format!("{dir}/{name}");
        let kind = entry.file_type().expect("file type");
        if kind.is_dir() && deep {
            files_in(root, &rel, ext, deep, out);
        } else if kind.is_file() && name.ends_with(ext) {
            out.push(rel);
        }
    }
}

/// What the map must name, from the tree under `root`.
fn mapped_files(root: &Path) -> Vec<String> {
    let mut out = Vec::new();
    files_in(root, "src", ".rs", true, &mut out);
    let crates = std::fs::read_dir(root.join("crates")).expect("crates/");
    for entry in crates.flatten() {
        if entry.path().join("Cargo.toml").is_file() {
            let krate = format!("crates/{}", entry.file_name().to_string_lossy());
            files_in(root, &format!("{krate}/src"), ".rs", true, &mut out);
            out.push(krate);
        }
    }
    files_in(root, "shaders/passes", ".wgsl", false, &mut out);
    files_in(root, "shaders/lib", ".wgsl", false, &mut out);
    out.sort();
    out
}

/// The paths of the map's rows: the backticked first cell of each table row of the section
/// after `HEADING`, up to the next `## ` heading.
fn map_rows(design: &str) -> Result<Vec<String>, String> {
    let mut lines = design.lines().skip_while(|l| l.trim_end() != HEADING);
    lines
        .next()
        .ok_or(format!("docs/DESIGN.md has no `{HEADING}`"))?;
    let rows = lines
        .take_while(|l| !l.starts_with("## "))
        .filter_map(|l| l.strip_prefix('|'))
        .filter_map(|l| l.split('|').next())
        .filter_map(|cell| {
            let cell = cell.trim();
            cell.strip_prefix('`')?.strip_suffix('`').map(String::from)
        })
        .collect();
    Ok(rows)
}

/// Every file of `tree` the map lacks, and every row of the map that `exists` denies.
fn check_map(map: &str, tree: &[String], exists: impl Fn(&str) -> bool) -> Vec<String> {
    let rows = match map_rows(map) {
        Ok(rows) => rows,
        Err(e) => return vec![e],
    };
    let mut errors: Vec<String> = tree
        .iter()
        .filter(|f| !rows.contains(f))
        .map(|f| {
            format!("`{f}` is not in docs/DESIGN.md's code map: add the row | `{f}` | what it is |")
        })
        .collect();
    errors.extend(
        rows.iter()
            .filter(|r| !exists(r))
            .map(|r| format!("the code map's `{r}` does not exist: remove or rename its row")),
    );
    errors
}

#[test]
fn the_code_map_names_every_crate_module_and_shader() {
    let root = root();
    let tree = mapped_files(&root);
    // A scan that found almost nothing would check nothing.
    assert!(tree.len() >= 100, "only {} files found", tree.len());
    assert!(tree
        .iter()
        .any(|f| f == "crates/restir-gpu/src/renderer.rs"));
    assert!(tree.iter().any(|f| f == "shaders/passes/shade.wgsl"));
    let errors = check_map(DESIGN, &tree, |p| root.join(p).exists());
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

#[test]
fn a_file_missing_from_the_map_and_a_stale_row_are_named() {
    let map = format!(
        "# design\n\n{HEADING}\n\n| path | what |\n|---|---|\n\
         | `src/main.rs` | the binary |\n| `src/gone.rs` | removed since |\n\n\
         ## 10. After\n\n| `shaders/lib/planted.wgsl` | outside the section: not read |\n"
    );
    let tree = ["src/main.rs", "shaders/lib/planted.wgsl"].map(String::from);
    let exists = |p: &str| tree.iter().any(|f| f == p);
    let errors = check_map(&map, &tree, exists);
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(
        errors[0].contains("`shaders/lib/planted.wgsl` is not in"),
        "{errors:?}"
    );
    assert!(
        errors[1].contains("`src/gone.rs` does not exist"),
        "{errors:?}"
    );
    // The complete map of the same tree passes.
    let complete = map.replace(
        "| `src/gone.rs` | removed since |",
        "| `shaders/lib/planted.wgsl` | |",
    );
    assert!(check_map(&complete, &tree, exists).is_empty());
    // No section at all is one error, not a pass.
    let errors = check_map("# design\n", &tree, exists);
    assert!(errors[0].contains("no `## 9. Code map`"), "{errors:?}");
}
