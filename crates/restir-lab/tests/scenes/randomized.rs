//! The randomised test scenes (`restir_lab::scenes::test_scene`): every kind and seeds
//! 0..=8 load without warnings, are exactly Lambertian, are deterministic, stay small, face
//! their emitters the way their kind lights, and leave no emitter-receiver gap below what a
//! float32 renderer resolves. Feature coverage is in `coverage.rs`, exposure in
//! `exposure.rs`.

use std::collections::{HashMap, HashSet};

use crate::common::{emissive_count, gaps_below_floor, local_floor, of_kind, quad_scene, scenes};
use glam::{DVec3, Vec3};
use restir_lab::scenes::{test_scene, TestSceneKind, CITY_EMISSIVE_BUDGET, GAP_PRECISION};
use restir_scene::lights::LightTable;
use restir_scene::{load_slice, Triangle};

#[test]
fn kinds_have_names_that_parse_back() {
    for kind in TestSceneKind::ALL {
        assert_eq!(kind.name().parse::<TestSceneKind>(), Ok(kind));
        assert_eq!(kind.to_string(), kind.name());
        assert!(!kind.description().is_empty());
    }
    let err = "Room".parse::<TestSceneKind>().unwrap_err();
    assert!(err.to_string().contains("city, room, mixed"), "{err}");
}

#[test]
fn every_scene_loads_without_warnings_with_a_camera_lights_and_a_small_size() {
    for g in scenes() {
        let s = &g.scene;
        assert!(s.warnings.is_empty(), "{}: {:?}", g.label(), s.warnings);
        assert!(!s.camera_is_default, "{}: no camera", g.label());
        let table = LightTable::build(s);
        assert!(table.alias.is_some(), "{}: nothing to sample", g.label());
        let emissive = emissive_count(s);
        let limit = match g.kind {
            TestSceneKind::City => CITY_EMISSIVE_BUDGET,
            _ => 3000,
        };
        assert!(
            (100..=30_000).contains(&s.triangles.len()) && emissive <= limit && emissive > 0,
            "{}: {} triangles, {emissive} emissive",
            g.label(),
            s.triangles.len()
        );
        assert!(
            g.text.len() < 4 << 20,
            "{}: {} bytes",
            g.label(),
            g.text.len()
        );
    }
}

