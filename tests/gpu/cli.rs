//! The `restir` binary as a user runs it: bad input gives a clear error and leaves no output
//! file; a render writes an EXR that reads back with the requested layers; the same seed gives
//! the same image; --stats-json reports the passes and every setting; --time-budget stops
//! early, also over tiles; compare prints its table and writes its JSON.

use std::path::{Path, PathBuf};

use crate::common::cli::{files_in, read_json, restir, scratch};
use glam::Vec3;
use restir_gpu::{schedule::schedule, BiasMode, Method, RenderSettings, RestirSettings, Shading};
use restir_scene::generate::{GltfBuilder, MaterialDesc};
use serde_json::Value;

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
        // Checked whatever the method, although nee does not use it.
        (vec!["--method", "nee", "--neighbors", "40"], "--neighbors"),
        (vec!["--spp", "0"], "--spp"),
        (vec!["--bias", "fancy"], "fancy"),
        (vec!["--method", "magic"], "magic"),
        (vec!["--shading", "smooth"], "expected inputs or selected"),
        (vec!["--time-budget=-1"], "--time-budget"),
        (vec!["--bvh", "bvh4"], "expected bvh2, cwbvh or hw"),
        (vec!["--max-depth", "0"], "--max-depth"),
        (vec!["--max-depth", "65"], "--max-depth"),
        (vec!["--rr-start", "1"], "--rr-start"),
        (
            vec!["--env", "no/such/sky.hdr"],
            "environment map no/such/sky.hdr not found",
        ),
        (vec!["--env", "README.md"], "must be .hdr or .exr"),
        (vec!["--env-color", "1,2"], "give R,G,B"),
        (vec!["--env-color", "1,-2,0"], "not negative"),
        (
            vec!["--env-color", "1,1,1", "--env-scale=-1"],
            "scale -1 is invalid",
        ),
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

/// Renders 4 iterations of the bundled box at 20 x 20 with `args` into `dir/name`.
fn render_small(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let status = restir()
        .args(["render", "-o"])
        .arg(&out)
        .args(["--width", "20", "--height", "20", "--spp", "4"])
        .args(args)
        .status()
        .unwrap();
    assert!(status.success(), "{args:?}");
    out
}

/// [`render_small`] with restir.
fn render_default(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    render_small(dir, name, &[&["--method", "restir"], extra].concat())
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

/// The passes a render of `settings` records, by the schedule.
fn scheduled_passes(settings: &RenderSettings) -> Vec<&'static str> {
    let mut names: Vec<&str> = (0..settings.spp)
        .flat_map(|i| schedule(settings, i))
        .filter_map(|step| step.pass().map(|p| p.name))
        .collect();
    names.sort();
    names.dedup();
    names
}

