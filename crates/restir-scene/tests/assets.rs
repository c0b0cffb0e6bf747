//! The bundled assets: they equal what the generator produces now, they are small, they load
//! without warnings, and their lights expose the image reasonably.

mod common;

use std::path::{Path, PathBuf};

use glam::Vec3;
use restir_scene::generate::{bundled_assets, write_bundled_assets, CornellLights};
use restir_scene::lights::{luminance, LightSource, LightTable};
use restir_scene::{load_path, load_slice, Scene};

fn assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

const REGENERATE: &str = "regenerate the assets with `cargo run -p restir-scene --example \
                          generate_assets` (or `restir generate-assets`) and commit them";

#[test]
fn committed_assets_equal_the_generator_output() {
    for (name, text) in bundled_assets() {
        let path = assets_dir().join(name);
        let on_disk = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("assets/{name} cannot be read ({e}): {REGENERATE}"));
        assert!(
            on_disk == text,
            "assets/{name} differs from what restir_scene::generate produces: {REGENERATE}"
        );
    }
}

#[test]
fn generator_is_deterministic_and_writes_every_file() {
    assert_eq!(bundled_assets(), bundled_assets());
    let dir = common::TempDir::new();
    let written = write_bundled_assets(&dir.path().join("assets")).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "cornell-box.gltf",
            "cornell-box-4.gltf",
            "cornell-box-13.gltf",
            "many-lights.gltf"
        ]
    );
    // Nothing but the four files (no temporaries left behind).
    assert_eq!(
        std::fs::read_dir(dir.path().join("assets"))
            .unwrap()
            .count(),
        4
    );
    for (path, (_, text)) in written.iter().zip(bundled_assets()) {
        assert_eq!(std::fs::read_to_string(path).unwrap(), text);
    }
}

fn load_asset(text: &str) -> Scene {
    load_slice(text.as_bytes(), None).expect("bundled asset loads from memory")
}

#[test]
fn assets_are_small_and_load_cleanly_with_one_sided_emitters() {
    let expected_emissive_triangles = [2, 8, 26, 800];
    for ((name, text), emissive) in bundled_assets().iter().zip(expected_emissive_triangles) {
        assert!(text.len() < 512 * 1024, "{name} is {} bytes", text.len());
        let scene = load_asset(text);
        assert!(scene.warnings.is_empty(), "{name}: {:?}", scene.warnings);
        assert!(!scene.camera_is_default, "{name} has no camera");
        let table = LightTable::build(&scene);
        assert_eq!(table.len(), emissive, "{name}");
        assert!(table.alias.is_some());
        for source in &table.sources {
            let LightSource::Triangle { triangle } = *source else {
                panic!("{name}: unexpected punctual light");
            };
            let t = &scene.triangles[triangle as usize];
            let m = &scene.materials[t.material as usize];
            assert!(!m.double_sided, "{name}: emitters are one-sided");
            // The camera must be able to see lights facing it or the stage: every emitter
            // faces down (-y) or, for the stage's wall lights, +z.
            let n = t.geometric_normal();
            assert!(
                (n - Vec3::NEG_Y).length() < 1e-5 || (n - Vec3::Z).length() < 1e-5,
                "{name}: emitter normal {n}"
            );
        }
        // Reflectors are pure Lambert.
        for m in scene.materials.iter() {
            assert_eq!((m.metallic, m.specular_factor), (0.0, 0.0), "{name}: {m:?}");
        }
    }
    // The files on disk are the same scenes (what `restir` embeds and loads by path).
    let scene = load_path(&assets_dir().join("cornell-box.gltf")).unwrap();
    assert_eq!(scene, load_asset(&bundled_assets()[0].1));
}

