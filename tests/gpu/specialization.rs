//! The scene feature bits (`SCENE_*` of `restir_gpu::constants`) compile out the code of what a
//! scene lacks: the GGX lobe, point and spot lights, directional lights, the environment. A
//! bit left out promises that its run-time test is false everywhere, so an image rendered with
//! the scene's own bits must equal, bit for bit, the one rendered with every bit (all the
//! code, each feature behind its run-time test). Each scene here also has its bits checked, so
//! that a scene missing a bit it needs fails even where the images happen to agree.

use crate::common;

use glam::Vec3;
use restir_gpu::{
    constants::{SCENE_ALL, SCENE_DIRECTIONAL, SCENE_ENVIRONMENT, SCENE_GLOSSY, SCENE_PUNCTUAL},
    Method, RenderSettings, Renderer, RestirSettings, Visibility,
};
use restir_scene::{lights::LightTable, Environment, PunctualKind, PunctualLight, Scene};

const LIGHT_BITS: u32 = SCENE_GLOSSY | SCENE_PUNCTUAL | SCENE_DIRECTIONAL | SCENE_ENVIRONMENT;

fn load(name: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    restir_scene::load_path(&path).unwrap()
}

fn methods() -> Vec<(&'static str, Method)> {
    vec![
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("restir", Method::restir()),
        (
            "restir with visibility in the reuse and a BSDF candidate",
            Method::Restir(RestirSettings {
                visibility: Visibility::Reuse,
                bsdf_candidates: 1,
                reuse_iterations: true,
                ..Default::default()
            }),
        ),
    ]
}

/// The mean images of every method at max depth 1 and 3, compiled with `features`.
fn images(scene: &Scene, features: Option<u32>) -> Vec<Vec<[f32; 4]>> {
    let table = LightTable::build(scene);
    let mut renderer = Renderer::new(common::gpu(), scene, &table).unwrap();
    if let Some(bits) = features {
        renderer.scene.features = bits;
    }
    let mut out = Vec::new();
    for (_, method) in methods() {
        for max_depth in [1, 3] {
            let settings = RenderSettings {
                width: 24,
                height: 24,
                spp: 2,
                method,
                max_depth,
                ..Default::default()
            };
            out.push(renderer.render(&settings, &mut |_| {}).unwrap().mean);
        }
    }
    out
}

/// The scene's bits are `expected` (textures and alpha aside), and its images with them equal
/// those with every bit.
fn check(name: &str, scene: &Scene, expected: u32) {
    let table = LightTable::build(scene);
    let own = Renderer::new(common::gpu(), scene, &table)
        .unwrap()
        .scene
        .features;
    assert_eq!(own & LIGHT_BITS, expected, "{name}: feature bits {own:#b}");
    let specialized = images(scene, None);
    let general = images(scene, Some(SCENE_ALL));
    let labels: Vec<String> = methods()
        .iter()
        .flat_map(|(m, _)| [1, 3].map(|d| format!("{m}, max depth {d}")))
        .collect();
    for ((a, b), label) in specialized.iter().zip(&general).zip(&labels) {
        let lit = a.iter().filter(|p| p[0] + p[1] + p[2] > 0.0).count();
        assert!(lit > a.len() / 4, "{name}, {label}: only {lit} lit pixels");
        let same = a
            .iter()
            .zip(b)
            .all(|(p, q)| p.map(f32::to_bits) == q.map(f32::to_bits));
        assert!(same, "{name}, {label}: the specialized image differs");
    }
}

#[test]
fn lambert_area_lights_compile_no_light_or_gloss_code_and_render_the_same() {
    check("cornell box", &load("assets/cornell-box.gltf"), 0);
}

#[test]
fn glossy_spheres_under_a_point_light_render_the_same() {
    let scene = load("assets/sphere-grid.gltf");
    check("sphere grid", &scene, SCENE_GLOSSY | SCENE_PUNCTUAL);
}

#[test]
fn directional_spot_and_environment_lights_render_the_same() {
    let mut scene = load("assets/cornell-box.gltf");
    scene.environment = Some(Environment::constant(Vec3::new(0.2, 0.3, 0.5), 1.0));
    check("cornell box with a sky", &scene, SCENE_ENVIRONMENT);
    scene.punctual_lights.push(PunctualLight {
        kind: PunctualKind::Directional,
        position: Vec3::ZERO,
        direction: Vec3::new(0.3, -1.0, -0.2).normalize(),
        intensity: Vec3::splat(2.0),
    });
    scene.punctual_lights.push(PunctualLight {
        kind: PunctualKind::Spot {
            cos_inner: 0.9,
            cos_outer: 0.7,
        },
        position: Vec3::new(0.0, 1.5, 0.0),
        direction: Vec3::NEG_Y,
        intensity: Vec3::splat(3.0),
    });
    check(
        "cornell box with a sky, a sun and a spot",
        &scene,
        SCENE_ENVIRONMENT | SCENE_DIRECTIONAL | SCENE_PUNCTUAL,
    );
}
