//! Every Khronos sample model of `tests/data/gltf-samples/` and the bundled sphere grid loads
//! (the textured emitter WaterBottle in under 5 s) and renders with `restir` (and `nee` for
//! the grid) to finite pixels, on lavapipe. What the features look like is tested against
//! closed forms elsewhere (tests/gpu/materials.rs, tests/gpu/closed_form.rs); the renders at
//! 256 x 256, 16 spp and the contact sheet come from scripts/render-samples.sh.
//!
//! No Vulkan adapter is a loud failure, never a skip.

use crate::common;

use std::path::{Path, PathBuf};
use std::time::Instant;

use restir_gpu::{Method, RenderSettings, Renderer};
use restir_scene::lights::LightTable;

fn models() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out: Vec<PathBuf> = std::fs::read_dir(root.join("tests/data/gltf-samples"))
        .unwrap()
        .filter_map(|e| {
            let dir = e.unwrap().path();
            std::fs::read_dir(&dir)
                .ok()?
                .map(|f| f.unwrap().path())
                .find(|f| f.extension().is_some_and(|x| x == "glb" || x == "gltf"))
        })
        .collect();
    out.sort();
    out.push(root.join("assets/sphere-grid.gltf"));
    out
}

#[test]
fn every_sample_model_renders_to_finite_pixels() {
    let models = models();
    assert_eq!(
        models.len(),
        9,
        "8 sample models and the sphere grid: {models:?}"
    );
    for path in models {
        let t0 = Instant::now();
        let scene = restir_scene::load_path(&path).unwrap();
        let load = t0.elapsed().as_secs_f64();
        let lights = LightTable::build(&scene);
        if path.ends_with("WaterBottle.gltf") {
            assert!(
                !lights.is_empty(),
                "WaterBottle's emissive texture lights it"
            );
            assert!(load < 5.0, "{path:?} loads in {load:.1} s");
        }
        let mut renderer = Renderer::new(common::gpu(), &scene, &lights).unwrap();
        for method in [Method::Restir(Default::default()), Method::Nee] {
            let s = RenderSettings {
                width: 64,
                height: 64,
                spp: 2,
                method,
                ..Default::default()
            };
            let out = renderer.render(&s, &mut |_| {}).unwrap();
            let bad = out
                .mean
                .iter()
                .filter(|p| !p.iter().all(|c| c.is_finite()))
                .count();
            assert_eq!(bad, 0, "{path:?} {method:?}: {bad} non-finite pixels");
        }
    }
}
