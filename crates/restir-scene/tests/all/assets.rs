//! The bundled assets: they equal what the generator produces now, they are small, they load
//! without warnings, and their lights expose the image reasonably.

use crate::common;

use std::path::{Path, PathBuf};

use glam::Vec3;
use restir_scene::generate::{bundled_assets, write_bundled_assets, CornellLights};
use restir_scene::lights::{luminance, LightSource, LightTable};
use restir_scene::{load_path, load_slice, Scene, Triangle};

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
            "many-lights.gltf",
            "city.gltf",
            "sphere-grid.gltf"
        ]
    );
    // Nothing but the six files (no temporaries left behind).
    assert_eq!(
        std::fs::read_dir(dir.path().join("assets"))
            .unwrap()
            .count(),
        6
    );
    for (path, (_, text)) in written.iter().zip(bundled_assets()) {
        assert_eq!(std::fs::read_to_string(path).unwrap(), text);
    }
}

fn load_asset(text: &str) -> Scene {
    load_slice(text.as_bytes(), None).expect("bundled asset loads from memory")
}

/// What a bundled asset must be: (its emissive triangles, less than this many bytes).
/// The city has its own test of its light count.
fn expected(name: &str) -> (Option<usize>, usize) {
    match name {
        "cornell-box.gltf" => (Some(2), 512 * 1024),
        "cornell-box-4.gltf" => (Some(8), 512 * 1024),
        "cornell-box-13.gltf" => (Some(26), 512 * 1024),
        "many-lights.gltf" => (Some(800), 512 * 1024),
        "city.gltf" => (None, 1024 * 1024),
        // 2 emissive quads and a point light.
        "sphere-grid.gltf" => (Some(5), 128 * 1024),
        _ => panic!("no expectations for {name}"),
    }
}