/// Unshadowed direct radiance leaving a Lambertian point (x, n, albedo) towards any
/// direction: albedo / pi * sum over emissive triangles of the integral of
/// Le cos(x) cos(y) / d^2, by the midpoint rule on 8 x 8 = 64 sub-triangles each. Emitters
/// are one-sided (only their front side, towards the geometric normal, counts).
fn direct_radiance(scene: &Scene, x: Vec3, n: Vec3, albedo: Vec3) -> Vec3 {
    const N: usize = 8;
    let table = LightTable::build(scene);
    let mut irradiance = Vec3::ZERO;
    for source in &table.sources {
        let LightSource::Triangle { triangle } = *source else {
            continue;
        };
        let t = &scene.triangles[triangle as usize];
        let le = scene.materials[t.material as usize].emission;
        let nl = t.geometric_normal();
        let [p0, p1, p2] = t.positions;
        let da = t.area() / (N * N) as f32;
        for i in 0..N {
            for j in 0..N - i {
                let mut points = vec![(i as f32 + 1.0 / 3.0, j as f32 + 1.0 / 3.0)];
                if i + j + 1 < N {
                    points.push((i as f32 + 2.0 / 3.0, j as f32 + 2.0 / 3.0));
                }
                for (a, b) in points {
                    let (b1, b2) = (a / N as f32, b / N as f32);
                    let y = p0 + (p1 - p0) * b1 + (p2 - p0) * b2;
                    let d = y - x;
                    let dist2 = d.length_squared();
                    let w = d / dist2.sqrt();
                    let (cos_x, cos_y) = (n.dot(w), -nl.dot(w));
                    if cos_x > 0.0 && cos_y > 0.0 {
                        irradiance += le * cos_x * cos_y / dist2 * da;
                    }
                }
            }
        }
    }
    albedo / std::f32::consts::PI * irradiance
}

#[test]
fn cornell_walls_are_exposed_between_0_2_and_0_8() {
    let white = Vec3::new(0.725, 0.71, 0.68);
    let red = Vec3::new(0.63, 0.065, 0.05);
    let green = Vec3::new(0.14, 0.45, 0.091);
    let h = 0.2775;
    for (k, lights) in [
        CornellLights::One,
        CornellLights::Four,
        CornellLights::Thirteen,
    ]
    .into_iter()
    .enumerate()
    {
        let scene = load_asset(&bundled_assets()[k].1);
        let checks = [
            ("back wall", Vec3::new(0.0, h, -h), Vec3::Z, white, 3),
            ("floor", Vec3::new(0.0, 0.0, 0.2), Vec3::Y, white, 3),
            ("red wall (R)", Vec3::new(-h, h, 0.0), Vec3::X, red, 0),
            ("green wall (G)", Vec3::new(h, h, 0.0), -Vec3::X, green, 1),
        ];
        for (what, x, n, albedo, channel) in checks {
            let l = direct_radiance(&scene, x, n, albedo);
            let value = if channel == 3 {
                luminance(l)
            } else {
                l[channel]
            };
            eprintln!("{lights:?} {what}: {value:.3} (rgb {l:.3})");
            assert!(
                (0.2..=0.8).contains(&value),
                "{lights:?}: {what} direct radiance {value} is outside 0.2-0.8"
            );
        }
    }
}

#[test]
fn stage_floor_is_exposed_reasonably() {
    let scene = load_asset(&bundled_assets()[3].1);
    for x in [
        Vec3::ZERO,
        Vec3::new(-3.0, 0.0, 1.0),
        Vec3::new(4.0, 0.0, -2.0),
    ] {
        let l = luminance(direct_radiance(&scene, x, Vec3::Y, Vec3::splat(0.6)));
        eprintln!("stage floor at {x}: {l:.3}");
        assert!((0.2..=1.0).contains(&l), "stage floor at {x}: {l}");
    }
}

/// The stage's emitters hang above the camera's view (as in the founding document): every
/// emitter vertex projects above the top of the frustum, so the image measures light
/// sampling, not the pixel-edge noise of emitters seen directly.
#[test]
fn stage_emitters_are_out_of_view() {
    let scene = load_asset(&bundled_assets()[3].1);
    let cam = scene.camera;
    let camera_from_world = cam.world_from_camera.inverse();
    let tan_half = (0.5 * cam.yfov).tan();
    let mut emitters = 0;
    for t in &scene.triangles {
        if scene.materials[t.material as usize].emission == Vec3::ZERO {
            continue;
        }
        emitters += 1;
        for p in t.positions {
            let c = camera_from_world.transform_point3(p);
            // Camera space: -Z forward, +Y up; above the frustum when y / -z > tan(yfov / 2).
            assert!(
                -c.z > 0.0 && c.y / -c.z > tan_half,
                "emitter vertex {p} is in view"
            );
        }
    }
    assert_eq!(emitters, 800);
}