#[test]
fn stats_json_reports_every_pass_and_the_settings() {
    let dir = scratch("stats");
    let stats = dir.join("stats.json");
    render_default(&dir, "s.exr", &["--stats-json", stats.to_str().unwrap()]);
    let v = read_json(&stats);
    assert_eq!(v["iterations"], 4);
    // The default restir: no visibility pass and no reuse across iterations.
    for pass in [
        "primary_rays",
        "initial_ris",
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
    for skipped in ["visibility", "iteration_reuse"] {
        assert!(v["gpu_ms_per_pass"][skipped].is_null(), "{skipped} ran");
    }
    // The default BVH, with its build time.
    assert_eq!(v["bvh"]["layout"], "cwbvh");
    assert!(v["bvh"]["nodes"].as_u64().unwrap() > 0 && v["bvh"]["depth"].as_u64().unwrap() > 0);
    assert!(v["bvh"]["build_seconds"].as_f64().unwrap() >= 0.0);
    // Rays counted on the GPU: one camera ray per pixel and the BSDF candidate's ray where it
    // hits a surface, one shadow ray at most.
    let per_pixel = &v["rays_per_pixel_iteration"];
    let closest = per_pixel["closest"].as_f64().unwrap();
    assert!(closest > 1.5 && closest <= 2.0, "closest rays {closest}");
    let shadow = per_pixel["shadow"].as_f64().unwrap();
    assert!(
        shadow > 0.3 && shadow <= 1.0,
        "{shadow} shadow rays per pixel"
    );
    // Every setting, the defaults included, restir's parameters under "method".
    let expected = RenderSettings {
        width: 20,
        height: 20,
        spp: 4,
        ..Default::default()
    };
    assert_eq!(v["settings"], serde_json::to_value(&expected).unwrap());
    let passes: Vec<&str> = v["gpu_ms_per_pass"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(
        passes,
        scheduled_passes(&expected),
        "exactly the passes recorded"
    );
    let method = &v["settings"]["method"];
    assert_eq!(method["name"], "restir");
    assert_eq!(method["bias"], "pairwise");
    assert_eq!(method["shading"], "selected");
    assert_eq!(method["visibility"], "shade");
    assert!(v["settings"]["time_budget_s"].is_null());
    assert!(v["adapter"].as_str().unwrap().len() > 3);
    for key in ["load", "bvh_build", "gpu_setup", "render", "write"] {
        assert!(v["seconds"][key].as_f64().is_some(), "{key}");
    }
    // The parts of loading: disjoint stages of it, so they sum to at most the total.
    let parts = v["load_parts"].as_object().unwrap();
    let names: Vec<&str> = parts.keys().map(String::as_str).collect();
    let expected = [
        "buffers",
        "images",
        "light_table",
        "parse",
        "read",
        "triangles",
    ];
    assert_eq!(names, expected, "{parts:?}");
    let sum: f64 = parts.values().map(|p| p.as_f64().unwrap()).sum();
    assert!(parts.values().all(|p| p.as_f64().unwrap() >= 0.0));
    let load = v["seconds"]["load"].as_f64().unwrap();
    assert!(
        sum > 0.0 && sum <= load + 1e-9,
        "parts {sum} s, load {load} s"
    );
}

/// The bundled Cornell box plus a texture that points at an image that does not exist and
/// that no material uses (the tutorial's case): a warning naming it, and a normal render.
#[test]
fn unused_broken_texture_warns_and_renders() {
    let dir = scratch("unused-texture");
    let mut json: Value = serde_json::from_slice(restir::scene::DEFAULT_SCENE).unwrap();
    json["textures"] = serde_json::json!([{"source": 3}]);
    let scene = dir.join("box.gltf");
    std::fs::write(&scene, serde_json::to_vec(&json).unwrap()).unwrap();
    let out = restir()
        .args(["render", scene.to_str().unwrap(), "-o"])
        .arg(dir.join("out.exr"))
        .args(["--width", "16", "--height", "16", "--spp", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: textures[0] is not used")
            && err.contains("textures[0].source: Index out of bounds"),
        "{err}"
    );
    assert_eq!(read_exr_layers(&dir.join("out.exr"))[0].2[0].len(), 16 * 16);
}

/// Without XDG_RUNTIME_DIR (a fresh machine, a container) Mesa would complain on stderr;
/// restir points it at a private folder of its own, which is gone after the run.
#[test]
fn no_xdg_runtime_dir_warning() {
    let dir = scratch("xdg");
    let child = restir()
        .env_remove("XDG_RUNTIME_DIR")
        .args(["render", "-o"])
        .arg(dir.join("out.exr"))
        .args(["--width", "8", "--height", "8", "--spp", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let runtime = std::env::temp_dir().join(format!("restir-runtime-{}", child.id()));
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    assert!(err.contains("loaded bundled cornell-box in"), "{err}");
    assert!(!runtime.exists(), "{} left behind", runtime.display());
}

#[test]
fn stats_json_settings_follow_the_flags() {
    let dir = scratch("stats-flags");
    let stats = dir.join("stats.json");
    let stats_arg = ["--stats-json", stats.to_str().unwrap()];
    let base = RenderSettings {
        width: 20,
        height: 20,
        spp: 4,
        ..Default::default()
    };
    let restir = RestirSettings {
        candidates: 8,
        spatial_passes: 1,
        neighbors: 3,
        radius: 12.0,
        bias: BiasMode::Pairwise,
        reuse_iterations: false,
        m_cap: 4.0,
        shading: Shading::Selected,
        ..Default::default()
    };
    let restir_flags = [
        "--candidates=8",
        "--spatial-passes=1",
        "--neighbors=3",
        "--radius=12",
        "--bias=pairwise",
        "--no-reuse-iterations",
        "--m-cap=4",
        "--shading=selected",
    ];
    for (method, flags) in [
        (Method::Restir(restir), &restir_flags[..]),
        // The other methods keep only their own parameters.
        (
            Method::Ris { candidates: 8 },
            &["--method=ris", "--candidates=8"],
        ),
        (Method::Nee, &["--method=nee", "--neighbors=3"]),
    ] {
        let _ = std::fs::remove_file(&stats);
        render_small(&dir, "f.exr", &[flags, &stats_arg[..]].concat());
        let v = read_json(&stats);
        let expected = RenderSettings {
            method,
            light_sampler: restir_gpu::LightSampler::best_for(&method),
            ..base.clone()
        };
        assert_eq!(
            v["settings"],
            serde_json::to_value(&expected).unwrap(),
            "{flags:?}"
        );
        assert_eq!(v["settings"]["method"]["name"], method.name());
        let passes = v["gpu_ms_per_pass"].as_object().unwrap();
        assert_eq!(
            passes.len(),
            scheduled_passes(&expected).len(),
            "{flags:?}: {passes:?}"
        );
    }
    let v = read_json(&stats);
    assert_eq!(v["settings"]["method"], serde_json::json!({"name": "nee"}));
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
    let v = read_json(&stats);
    let n = v["iterations"].as_u64().unwrap();
    assert!((1..100_000).contains(&n), "{n} iterations");
    assert!(v["seconds"]["render"].as_f64().unwrap() < 5.0);
    assert_eq!(v["settings"]["time_budget_s"], 0.5);
    assert_eq!(v["settings"]["spp"], 100_000);

    // In 4 tiles: the first spends its share, the others render as many iterations.
    let status = restir()
        .args(["render", "-o"])
        .arg(dir.join("t.exr"))
        .args([
            "--width", "64", "--height", "64", "--spp", "100000", "--method", "nee",
        ])
        .args([
            "--time-budget",
            "0.5",
            "--max-tile-pixels",
            "1024",
            "--stats-json",
        ])
        .arg(&stats)
        .status()
        .unwrap();
    assert!(status.success());
    let v = read_json(&stats);
    assert_eq!(v["tiles"]["count"], 4);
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
        "RIS(reservoir reuse, mis)",
        "RIS(reuse)",
        "40.592",
    ] {
        assert!(text.contains(needle), "{needle} missing from:\n{text}");
    }
    let out = restir()
        .args(["experiments", "--runs", "2000", "--seed", "5", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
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

#[test]
fn compare_prints_a_table_and_writes_json() {
    let dir = scratch("compare");
    let json = dir.join("compare.json");
    let out = restir()
        .args(["compare", "--width", "12", "--height", "12", "--spp", "2"])
        .args([
            "--reference-spp",
            "16",
            "--time-budget",
            "0.05",
            "--neighbors",
            "3",
        ])
        .args([
            "--only",
            "ris,restir-hmis,restir-mis-no-reuse-selected",
            "--json",
        ])
        .arg(&json)
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for needle in [
        "12 x 12, reference: nee, 16 spp",
        "equal spp",
        "equal time (0.05 s)",
    ] {
        assert!(text.contains(needle), "{needle} missing from:\n{text}");
    }
    let v = read_json(&json);
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(12), Some(12))
    );
    assert_eq!(v["scene"], "bundled cornell-box");
    assert_eq!(v["time_budget_s"], 0.05);
    assert_eq!(v["reference"]["spp"], 16);
    assert!(v["reference"]["noise_floor_rel_mse"].as_f64().unwrap() >= 0.0);
    let rows = v["rows"].as_array().unwrap();
    let labels: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["budget"].as_str().unwrap(), r["label"].as_str().unwrap()))
        .collect();
    let configs = ["nee", "ris", "restir-hmis", "restir-mis-no-reuse-selected"];
    let expected: Vec<(&str, &str)> = ["equal_spp", "equal_time"]
        .iter()
        .flat_map(|&b| configs.map(|c| (b, c)))
        .collect();
    assert_eq!(
        labels, expected,
        "nee first, then --only, under each budget"
    );
    for r in rows {
        assert!(r["rel_mse"].as_f64().unwrap() >= 0.0, "{r}");
        assert!(r["mean_luminance_ratio"].as_f64().unwrap() > 0.0, "{r}");
        assert_eq!(r["settings"]["method"]["name"], r["method"], "{r}");
        assert_eq!(r["settings"]["width"], 12);
    }
    assert_eq!(rows[0]["rel_mse_vs_nee"], 1.0);
    assert!(rows[0]["bias"].is_null());
    let hmis = &rows[2];
    assert_eq!(hmis["bias"], "hmis");
    assert_eq!(hmis["settings"]["method"]["bias"], "hmis");
    assert_eq!(
        hmis["settings"]["method"]["neighbors"], 3,
        "--neighbors reaches restir"
    );
    assert_eq!(hmis["settings"]["method"]["reuse_iterations"], true);
    let selected = &rows[3]["settings"]["method"];
    assert_eq!(
        (&selected["shading"], &selected["reuse_iterations"]),
        (&"selected".into(), &false.into())
    );
    // compare's configurations share one M: restir's with --candidates auto.
    let candidates = restir_gpu::settings::DEFAULT_RESTIR_CANDIDATES;
    let ris = serde_json::to_value(Method::Ris { candidates }).unwrap();
    assert_eq!(
        rows[1]["settings"]["method"], ris,
        "ris with the default candidates"
    );

    let bad = restir()
        .args(["compare", "--only", "restir-bogus"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("restir-bogus") && err.contains("restir-mis"),
        "{err}"
    );
}

#[test]
fn bench_rays_prints_every_traversal_and_the_gpu_agrees_with_obvhs() {
    let dir = scratch("bench-rays");
    let json = dir.join("rays.json");
    let out = restir()
        .args([
            "bench-rays",
            "--width",
            "24",
            "--height",
            "16",
            "--rounds",
            "1",
            "--json",
        ])
        .arg(&json)
        .output()
        .unwrap();
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{table}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for row in [
        "| WGSL, 8x8 | bvh2 |",
        "| WGSL, 8x8 | cwbvh |",
        "| WGSL ray query, 8x8 | hw |",
        "| obvhs CPU,",
    ] {
        assert!(table.contains(row), "no row {row}:\n{table}");
    }
    let v = read_json(&json);
    assert_eq!(v["rays_per_set"][0], 24 * 16);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 5, "bvh2, cwbvh and hw, 2 CPU rows");
    for r in rows {
        for k in 0..3 {
            assert!(r["mrays_per_s"][k].as_f64().unwrap() > 0.0, "{r}");
        }
        if r["traversal"].as_str().unwrap().starts_with("WGSL") {
            assert_eq!(r["mismatches"], 0, "{r}");
        }
    }
}
