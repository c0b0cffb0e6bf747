//! Shared helpers of the GPU integration tests. Every GPU test runs on whatever Vulkan adapter
//! is present (lavapipe in CI); no adapter is a loud failure, never a skip.
#![allow(dead_code)]

pub mod cli;
/// The estimates and their agreement tests: the lab crate's ([`restir_lab::estimate`]).
#[allow(unused_imports)] // each test binary uses a different subset
pub use restir_lab::estimate;

use std::sync::{Arc, OnceLock};

use glam::{Mat4, Vec2, Vec3};
use restir_gpu::GpuContext;
use restir_scene::{Camera, Material, Scene, Triangle};

/// One device for all the tests of a test binary.
pub fn gpu() -> Arc<GpuContext> {
    static CTX: OnceLock<Arc<GpuContext>> = OnceLock::new();
    CTX.get_or_init(|| {
        Arc::new(GpuContext::new().unwrap_or_else(|e| {
            panic!(
                "GPU tests need a Vulkan adapter (install mesa-vulkan-drivers for lavapipe): {e}"
            )
        }))
    })
    .clone()
}

/// The committed estimate `name` of the repository file `scene` made as `recipe` says
/// (`restir_lab::committed_estimates`: stale when the scene or the recipe changed), rendered
/// by `render` under `RESTIR_REGENERATE_REFERENCES=1` (`scripts/regenerate-references.sh`).
pub fn committed_estimate(
    name: &str,
    scene: &str,
    recipe: &str,
    render: impl FnOnce() -> estimate::Estimate,
) -> estimate::Estimate {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("tests/data/references");
    restir_lab::committed_estimates::committed(root, &dir, name, scene, recipe, render)
        .unwrap_or_else(|e| panic!("{e:#}"))
}

/// The recipe of a committed estimate rendered at `s` (what decides its expectation and its
/// noise), with `more` (the camera, edits of the scene in code).
pub fn estimate_recipe(s: &restir_gpu::RenderSettings, more: &str) -> String {
    format!(
        "{} {} x {}, {} spp, seed {}, max depth {}, roulette from {}, pixel centers {}; {more}",
        s.method.name(),
        s.width,
        s.height,
        s.spp,
        s.seed,
        s.max_depth,
        s.rr_start,
        s.pixel_centers
    )
}

/// `settings` rendered on `scene` by a renderer of its own (the scene's light table built).
pub fn render(scene: &Scene, settings: &restir_gpu::RenderSettings) -> restir_gpu::RenderOutput {
    let table = restir_scene::lights::LightTable::build(scene);
    let mut renderer = restir_gpu::Renderer::new(gpu(), scene, &table).unwrap();
    renderer.render(settings, &mut |_| {}).unwrap()
}

/// A triangle of material `material` with its face normal at every vertex.
pub fn flat_triangle(positions: [Vec3; 3], material: u32) -> Triangle {
    let n = (positions[1] - positions[0])
        .cross(positions[2] - positions[0])
        .normalize_or_zero();
    Triangle {
        positions,
        normals: [n; 3],
        uvs: [Vec2::ZERO; 3],
        material,
        ..Default::default()
    }
}

/// A scene of bare triangles with one diffuse material.
pub fn scene_from_triangles(triangles: &[[Vec3; 3]]) -> Scene {
    Scene {
        environment: None,
        triangles: triangles
            .iter()
            .map(|&positions| flat_triangle(positions, 0))
            .collect(),
        materials: vec![Material::default()],
        textures: vec![],
        punctual_lights: vec![],
        camera: Camera {
            world_from_camera: Mat4::IDENTITY,
            yfov: 1.0,
        },
        camera_is_default: true,
        camera_animation: None,
        warnings: vec![],
    }
}

/// The restir configuration the tests were written for, spelled out so that they do not
/// follow the renderer's defaults (chosen by equal-time measurement, and free to change):
/// 32 candidates, 2 spatial passes x 5 neighbours in a 30-pixel radius, mis, reuse across
/// iterations with M cap 20, shading the inputs, visibility in the reuse, light candidates
/// drawn from the power pmf directly.
pub fn classic_restir() -> restir_gpu::RestirSettings {
    restir_gpu::RestirSettings {
        candidates: 32,
        spatial_passes: 2,
        neighbors: 5,
        radius: 30.0,
        bias: restir_gpu::BiasMode::Mis,
        reuse_iterations: true,
        m_cap: 20.0,
        shading: restir_gpu::Shading::Inputs,
        visibility: restir_gpu::Visibility::Reuse,
        bsdf_candidates: 0,
        light_tiles: false,
        ..Default::default()
    }
}

/// The upper `alpha` quantile of the chi-square distribution with `dof` degrees of freedom,
/// Wilson-Hilferty's approximation (relative error well below 1e-3 for dof > 30), with
/// `z` the standard normal's upper `alpha` quantile.
pub fn chi_square_quantile(dof: usize, z: f64) -> f64 {
    let k = dof as f64;
    let h = 2.0 / (9.0 * k);
    k * (1.0 - h + z * h.sqrt()).powi(3)
}

/// Pearson's chi-square of `counts` against `expected`, cells with an expected count below
/// 5 pooled (smallest first) until every cell expects at least 5. Returns (chi2, cells).
pub fn pooled_chi_square(counts: &[u64], expected: &[f64]) -> (f64, usize) {
    let mut order: Vec<usize> = (0..counts.len()).collect();
    order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
    let mut cells: Vec<(f64, f64)> = Vec::new(); // (observed, expected)
    let (mut observed, mut expect) = (0.0, 0.0);
    for i in order {
        observed += counts[i] as f64;
        expect += expected[i];
        if expect >= 5.0 {
            cells.push((observed, expect));
            (observed, expect) = (0.0, 0.0);
        }
    }
    if expect > 0.0 || observed > 0.0 {
        // The remainder (only when the total expected count is tiny) joins the last cell.
        match cells.last_mut() {
            Some(last) => {
                last.0 += observed;
                last.1 += expect;
            }
            None => cells.push((observed, expect)),
        }
    }
    let chi2 = cells.iter().map(|&(o, e)| (o - e).powi(2) / e).sum();
    (chi2, cells.len())
}
