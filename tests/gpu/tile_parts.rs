//! `--tile I/N` parts rendered by separate `restir render` processes on the GPU (lavapipe in
//! CI) and put together by `restir merge`: the single-process render bit for bit.

use std::path::{Path, PathBuf};

use crate::common::cli::{files_in, read_contents, restir, scratch};

/// `restir render` of the bundled stage at 64 x 48, 2 iterations, with AOVs, into `out`.
fn render_part(out: &Path, method: &str, extra: &[&str], env: Option<(&str, String)>) {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/many-lights.gltf");
    let mut cmd = restir();
    cmd.args([
        "render", scene, "--width", "64", "--height", "48", "--spp", "2",
    ])
    .args(["--aovs", "--method", method, "-o"])
    .arg(out)
    .args(extra)
    .env_remove("SLURM_ARRAY_TASK_ID")
    .env_remove("JOB_COMPLETION_INDEX");
    if let Some((name, value)) = env {
        cmd.env(name, value);
    }
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "render {method} {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The GPU side (lavapipe in CI): `--tile I/N` parts, rendered by separate processes and
/// merged, are the single-process render bit for bit, every channel and attribute: for nee
/// and ris, whose pixels are independent, and for the default restir, whose spatial reuse
/// reads neighbours in an apron around the part. `--tile env/N` reads the index from
/// SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX. A part of another seed is refused.
#[test]
fn rendered_tiles_merge_into_the_single_render() {
    let dir = scratch("rendered-tiles");
    for (method, counts) in [("nee", &[4, 7][..]), ("ris", &[4, 7]), ("restir", &[7])] {
        let single = dir.join(format!("{method}.exr"));
        render_part(&single, method, &[], None);
        let expected = read_contents(&single);
        for &n in counts {
            let parts: Vec<PathBuf> = (0..n)
                .map(|i| {
                    let part = dir.join(format!("{method}-{i}-of-{n}.exr"));
                    let (tile, env) = match i % 3 {
                        0 => (format!("{i}/{n}"), None),
                        1 => (
                            format!("env/{n}"),
                            Some(("SLURM_ARRAY_TASK_ID", i.to_string())),
                        ),
                        _ => (
                            format!("env/{n}"),
                            Some(("JOB_COMPLETION_INDEX", i.to_string())),
                        ),
                    };
                    render_part(&part, method, &["--tile", &tile], env);
                    let c = read_contents(&part);
                    assert_eq!(c.display, expected.display, "a part's display window");
                    assert_eq!(c.data.1.y(), (48 * (i + 1) / n - 48 * i / n) as usize);
                    part
                })
                .collect();
            let merged = dir.join(format!("{method}-merged-{n}.exr"));
            let o = restir()
                .arg("merge")
                .args(parts.iter().rev())
                .arg("-o")
                .arg(&merged)
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let got = read_contents(&merged);
            assert_eq!(got.channels.len(), 11, "RGBA and the 7 AOV channels");
            assert!(
                got == expected,
                "{method}: the merge of {n} tiles differs from the single render"
            );
        }
    }
    // A part of another seed does not merge.
    let other = dir.join("other-seed.exr");
    render_part(&other, "nee", &["--tile", "1/4", "--seed", "3"], None);
    let mut parts: Vec<PathBuf> = (0..4)
        .map(|i| dir.join(format!("nee-{i}-of-4.exr")))
        .collect();
    parts[1] = other;
    let before = files_in(&dir);
    let o = restir()
        .arg("merge")
        .args(&parts)
        .arg("-o")
        .arg(dir.join("bad.exr"))
        .output()
        .unwrap();
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(!o.status.success() && err.contains("seed"), "{err}");
    assert_eq!(files_in(&dir), before, "no output file");
    let _ = std::fs::remove_dir_all(&dir);
}
