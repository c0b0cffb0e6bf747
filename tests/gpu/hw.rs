//! `--bvh hw` (hardware ray queries) renders what `--bvh cwbvh` renders: nee, the default
//! restir and the path tracer (max depth 3) on the bundled Cornell box, nee and restir on the
//! sphere grid (interpolated normals: wrong
//! barycentrics would show), at the same seed, image means within 0.1% and at least 99.9% of
//! the pixels within 3 combined standard errors (of each render's own iterations; restir's are
//! correlated, so its errors are underestimated and the check is the stricter). The cwbvh
//! golden checksums are tests/stats/golden.rs's. On an adapter without ray queries (or with
//! `RESTIR_RAY_QUERIES=off`), `--bvh hw` is a clear error naming VK_KHR_ray_query and the Mesa
//! version that has it; these tests then fail, never skip.

use crate::common;

use crate::common::estimate::{self, Estimate};
use restir_bvh::BvhLayout;
use restir_gpu::{Method, RenderSettings, Renderer, RestirSettings};
use restir_scene::lights::LightTable;

fn bundled(name: &str) -> restir_scene::Scene {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(format!("{name}.gltf"));
    restir_scene::load_path(&path).expect("load a bundled scene")
}

fn estimate_of(scene: &restir_scene::Scene, layout: BvhLayout, s: &RenderSettings) -> Estimate {
    let lights = LightTable::build(scene);
    let mut renderer = Renderer::with_bvh(common::gpu(), scene, &lights, layout)
        .unwrap_or_else(|e| panic!("{layout}: {e}"));
    estimate::single(&mut renderer, s)
}

fn assert_hw_matches_cwbvh(scene_name: &str, method: Method) {
    assert_hw_matches_cwbvh_with(scene_name, method, 1);
}

/// `max_depth` > 1: the path tracer's BSDF and path rays as well.
fn assert_hw_matches_cwbvh_with(scene_name: &str, method: Method, max_depth: u32) {
    let scene = bundled(scene_name);
    let s = RenderSettings {
        width: 48,
        height: 48,
        spp: 16,
        method,
        max_depth,
        ..Default::default()
    };
    let cwbvh = estimate_of(&scene, BvhLayout::Cwbvh, &s);
    let hw = estimate_of(&scene, BvhLayout::Hw, &s);
    let (within, ratio) = estimate::compare(&hw, &cwbvh);
    let identical = hw
        .mean
        .iter()
        .zip(&cwbvh.mean)
        .filter(|(a, b)| a == b)
        .count();
    eprintln!(
        "{scene_name}, {}: mean ratio {ratio:.7}, {:.4} of the pixels within 3 SE, {identical} \
         of {} identical",
        s.method.name(),
        within,
        hw.mean.len()
    );
    assert!(
        (ratio - 1.0).abs() <= 1e-3,
        "{scene_name}, {}: mean ratio {ratio}",
        s.method.name()
    );
    assert!(
        within >= 0.999,
        "{scene_name}, {}: only {within} of the pixels within 3 SE",
        s.method.name()
    );
}

#[test]
fn nee_with_hw_matches_cwbvh_on_the_cornell_box() {
    assert_hw_matches_cwbvh("cornell-box", Method::Nee);
}

#[test]
fn restir_with_hw_matches_cwbvh_on_the_cornell_box() {
    assert_hw_matches_cwbvh("cornell-box", Method::Restir(RestirSettings::default()));
}

#[test]
fn path_tracing_with_hw_matches_cwbvh_on_the_cornell_box() {
    assert_hw_matches_cwbvh_with("cornell-box", Method::Nee, 3);
}

#[test]
fn nee_and_restir_with_hw_match_cwbvh_on_the_sphere_grid() {
    assert_hw_matches_cwbvh("sphere-grid", Method::Nee);
    assert_hw_matches_cwbvh("sphere-grid", Method::Restir(RestirSettings::default()));
}

/// The test of the comparison itself: a render of another seed is not passed as the same image
/// (the renders above agree because the traversals do, not because the check is loose).
#[test]
fn the_comparison_tells_another_image_apart() {
    let scene = bundled("cornell-box");
    let s = RenderSettings {
        width: 48,
        height: 48,
        spp: 16,
        method: Method::Nee,
        ..Default::default()
    };
    let a = estimate_of(&scene, BvhLayout::Hw, &s);
    // Its light moved: what a traversal returning wrong hits would do to the image.
    let mut moved = scene.clone();
    for t in &mut moved.triangles {
        if moved.materials[t.material as usize].emission.max_element() > 0.0 {
            for p in &mut t.positions {
                p.x += 0.1;
            }
        }
    }
    let b = estimate_of(&moved, BvhLayout::Hw, &s);
    let (within, _) = estimate::compare(&a, &b);
    assert!(within < 0.999, "{within} of the pixels within 3 SE");
}

#[test]
fn hw_without_ray_queries_is_a_clear_error() {
    let dir = common::cli::scratch("hw-no-ray-queries");
    let (mut command, _) = common::cli::tiny_render(&dir);
    let out = command
        .args(["--bvh", "hw"])
        .env(restir_gpu::context::RAY_QUERY_VARIABLE, "off")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("VK_KHR_ray_query") && err.contains("Mesa >= 24.1"),
        "{err}"
    );
    assert!(!dir.join("a.exr").exists());
}

#[test]
fn hw_renders_from_the_cli_and_reports_its_acceleration_structure() {
    let dir = common::cli::scratch("hw-render");
    let (mut command, stats) = common::cli::tiny_render(&dir);
    let out = command.args(["--bvh", "hw"]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = common::cli::read_json(&stats);
    assert_eq!(v["bvh"]["layout"], "hw");
    assert_eq!(v["bvh"]["ray_queries"], true);
    assert!(v["bvh"]["acceleration_structure_seconds"].as_f64().unwrap() > 0.0);
}

/// `--bvh auto` (the default) picks hw on a GPU with ray queries, else cwbvh (lavapipe, a CPU
/// adapter, among them), and says so on stderr and in --stats-json.
#[test]
fn auto_picks_the_traversal_by_the_adapter() {
    let dir = common::cli::scratch("bvh-auto");
    let (mut command, stats) = common::cli::tiny_render(&dir);
    let out = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let v = common::cli::read_json(&stats);
    let adapter = v["adapter"].as_str().unwrap();
    let gpu = adapter.contains("DiscreteGpu") || adapter.contains("IntegratedGpu");
    let expected = if gpu && v["bvh"]["ray_queries"] == true {
        "hw"
    } else {
        "cwbvh"
    };
    assert_eq!(v["bvh"]["requested"], "auto");
    assert_eq!(v["bvh"]["layout"], expected, "on {adapter}");
    let why = v["bvh"]["why"].as_str().unwrap();
    assert!(
        stderr.contains(&format!("traversal: {expected} ({why})")),
        "{stderr}"
    );
    // A layout given is kept, whatever the adapter.
    let (mut command, stats) = common::cli::tiny_render(&dir);
    assert!(command.args(["--bvh", "bvh2"]).status().unwrap().success());
    let v = common::cli::read_json(&stats);
    assert_eq!(v["bvh"]["layout"], "bvh2");
    assert_eq!(v["bvh"]["requested"], "bvh2");
}
