//! High-spp estimates of restir's own, committed under `tests/data/references/` beside the
//! Mitsuba references ([`crate::references`]) instead of rendered in every test run: the
//! `nee` references of the unbiasedness tests (tests/stats/unbiased.rs, unbiased_paths.rs,
//! temporal.rs), each 8192-16384 spp of a 32 x 32 image, about 15-30 s of lavapipe apiece.
//!
//! An estimate is the expectation of its scene and camera (any unbiased estimator converges
//! to it), so it stays right while the renderer changes; what makes it stale is its scene or
//! its recipe. A test names its estimate, the repository file of its scene and a *recipe*:
//! the text that says everything else that decides the image (size, spp, seed, depth, camera,
//! any edit of the scene in code). The key is a hash of the scene file's bytes and the recipe;
//! `manifest.json` records both, so that a changed scene or recipe fails the test with the
//! reason and the command that makes the estimate again (`scripts/regenerate-references.sh`,
//! which runs the tests with [`REGENERATE_VAR`] set: then a missing estimate is rendered and
//! recorded). **Change the recipe whenever you change what the estimate renders.**
//!
//! Files: `<key>.exr` (the per-pixel mean) and `<key>.stderr.exr` (its standard error), RGB
//! in float32.

use std::path::Path;

use anyhow::{Context, Result};

use crate::compare::metrics::read_rgba_exr;
use crate::estimate::Estimate;
use crate::files::{file_sha256, sha256_hex, write_rgba_exr};
use crate::references::{Entry, Manifest, REGENERATE_COMMAND, REGENERATE_VAR};

/// What the manifest entry of estimate `name` of the repository file `scene` (relative to
/// `root`) with `recipe` says now.
pub fn entry_now(root: &Path, name: &str, scene: &str, recipe: &str) -> Result<Entry> {
    let scene_sha256 = file_sha256(&root.join(scene))?;
    let hash = sha256_hex(
        format!("restir-lab estimate 1\nscene {scene_sha256}\nrecipe {recipe}\n").as_bytes(),
    );
    let slug: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    Ok(Entry {
        scene: format!("file {scene}"),
        scene_sha256,
        script_sha256: None,
        args: vec![recipe.to_string()],
        key: format!("estimate-{slug}-{}", &hash[..16]),
    })
}

/// The committed estimate `name` (of `scene`, a file of the repository at `root`, made as
/// `recipe` says) from `dir`; under [`REGENERATE_VAR`]=1 a missing or stale one is made by
/// `render` and recorded. Otherwise a missing or stale one is an error that says what changed
/// and gives the command.
pub fn committed(
    root: &Path,
    dir: &Path,
    name: &str,
    scene: &str,
    recipe: &str,
    render: impl FnOnce() -> Estimate,
) -> Result<Estimate> {
    let now = entry_now(root, name, scene, recipe)?;
    let mean_path = dir.join(format!("{}.exr", now.key));
    let se_path = dir.join(format!("{}.stderr.exr", now.key));
    let manifest = Manifest::read(dir).unwrap_or_default();
    if mean_path.exists() && manifest.references.get(name) == Some(&now) {
        return read(&mean_path, &se_path).with_context(|| {
            format!("the committed estimate {name} is damaged: `{REGENERATE_COMMAND}`")
        });
    }
    if std::env::var_os(REGENERATE_VAR).is_some_and(|v| v == "1") {
        let e = render();
        let rgba = |v: &[[f64; 3]]| -> Vec<[f32; 4]> {
            v.iter()
                .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32, 1.0])
                .collect()
        };
        write_rgba_exr(&mean_path, e.width, e.height, &rgba(&e.mean))?;
        write_rgba_exr(&se_path, e.width, e.height, &rgba(&e.se))?;
        crate::references::record(dir, name, now)?;
        return read(&mean_path, &se_path);
    }
    let mut why = manifest.stale_reasons(name, &now);
    if why.is_empty() {
        why.push(format!("its files ({}.*) are missing", now.key));
    }
    anyhow::bail!(
        "the committed estimate {name} in {} is stale: {}; render it again with \
         `{REGENERATE_COMMAND}` and commit tests/data/references",
        dir.display(),
        why.join("; ")
    )
}

fn read(mean_path: &Path, se_path: &Path) -> Result<Estimate> {
    let (width, height, mean) = read_rgba_exr(mean_path)?;
    let (w, h, se) = read_rgba_exr(se_path)?;
    anyhow::ensure!(
        (w, h) == (width, height),
        "{} and {} differ in size",
        mean_path.display(),
        se_path.display()
    );
    let rgb = |v: Vec<[f32; 4]>| -> Vec<[f64; 3]> {
        v.iter()
            .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
            .collect()
    };
    Ok(Estimate {
        width,
        height,
        mean: rgb(mean),
        se: rgb(se),
        runs: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture() -> std::path::PathBuf {
        let root = std::env::temp_dir().join(format!(
            "restir-estimates-{}-{}",
            std::process::id(),
            N.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
        ));
        std::fs::create_dir_all(root.join("refs")).unwrap();
        std::fs::write(root.join("scene.gltf"), "{}").unwrap();
        root
    }

    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

    fn estimate(v: f64) -> Estimate {
        Estimate {
            width: 2,
            height: 1,
            mean: vec![[v, 2.0 * v, 3.0 * v]; 2],
            se: vec![[0.1 * v; 3]; 2],
            runs: Vec::new(),
        }
    }

    #[test]
    fn a_recorded_estimate_is_read_back_and_a_planted_stale_one_fails() {
        let root = fixture();
        let dir = root.join("refs");
        let get =
            |recipe: &str| committed(&root, &dir, "a/b", "scene.gltf", recipe, || estimate(0.5));
        // Missing, without the variable: an error naming the command.
        let e = format!("{:#}", get("nee 2 x 1").unwrap_err());
        assert!(
            e.contains("no reference named a/b") && e.contains(REGENERATE_COMMAND),
            "{e}"
        );
        // Recorded (as the regeneration would), then read back exactly.
        let now = entry_now(&root, "a/b", "scene.gltf", "nee 2 x 1").unwrap();
        let rgba: Vec<[f32; 4]> = vec![[0.5, 1.0, 1.5, 1.0]; 2];
        write_rgba_exr(&dir.join(format!("{}.exr", now.key)), 2, 1, &rgba).unwrap();
        write_rgba_exr(&dir.join(format!("{}.stderr.exr", now.key)), 2, 1, &rgba).unwrap();
        crate::references::record(&dir, "a/b", now).unwrap();
        let got = get("nee 2 x 1").unwrap();
        assert_eq!(
            (got.width, got.height, got.mean[1], got.se[0][2]),
            (2, 1, [0.5, 1.0, 1.5], 1.5)
        );
        // A planted change of the recipe, and of the scene: stale, saying which.
        let e = format!("{:#}", get("nee 2 x 1, 64 spp").unwrap_err());
        assert!(e.contains("the settings changed"), "{e}");
        std::fs::write(root.join("scene.gltf"), "{ }").unwrap();
        let e = format!("{:#}", get("nee 2 x 1").unwrap_err());
        assert!(e.contains("scene changed"), "{e}");
        std::fs::remove_dir_all(root).unwrap();
    }
}