#[test]
fn assets_are_small_and_load_cleanly_with_one_sided_emitters() {
    for (name, text) in bundled_assets() {
        let (emissive, max_bytes) = expected(name);
        assert!(text.len() < max_bytes, "{name} is {} bytes", text.len());
        let scene = load_asset(&text);
        assert!(scene.warnings.is_empty(), "{name}: {:?}", scene.warnings);
        assert!(!scene.camera_is_default, "{name} has no camera");
        let table = LightTable::build(&scene);
        if let Some(emissive) = emissive {
            assert_eq!(table.len(), emissive, "{name}");
        }
        assert!(table.alias.is_some());
        // The camera must be able to see lights facing it or what they light: every emitter
        // faces down (-y) or, for the stage's wall lights, +z; the city's also face up
        // (uplights) and across the street (+-x), none away from the camera (-z).
        let mut facing = vec![Vec3::NEG_Y, Vec3::Z];
        if name == "city.gltf" {
            facing.extend([Vec3::Y, Vec3::X, Vec3::NEG_X]);
        }
        let sphere_grid = name == "sphere-grid.gltf";
        for source in &table.sources {
            let LightSource::Triangle { triangle } = *source else {
                assert!(sphere_grid, "{name}: unexpected punctual light");
                continue;
            };
            let t = &scene.triangles[triangle as usize];
            let m = &scene.materials[t.material as usize];
            assert!(!m.double_sided, "{name}: emitters are one-sided");
            let n = t.geometric_normal();
            if sphere_grid {
                // Tilted towards the grid (at the origin), which lies in front of them.
                assert!(n.dot(-t.positions[0]) > 0.0, "{name}: emitter normal {n}");
            } else {
                assert!(
                    facing.iter().any(|f| (n - *f).length() < 1e-5),
                    "{name}: emitter normal {n}"
                );
            }
        }
        // Reflectors are pure Lambert (the sphere grid's spheres excepted: its own test).
        for m in scene.materials.iter() {
            if sphere_grid && !matches!(m.name.as_deref(), Some("floor" | "wall")) {
                continue;
            }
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

fn city_text() -> String {
    bundled_assets()
        .into_iter()
        .find(|(name, _)| *name == "city.gltf")
        .expect("the city is bundled")
        .1
}

/// Distance along the ray `o + t d` (t in (1e-4, t_max)) to triangle `t`, if it hits
/// (Moller-Trumbore, both sides).
fn hit(t: &Triangle, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
    let [p0, p1, p2] = t.positions;
    let (e1, e2) = (p1 - p0, p2 - p0);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = o - p0;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let dist = e2.dot(q) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && dist > 1e-4 && dist < t_max).then_some(dist)
}

/// The nearest hit of the ray among `triangles` (each with its bounding box, to skip the
/// ones off the segment's box quickly): (distance, index).
fn first_hit(
    triangles: &[(Triangle, Vec3, Vec3)],
    o: Vec3,
    d: Vec3,
    t_max: f32,
) -> Option<(f32, usize)> {
    let (lo, hi) = (o.min(o + d * t_max), o.max(o + d * t_max));
    let mut best: Option<(f32, usize)> = None;
    for (i, (t, min, max)) in triangles.iter().enumerate() {
        if min.cmpgt(hi).any() || max.cmplt(lo).any() {
            continue;
        }
        let limit = best.map_or(t_max, |b| b.0);
        if let Some(dist) = hit(t, o, d, limit) {
            best = Some((dist, i));
        }
    }
    best
}

fn with_bounds(triangles: impl Iterator<Item = Triangle>) -> Vec<(Triangle, Vec3, Vec3)> {
    triangles
        .map(|t| {
            let [a, b, c] = t.positions;
            (t, a.min(b).min(c), a.max(b).max(c))
        })
        .collect()
}

fn is_emitter(scene: &Scene, t: &Triangle) -> bool {
    scene.materials[t.material as usize].emission != Vec3::ZERO
}

/// The non-emissive triangles, with their bounds.
fn occluders(scene: &Scene) -> Vec<(Triangle, Vec3, Vec3)> {
    let reflectors = scene.triangles.iter().filter(|t| !is_emitter(scene, t));
    with_bounds(reflectors.copied())
}

fn centroid(t: &Triangle) -> Vec3 {
    (t.positions[0] + t.positions[1] + t.positions[2]) / 3.0
}

/// Over 10k emissive triangles of varied colour and power (a power-proportional pmf
/// matters), each a lamp mounted on a surface: 3 cm behind every emitter, against its
/// normal, is a wall, the kerb, the sidewalk or a lamp housing. Buildings, posts, cars and
/// the like are there to cast shadows; the total stays far from a million triangles.
#[test]
fn city_has_many_varied_lamps_mounted_on_surfaces_among_occluders() {
    let scene = load_asset(&city_text());
    let table = LightTable::build(&scene);
    eprintln!(
        "city: {} triangles, {} emissive, {} materials",
        scene.triangles.len(),
        table.len(),
        scene.materials.len()
    );
    assert!(table.len() >= 10_000, "{} emissive triangles", table.len());
    assert!(scene.triangles.len() < 100_000, "{}", scene.triangles.len());
    let occluders = occluders(&scene);
    assert!(
        occluders.len() >= 2_000,
        "{} occluder triangles",
        occluders.len()
    );
    // Power: over three decades between the brightest and the dimmest triangle.
    let max = table.power.iter().copied().fold(0.0, f64::max);
    let min = table.power.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(min > 0.0 && max / min > 1000.0, "power from {min} to {max}");
    // Colour: many distinct chromaticities.
    let mut colours: Vec<[u32; 3]> = scene
        .materials
        .iter()
        .filter(|m| m.emission != Vec3::ZERO)
        .map(|m| {
            (m.emission / m.emission.max_element() * 100.0)
                .round()
                .as_uvec3()
                .to_array()
        })
        .collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() >= 40, "{} emitter colours", colours.len());
    for source in &table.sources {
        let LightSource::Triangle { triangle } = *source else {
            panic!("unexpected punctual light");
        };
        let t = &scene.triangles[triangle as usize];
        let centroid = centroid(t);
        let n = t.geometric_normal();
        assert!(
            first_hit(&occluders, centroid, -n, 0.03).is_some(),
            "the emitter at {centroid} (facing {n}) is mounted on nothing"
        );
    }
}

/// From the camera, most of the image is geometry (little sky), and the occluders matter:
/// a good share of the points the camera sees (about a fifth) are in the shadow of a street
/// lamp that faces them.
#[test]
fn city_view_is_mostly_geometry_with_street_lamp_shadows() {
    let scene = load_asset(&city_text());
    let all = with_bounds(scene.triangles.iter().copied());
    let occluders = occluders(&scene);
    // One point per street lamp: the centroid of its first triangle.
    let lamps: Vec<(Vec3, Vec3)> = scene
        .triangles
        .iter()
        .filter(|t| {
            let m = &scene.materials[t.material as usize];
            m.name
                .as_deref()
                .is_some_and(|n| n.starts_with("street_lamp"))
        })
        .step_by(2)
        .map(|t| (centroid(t), t.geometric_normal()))
        .collect();
    assert!(lamps.len() >= 20, "{} street lamps", lamps.len());
    let cam = scene.camera;
    let tan_half = (0.5 * cam.yfov).tan();
    const N: usize = 16;
    let (mut hits, mut lit, mut shadowed) = (0, 0, 0);
    for j in 0..N {
        for i in 0..N {
            let (sx, sy) = (
                (i as f32 + 0.5) / N as f32 * 2.0 - 1.0,
                1.0 - (j as f32 + 0.5) / N as f32 * 2.0,
            );
            let dir = cam
                .world_from_camera
                .transform_vector3(Vec3::new(sx * tan_half, sy * tan_half, -1.0))
                .normalize();
            let Some((dist, k)) = first_hit(&all, cam.position(), dir, 1000.0) else {
                continue;
            };
            hits += 1;
            let t = &all[k].0;
            if is_emitter(&scene, t) {
                continue;
            }
            let n = t.geometric_normal();
            let x = cam.position() + dir * dist + n * 1e-3;
            let (mut sees, mut blocked) = (false, false);
            for &(y, ny) in &lamps {
                let d = y - x;
                if n.dot(d) <= 0.0 || ny.dot(d) >= 0.0 {
                    continue;
                }
                let len = d.length();
                if first_hit(&occluders, x, d / len, len - 0.02).is_some() {
                    blocked = true;
                } else {
                    sees = true;
                }
            }
            lit += sees as usize;
            shadowed += blocked as usize;
        }
    }
    eprintln!("city view: {hits} of {} rays hit, {lit} see a street lamp, {shadowed} are in the shadow of one", N * N);
    assert!(
        hits >= N * N * 3 / 4,
        "{hits} of {} camera rays hit the scene",
        N * N
    );
    assert!(lit >= hits / 2, "{lit} of {hits} points see a street lamp");
    assert!(
        shadowed >= hits / 7,
        "{shadowed} of {hits} points are shadowed from a street lamp"
    );
}

/// The road's direct radiance (unshadowed, albedo 0.3) is about 0.1-0.6 along the street in
/// the camera's view: the image is neither black nor blown out under the ACES preview.
#[test]
fn city_road_is_exposed_reasonably() {
    let scene = load_asset(&city_text());
    for z in [25.0, 0.0, -30.0, -70.0, -120.0] {
        for x in [-3.0, 0.0, 2.5] {
            let p = Vec3::new(x, 0.0, z);
            let l = luminance(direct_radiance(&scene, p, Vec3::Y, Vec3::splat(0.3)));
            eprintln!("city road at {p}: {l:.3}");
            assert!((0.1..=0.6).contains(&l), "city road at {p}: {l}");
        }
    }
}

#[test]
fn sphere_grid_has_the_roughness_metallic_grid_smooth_spheres_and_lights_out_of_view() {
    use restir_scene::generate::{
        SPHERE_GRID_DIELECTRIC, SPHERE_GRID_GOLD, SPHERE_GRID_ROUGHNESS,
        SPHERE_GRID_SPHERE_TRIANGLES,
    };
    let text = &bundled_assets()[5].1;
    let scene = load_asset(text);
    let spheres: Vec<_> = scene
        .materials
        .iter()
        .enumerate()
        .filter(|(_, m)| m.name.as_deref().is_some_and(|n| n.contains("roughness")))
        .collect();
    assert_eq!(spheres.len(), 12);
    for (k, (index, m)) in spheres.iter().enumerate() {
        let (row, col) = (k / 6, k % 6);
        assert_eq!(m.roughness, SPHERE_GRID_ROUGHNESS[col], "{m:?}");
        assert_eq!(m.metallic, row as f32, "{m:?}");
        assert_eq!(m.specular_factor, 1.0, "specularFactor absent: {m:?}");
        let base = if row == 0 {
            SPHERE_GRID_DIELECTRIC
        } else {
            SPHERE_GRID_GOLD
        };
        assert_eq!(m.base_color, base.extend(1.0));
        assert_eq!(m.emission, Vec3::ZERO);
        let triangles: Vec<&Triangle> = scene
            .triangles
            .iter()
            .filter(|t| t.material as usize == *index)
            .collect();
        assert_eq!(triangles.len(), SPHERE_GRID_SPHERE_TRIANGLES);
        // Smooth: the shading normals are the sphere's (radial), not the facets'.
        let centre = Vec3::new(-2.5 + col as f32, 1.5 - row as f32, 0.0);
        for t in triangles {
            for (p, n) in t.positions.iter().zip(t.normals) {
                assert!(((*p - centre).length() - 0.4).abs() < 1e-4);
                assert!(((*p - centre).normalize() - n).length() < 1e-3, "{n}");
            }
        }
    }
    // Every sphere in view of a 4:3 image, every emitter out of it.
    let camera = scene.camera;
    let tan_y = (0.5 * camera.yfov).tan();
    let in_view = |p: Vec3| {
        let d = p - camera.position();
        let z = d.dot(camera.forward());
        z > 0.0
            && d.dot(camera.right()).abs() < z * tan_y * 4.0 / 3.0
            && d.dot(camera.up()).abs() < z * tan_y
    };
    for k in 0..12 {
        let c = Vec3::new(-2.5 + (k % 6) as f32, 1.5 - (k / 6) as f32, 0.0);
        for o in [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y] {
            assert!(in_view(c + 0.4 * o), "sphere {k}");
        }
    }
    let table = LightTable::build(&scene);
    let mut punctual = 0;
    for source in &table.sources {
        match *source {
            LightSource::Triangle { triangle } => {
                let t = &scene.triangles[triangle as usize];
                assert!(t.positions.iter().all(|&p| !in_view(p)), "{t:?}");
            }
            LightSource::Punctual { .. } => punctual += 1,
            LightSource::Environment => panic!("the asset has no environment"),
        }
    }
    assert_eq!(punctual, 1);
}
