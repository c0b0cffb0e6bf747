//! The `restir` binary as a user runs it: bad input gives a clear error and leaves no output
//! file; a render writes an EXR that reads back with the requested layers; the same seed gives
//! the same image; --stats-json reports the passes; --time-budget stops early.

use std::{
    path::{Path, PathBuf},
    process::Command,
};

use glam::Vec3;
use restir_scene::generate::{GltfBuilder, MaterialDesc};

fn restir() -> Command {
    Command::new(env!("CARGO_BIN_EXE_restir"))
}

/// A fresh, empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("restir-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs a render of `scene` into `dir/out.exr`, expecting failure; returns stderr.
fn failing_render(dir: &Path, scene: &Path) -> String {
    let out = restir()
        .args(["render", scene.to_str().unwrap(), "-o"])
        .arg(dir.join("out.exr"))
        .args(["--width", "8", "--height", "8", "--spp", "1", "--png"])
        .arg(dir.join("out.png"))
        .output()
        .unwrap();
    assert!(!out.status.success(), "a bad scene must fail");
    assert!(
        !dir.join("out.exr").exists() && !dir.join("out.png").exists(),
        "no output file on error"
    );
    String::from_utf8(out.stderr).unwrap()
}

fn small_scene() -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let white = b.material(&MaterialDesc::diffuse("white", Vec3::splat(0.5)));
    let light = b.material(&MaterialDesc::emitter(
        "light",
        Vec3::splat(5.0),
        Vec3::ZERO,
    ));
    b.quad(
        "floor",
        [
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(-1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, -1.0),
        ],
        white,
    );
    b.quad(
        "light",
        [
            Vec3::new(-0.2, 1.0, -0.2),
            Vec3::new(0.2, 1.0, -0.2),
            Vec3::new(0.2, 1.0, 0.2),
            Vec3::new(-0.2, 1.0, 0.2),
        ],
        light,
    );
    b
}

#[test]
fn malformed_file_is_a_clear_error() {
    let dir = scratch("malformed");
    let scene = dir.join("broken.gltf");
    std::fs::write(
        &scene,
        b"{ \"asset\": { \"version\": \"2.0\" }, \"meshes\": [ oops",
    )
    .unwrap();
    let err = failing_render(&dir, &scene);
    assert!(
        err.contains("broken.gltf") && err.to_lowercase().contains("json"),
        "{err}"
    );
    assert_eq!(files_in(&dir), ["broken.gltf"]);
}

#[test]
fn missing_file_is_a_clear_error() {
    let dir = scratch("missing");
    let err = failing_render(&dir, &dir.join("nowhere.glb"));
    assert!(err.contains("nowhere.glb") && err.contains("not"), "{err}");
}

#[test]
fn missing_buffer_is_a_clear_error() {
    let dir = scratch("buffer");
    let (json, _bin) = small_scene().to_gltf_with_bin("scene.bin");
    let scene = dir.join("scene.gltf");
    std::fs::write(&scene, json).unwrap(); // scene.bin is not written
    let err = failing_render(&dir, &scene);
    assert!(err.contains("scene.bin"), "{err}");
    assert_eq!(files_in(&dir), ["scene.gltf"]);
}

#[test]
fn bad_settings_are_clear_errors() {
    let dir = scratch("settings");
    for (args, needle) in [
        (vec!["--neighbors", "40"], "--neighbors"),
        (vec!["--spp", "0"], "--spp"),
        (vec!["--bias", "fancy"], "fancy"),
        (vec!["--method", "magic"], "magic"),
        (vec!["--shading", "smooth"], "expected inputs or selected"),
        (vec!["--time-budget=-1"], "--time-budget"),
    ] {
        let out = restir()
            .args(["render", "-o"])
            .arg(dir.join("out.exr"))
            .args(["--width", "8", "--height", "8"])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(
            !out.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
        assert!(!dir.join("out.exr").exists());
    }
}

/// (layer name, channel names, channel values) of every layer.
type ExrLayers = Vec<(Option<String>, Vec<String>, Vec<Vec<f32>>)>;

fn read_exr_layers(path: &Path) -> ExrLayers {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).unwrap();
    image
        .layer_data
        .iter()
        .map(|layer| {
            let name = layer.attributes.layer_name.as_ref().map(|n| n.to_string());
            let channels = layer
                .channel_data
                .list
                .iter()
                .map(|c| c.name.to_string())
                .collect();
            let values = layer
                .channel_data
                .list
                .iter()
                .map(|c| c.sample_data.values_as_f32().collect())
                .collect();
            (name, channels, values)
        })
        .collect()
}

fn render_default(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let status = restir()
        .args(["render", "-o"])
        .arg(&out)
        .args([
            "--width", "20", "--height", "20", "--spp", "4", "--method", "restir",
        ])
        .args(extra)
        .status()
        .unwrap();
    assert!(status.success());
    out
}