#[test]
fn every_material_is_exactly_lambertian_and_every_emitter_one_sided() {
    for g in scenes() {
        for m in &g.scene.materials {
            assert_eq!(
                (m.metallic, m.specular_factor),
                (0.0, 0.0),
                "{}: {:?}",
                g.label(),
                m.name
            );
            if m.emission != Vec3::ZERO {
                assert!(
                    !m.double_sided,
                    "{}: two-sided emitter {:?}",
                    g.label(),
                    m.name
                );
            }
        }
        // In the file too: every primitive names a material (the default one is metallic),
        // and every material writes metallic 0 and specularFactor 0.
        for m in g.json["materials"].as_array().unwrap() {
            let metallic = m["pbrMetallicRoughness"]["metallicFactor"].as_f64();
            let specular = m["extensions"]["KHR_materials_specular"]["specularFactor"].as_f64();
            assert_eq!((metallic, specular), (Some(0.0), Some(0.0)), "{m}");
        }
        for mesh in g.json["meshes"].as_array().unwrap() {
            for p in mesh["primitives"].as_array().unwrap() {
                assert!(p["material"].is_u64(), "{}: {p}", g.label());
            }
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_seeds_differ() {
    let mut texts = HashSet::new();
    for g in scenes() {
        assert_eq!(
            test_scene(g.kind, g.seed).to_gltf_embedded(),
            g.text,
            "{}",
            g.label()
        );
        assert!(
            texts.insert(g.text.as_str()),
            "{} repeats a scene",
            g.label()
        );
    }
    // Large seeds (both halves of the u64 matter) load as cleanly.
    for kind in TestSceneKind::ALL {
        let a = test_scene(kind, 1 << 40).to_gltf_embedded();
        let b = test_scene(kind, (1 << 40) + 1).to_gltf_embedded();
        let c = test_scene(kind, u64::MAX).to_gltf_embedded();
        assert!(a != b && b != c && a != c, "{kind}");
        for text in [a, b, c] {
            let scene = load_slice(text.as_bytes(), None).unwrap();
            assert!(scene.warnings.is_empty(), "{kind}: {:?}", scene.warnings);
        }
    }
}

// ---- Gaps: none below the float32 precision floor ----

/// No emitter is closer to a receiver than GAP_PRECISION x (1 + the largest world coordinate
/// where it is) without touching it, at any angle (faces, fins, lamp heads): float32
/// renderers (restir's 256-ulp ray offsets, Mitsuba 3's 8.9e-5 (1 + |p|)) resolve every gap.
#[test]
fn no_emitter_receiver_gap_is_below_the_precision_floor() {
    let mut report = Vec::new();
    for g in scenes() {
        let mut bad = gaps_below_floor(&g.scene);
        bad.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((ratio, what)) = bad.first() {
            report.push(format!(
                "{}: {} pairs below the floor, the closest at {ratio:.3} of it: {what}",
                g.label(),
                bad.len()
            ));
        }
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
}

/// The check itself, on hand-made quads 500 units from the origin (floor about 0.25): a
/// planted gap below the floor fails it, parallel or perpendicular, next to a contact with
/// another surface, at the origin too; gaps at or above the floor, and touching emitters
/// (whose triangles pass just over the receiver's other triangle), pass.
#[test]
fn the_gap_check_catches_a_planted_gap_below_the_floor() {
    let o = Vec3::new(500.0, 20.0, -300.0);
    let floor = local_floor(&[DVec3::new(500.5, 20.0, -300.5); 3]) as f32;
    assert!((floor - GAP_PRECISION * 501.5).abs() < 1e-6, "{floor}");
    // A 4 x 4 receiver facing up (two triangles, split along x = z).
    let receiver = |o: Vec3| {
        [(-2.0, -2.0), (-2.0, 2.0), (2.0, 2.0), (2.0, -2.0)].map(|(x, z)| o + Vec3::new(x, 0.0, z))
    };
    // A 1 x 1 quad facing down, `gap` above the receiver.
    let facing = |o: Vec3, gap: f32| {
        [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)].map(|(x, z)| o + Vec3::new(x, gap, z))
    };
    // A 1 x 1 fin standing on its edge, `gap` above the receiver, facing +x.
    let fin = |o: Vec3, gap: f32| {
        [(-0.5, 0.0), (0.5, 0.0), (0.5, 1.0), (-0.5, 1.0)]
            .map(|(z, y)| o + Vec3::new(0.0, gap + y, -z))
    };
    // A wall across x, 0.6 along it (the fin below stands parallel to it).
    let wall =
        [(-2.0, 0.0), (-2.0, 2.0), (2.0, 2.0), (2.0, 0.0)].map(|(z, y)| o + Vec3::new(0.6, y, z));
    let below = |r: &[[Vec3; 4]], e: [Vec3; 4]| gaps_below_floor(&quad_scene(r, &[e])).len();
    assert!(
        below(&[receiver(o)], facing(o, 0.5 * floor)) > 0,
        "a planted gap passed"
    );
    assert!(
        below(&[receiver(o)], fin(o, 0.3 * floor)) > 0,
        "a planted fin gap passed"
    );
    assert_eq!(below(&[receiver(o)], facing(o, 1.05 * floor)), 0);
    assert_eq!(below(&[receiver(o)], fin(o, 2.0 * floor)), 0);
    assert_eq!(
        below(&[receiver(o)], fin(o, 0.0)),
        0,
        "a touching fin failed"
    );
    // Its triangle with one vertex on the floor passes over the other floor triangle 0.05
    // up: the wedge next to the contact, not a gap.
    let wedge = fin(o + Vec3::X * 0.45, 0.0);
    assert_eq!(
        below(&[receiver(o)], wedge),
        0,
        "a touching fin's wedge failed"
    );
    // Touching the floor, but a planted gap from the wall.
    let near_wall = fin(o + Vec3::X * (0.6 - 0.5 * floor), 0.0);
    assert!(
        below(&[receiver(o), wall], near_wall) > 0,
        "a gap next to a contact passed"
    );
    // At the origin the floor is GAP_PRECISION x 1.5: 1e-4 is below it, 1e-3 above.
    let origin = [receiver(Vec3::ZERO)];
    assert!(below(&origin, facing(Vec3::ZERO, 1e-4)) > 0);
    assert_eq!(below(&origin, facing(Vec3::ZERO, 1e-3)), 0);
}

/// Each emitter faces what it is meant to light, whatever the mirroring and the world
/// rotation: lamps and downlights face down, uplights up, wall-mounted quads horizontally.
#[test]
fn emitters_face_the_way_their_kind_lights() {
    let mut checked: HashMap<TestSceneKind, usize> = HashMap::new();
    for g in scenes() {
        let s = &g.scene;
        let name = |t: &Triangle| s.materials[t.material as usize].name.clone().unwrap();
        // World up: the mean of the ground's or floor's faces that face roughly up.
        let up = s
            .triangles
            .iter()
            .filter(|t| name(t).starts_with("ground") || name(t).starts_with("floor"))
            .map(|t| t.geometric_normal())
            .filter(|n| n.dot(s.camera.up()) > 0.5)
            .sum::<Vec3>()
            .normalize();
        for t in &s.triangles {
            let kind = name(t);
            let kind = kind.rsplit_once('_').map_or(kind.as_str(), |k| k.0);
            let c = t.geometric_normal().dot(up);
            let ok = match kind {
                "street_lamp" | "downlight" => c < -0.99,
                "uplight" => c > 0.99,
                "window" | "shop" | "sign" | "washer" | "panel" | "standing" | "fin" => {
                    c.abs() < 1e-3
                }
                _ => continue,
            };
            assert!(
                ok,
                "{}: a {kind} emitter ({}) faces {c} up",
                g.label(),
                name(t)
            );
            *checked.entry(g.kind).or_default() += 1;
        }
    }
    for kind in TestSceneKind::ALL {
        assert!(
            checked.get(&kind).copied().unwrap_or(0) > 100,
            "{kind}: {checked:?}"
        );
    }
}

#[test]
fn city_window_density_varies_with_the_seed() {
    let counts: Vec<usize> = of_kind(TestSceneKind::City)
        .map(|g| emissive_count(&g.scene))
        .collect();
    let (lo, hi) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
    assert!(hi >= 5 * lo && hi >= 3000, "emissive triangles {counts:?}");
}