#[test]
fn render_writes_a_readable_exr_with_aovs_and_is_deterministic() {
    let dir2 = scratch("render2");
    let png = dir2.join("a.png");
    let a = render_default(
        &dir2,
        "a.exr",
        &["--seed", "3", "--aovs", "--png", png.to_str().unwrap()],
    );
    let b = render_default(&dir2, "b.exr", &["--seed", "3", "--aovs"]);
    let c = render_default(&dir2, "c.exr", &["--seed", "4", "--aovs"]);
    let la = read_exr_layers(&a);
    assert_eq!(la.len(), 1, "one part");
    let expected = [
        "A", "B", "G", "R", "albedo.B", "albedo.G", "albedo.R", "depth.Z", "normal.X", "normal.Y",
        "normal.Z",
    ];
    assert_eq!(la[0].1, expected);
    assert_eq!(la[0].2[0].len(), 20 * 20);
    assert!(la[0].2[0].iter().all(|&a| a == 1.0), "alpha is 1");
    let depth = &la[0].2[7];
    // The classic camera's frustum is a little wider than the box's open front: the border
    // pixels see past it in some iterations (a miss counts as depth 0 in the mean), the rest
    // see the inside (0.8 to 2 m away).
    let inside = depth.iter().filter(|&&d| d > 0.5 && d < 2.5).count();
    assert!(depth.iter().all(|&d| (0.0..2.5).contains(&d)), "{depth:?}");
    assert!(inside > 20 * 20 * 3 / 4, "{inside} pixels see the box");
    let normal_len = (0..20 * 20)
        .map(|i| (la[0].2[8][i].powi(2) + la[0].2[9][i].powi(2) + la[0].2[10][i].powi(2)).sqrt());
    let normal_len: Vec<f32> = normal_len.collect();
    assert!(
        normal_len.iter().all(|&l| l < 1.001),
        "normals are means of unit vectors"
    );
    // At 20 x 20 many pixels straddle two walls: their mean normal is shorter.
    assert!(
        normal_len.iter().filter(|&&l| l > 0.99).count() > 20 * 20 / 2,
        "{normal_len:?}"
    );
    assert_eq!(
        la,
        read_exr_layers(&b),
        "the same seed gives the same image"
    );
    assert_ne!(
        la[0].2,
        read_exr_layers(&c)[0].2,
        "another seed gives another image"
    );
    let png = image::open(&png).unwrap();
    assert_eq!((png.width(), png.height()), (20, 20));
    assert!(
        !files_in(&dir2).iter().any(|f| f.contains(".tmp")),
        "no temporary files left"
    );
}

#[test]
fn stats_json_reports_every_pass_and_the_settings() {
    let dir = scratch("stats");
    let stats = dir.join("stats.json");
    render_default(&dir, "s.exr", &["--stats-json", stats.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    assert_eq!(v["iterations"], 4);
    for pass in [
        "primary_rays",
        "initial_ris",
        "visibility",
        "iteration_reuse",
        "spatial_reuse",
        "shade",
        "accumulate",
    ] {
        assert!(
            v["gpu_ms_per_pass"][pass].as_f64().unwrap() > 0.0,
            "{pass}: {}",
            v["gpu_ms_per_pass"]
        );
    }
    assert_eq!(v["settings"]["bias"], "mis");
    assert_eq!(v["settings"]["method"], "restir");
    assert_eq!(v["settings"]["shading"], "inputs");
    assert!(v["adapter"].as_str().unwrap().len() > 3);
    for key in ["load", "bvh_build", "render", "write"] {
        assert!(v["seconds"][key].as_f64().is_some(), "{key}");
    }
}

#[test]
fn time_budget_stops_before_spp() {
    let dir = scratch("budget");
    let stats = dir.join("stats.json");
    let status = restir()
        .args(["render", "-o"])
        .arg(dir.join("t.exr"))
        .args([
            "--width",
            "64",
            "--height",
            "64",
            "--spp",
            "100000",
            "--time-budget",
            "0.5",
            "--stats-json",
        ])
        .arg(&stats)
        .status()
        .unwrap();
    assert!(status.success());
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    let n = v["iterations"].as_u64().unwrap();
    assert!((1..100_000).contains(&n), "{n} iterations");
    assert!(v["seconds"]["render"].as_f64().unwrap() < 5.0);
}

#[test]
fn experiments_print_the_documents_tables_and_json() {
    let out = restir()
        .args(["experiments", "--runs", "2000", "--seed", "5"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "Experiment 1",
        "Experiment 2",
        "Experiment 3",
        "ground truth",
        "Monte Carlo",
        "RIS(reuse, mis)",
        "40.592",
    ] {
        assert!(text.contains(needle), "{needle} missing from:\n{text}");
    }
    let out = restir()
        .args(["experiments", "--runs", "2000", "--seed", "5", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let experiments = v["experiments"].as_array().unwrap();
    assert_eq!(experiments.len(), 3);
    let truth = experiments[0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["method"] == "ground truth")
        .unwrap()["value"]
        .as_f64()
        .unwrap();
    assert!((truth - (41.0 - 20f64.cos())).abs() < 1e-6, "{truth}");
    let bad = restir()
        .args(["experiments", "--runs", "1"])
        .output()
        .unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("--runs"));
}
