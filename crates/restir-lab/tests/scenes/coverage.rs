//! Feature coverage of the randomised test scenes: seeds 0..=8 of every kind have every
//! feature the generator promises (mirroring, non-uniform scales, shared meshes, emitters
//! with and without NORMAL, textures, thin emissive boxes, punctual lights; emitters at the
//! smallest gap the placement allows, touching and grazing receivers; far from the origin,
//! at sizes 100x apart), checked on the glTF JSON and on the loaded scene, not on the
//! generator's word.

use std::collections::{HashMap, HashSet};

use crate::common::{near_pairs, of_kind, precision_floor, quad_scene, scenes};
use glam::{DMat3, DVec3, Vec3};
use restir_lab::scenes::{TestSceneKind, GAP_PRECISION};
use restir_scene::Scene;
use serde_json::Value;

// ---- Feature coverage, read from the glTF JSON ----

/// A node's local 3x3 and translation (f64, from its `matrix`; identity without one).
fn local_matrix(node: &Value) -> (DMat3, DVec3) {
    match node["matrix"].as_array() {
        Some(m) => {
            let m: Vec<f64> = m.iter().map(|x| x.as_f64().unwrap()).collect();
            let col = |c: usize| DVec3::new(m[4 * c], m[4 * c + 1], m[4 * c + 2]);
            (DMat3::from_cols(col(0), col(1), col(2)), col(3))
        }
        None => (DMat3::IDENTITY, DVec3::ZERO),
    }
}

/// What the JSON says about one scene.
#[derive(Default, Debug)]
struct FileFeatures {
    mirrored: bool,
    non_uniform: bool,
    rotated: bool,
    /// A mesh node at depth >= 2 below a scene root.
    nested: bool,
    shared_mesh: bool,
    shared_emitter_mesh: bool,
    emitter_with_normal: bool,
    emitter_without_normal: bool,
    emissive_texture: bool,
    base_color_texture: bool,
    emissive_strength: bool,
    double_sided: bool,
    single_sided: bool,
    /// An emissive unit cube scaled by its node to a thin box (thinnest side / longest <=
    /// 0.1).
    thin_emissive_box: bool,
    point: bool,
    spot: bool,
    directional: bool,
}

fn file_features(json: &Value) -> FileFeatures {
    let mut f = FileFeatures::default();
    let nodes = json["nodes"].as_array().unwrap();
    let meshes = json["meshes"].as_array().unwrap();
    let materials = json["materials"].as_array().unwrap();
    let accessors = json["accessors"].as_array().unwrap();
    let emissive = |m: &Value| materials[m.as_u64().unwrap() as usize]["emissiveFactor"].is_array();
    let mut used_materials = HashSet::new();
    let mut mesh_users: HashMap<u64, usize> = HashMap::new();
    // Depth-first from the scene's roots, with world linear parts.
    let roots = json["scenes"][0]["nodes"].as_array().unwrap();
    let mut stack: Vec<(u64, DMat3, usize)> = roots
        .iter()
        .map(|r| (r.as_u64().unwrap(), DMat3::IDENTITY, 0))
        .collect();
    while let Some((n, parent, depth)) = stack.pop() {
        let node = &nodes[n as usize];
        let (local, _) = local_matrix(node);
        let world = parent * local;
        if let Some(mesh) = node["mesh"].as_u64() {
            *mesh_users.entry(mesh).or_default() += 1;
            f.mirrored |= world.determinant() < 0.0;
            let lengths = [
                local.x_axis.length(),
                local.y_axis.length(),
                local.z_axis.length(),
            ];
            let (lo, hi) = (
                lengths.iter().cloned().fold(f64::INFINITY, f64::min),
                lengths.iter().cloned().fold(0.0, f64::max),
            );
            f.non_uniform |= hi > 2.0 * lo;
            // A rotation in the node's own matrix that is not about the axes.
            let r = DMat3::from_cols(
                local.x_axis / lengths[0],
                local.y_axis / lengths[1],
                local.z_axis / lengths[2],
            );
            let off = [
                r.x_axis.y, r.x_axis.z, r.y_axis.x, r.y_axis.z, r.z_axis.x, r.z_axis.y,
            ];
            f.rotated |= off.iter().any(|x| x.abs() > 0.1 && x.abs() < 0.9);
            f.nested |= depth >= 2;
            let wl = [
                world.x_axis.length(),
                world.y_axis.length(),
                world.z_axis.length(),
            ];
            let (wlo, whi) = (
                wl.iter().cloned().fold(f64::INFINITY, f64::min),
                wl.iter().cloned().fold(0.0, f64::max),
            );
            for p in meshes[mesh as usize]["primitives"].as_array().unwrap() {
                used_materials.insert(p["material"].as_u64().unwrap());
                if !emissive(&p["material"]) {
                    continue;
                }
                if p["attributes"]["NORMAL"].is_u64() {
                    f.emitter_with_normal = true;
                } else {
                    f.emitter_without_normal = true;
                }
                let count = |a: &Value| accessors[a.as_u64().unwrap() as usize]["count"].as_u64();
                let cube = count(&p["attributes"]["POSITION"]) == Some(8)
                    && count(&p["indices"]) == Some(36);
                f.thin_emissive_box |= cube && wlo <= 0.1 * whi;
            }
        }
        if let Some(light) = node["extensions"]["KHR_lights_punctual"]["light"].as_u64() {
            let lights = &json["extensions"]["KHR_lights_punctual"]["lights"];
            match lights[light as usize]["type"].as_str().unwrap() {
                "point" => f.point = true,
                "spot" => f.spot = true,
                _ => f.directional = true,
            }
        }
        for c in node["children"].as_array().into_iter().flatten() {
            stack.push((c.as_u64().unwrap(), world, depth + 1));
        }
    }
    f.shared_mesh = mesh_users.values().any(|&n| n >= 2);
    f.shared_emitter_mesh = mesh_users.iter().any(|(&mesh, &n)| {
        n >= 2
            && meshes[mesh as usize]["primitives"]
                .as_array()
                .unwrap()
                .iter()
                .any(|p| emissive(&p["material"]))
    });
    for &m in &used_materials {
        let m = &materials[m as usize];
        let emits = m["emissiveFactor"].is_array();
        f.emissive_texture |= emits && m["emissiveTexture"].is_object();
        f.base_color_texture |= !emits && m["pbrMetallicRoughness"]["baseColorTexture"].is_object();
        let strength = &m["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"];
        f.emissive_strength |= strength.as_f64().is_some_and(|s| s != 1.0);
        if !emits {
            if m["doubleSided"] == true {
                f.double_sided = true;
            } else {
                f.single_sided = true;
            }
        }
    }
    f
}

// ---- Feature coverage, read from the loaded scene ----

/// How far above the scene's [`precision_floor`] a gap may be and still count as at the
/// floor: the generator raises gaps to GAP_PRECISION x (1 + offset + scale x the radius it
/// gives the scene), its bound on |p|, which the scene's actual max |p| may fall short of.
const AT_FLOOR: f64 = 1.25;

/// How emitters sit against receivers in the loaded scene.
#[derive(Default, Debug)]
struct ProximityFeatures {
    /// An emitter parallel to a receiver, not touching it, every vertex within the larger of
    /// 1.02% of its longest edge and [`AT_FLOOR`] x the scene's [`precision_floor`]: at the
    /// smallest gap the placement allows.
    smallest_gap: bool,
    /// An emitter with two vertices on a receiver (an edge on the floor, a face on it).
    touching: bool,
    /// An emitter at most 5% of its size from a receiver it is nearly perpendicular to,
    /// which lies in front of it (grazing on both sides), not touching.
    grazing: bool,
    /// Like `grazing`, touching allowed.
    grazing_or_touching: bool,
}

fn proximity_features(scene: &Scene) -> ProximityFeatures {
    let mut f = ProximityFeatures::default();
    let at_floor = AT_FLOOR * precision_floor(scene);
    let smallest = |size: f64| (0.0102 * size).max(at_floor);
    near_pairs(
        scene,
        |size, _| smallest(size).max(0.05 * size),
        |pairs| {
            for pair in pairs {
                let (q, ne) = (pair.receiver, pair.emitter_normal);
                let (min, touch) = (pair.min_vertex_distance(), pair.touch_tolerance());
                let on = pair
                    .vertex_distances
                    .iter()
                    .filter(|&&d| d <= touch)
                    .count();
                let parallel = ne.dot(pair.receiver_normal).abs() > 0.999;
                if parallel && min > touch && pair.max_vertex_distance() <= smallest(pair.size) {
                    f.smallest_gap = true;
                }
                if on >= 2 {
                    f.touching = true;
                }
                // Perpendicular-ish, near, and the receiver's centroid in front of the emitter.
                let centroid = (q[0] + q[1] + q[2]) / 3.0;
                let ahead = (centroid - pair.emitter[0]).dot(ne) > 0.0;
                let grazing_angle = ne.dot(pair.receiver_normal).abs() < 0.5;
                if grazing_angle && min <= 0.05 * pair.size && ahead {
                    f.grazing_or_touching = true;
                    f.grazing |= min > touch;
                }
            }
        },
    );
    f
}

/// The smallest-gap detector on a hand-made pair ~590 units from the origin, where the
/// floor (about 0.29) is far above 1% of a 1 x 1 emitter: a gap at the floor counts, one of
/// 3 floors does not; near the origin (floor 0.002) 1% counts, 3% does not.
#[test]
fn the_smallest_gap_is_the_floor_far_from_the_origin_and_1_percent_near_it() {
    let quads = |o: Vec3, gap: f32| {
        let receiver = [(-2.0, -2.0), (-2.0, 2.0), (2.0, 2.0), (2.0, -2.0)]
            .map(|(x, z)| o + Vec3::new(x, 0.0, z));
        let emitter = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
            .map(|(x, z)| o + Vec3::new(x, gap, z));
        proximity_features(&quad_scene(&[receiver], &[emitter])).smallest_gap
    };
    let o = Vec3::new(500.0, 20.0, -300.0);
    // The farthest vertex: a corner of the receiver.
    let floor = GAP_PRECISION * (1.0 + Vec3::new(502.0, 20.0, -302.0).length());
    assert!(quads(o, floor), "a gap at the floor");
    assert!(quads(o, 1.2 * floor), "a gap just above the floor");
    assert!(!quads(o, 3.0 * floor), "a gap of 3 floors");
    assert!(quads(Vec3::ZERO, 0.01), "1% of the emitter near the origin");
    assert!(
        !quads(Vec3::ZERO, 0.03),
        "3% of the emitter near the origin"
    );
}

#[test]
fn seeds_0_to_8_cover_every_feature_of_every_kind() {
    let of_kind = |kind| of_kind(kind).filter(|g| g.seed <= 8);
    let scenes = || scenes().iter().filter(|g| g.seed <= 8);
    for kind in TestSceneKind::ALL {
        let files: Vec<FileFeatures> = of_kind(kind).map(|g| file_features(&g.json)).collect();
        let near: Vec<ProximityFeatures> = of_kind(kind)
            .map(|g| proximity_features(&g.scene))
            .collect();
        let any = |what: &str, f: &dyn Fn(&FileFeatures) -> bool| {
            assert!(files.iter().any(f), "{kind}: no seed in 0..=8 has {what}");
        };
        any("a mirroring node", &|f| f.mirrored);
        any("a non-uniformly scaled node", &|f| f.non_uniform);
        any("a rotated node", &|f| f.rotated);
        any("nested nodes", &|f| f.nested);
        any("a shared mesh", &|f| f.shared_mesh);
        any("a shared emitter mesh", &|f| f.shared_emitter_mesh);
        any("an emitter with NORMAL", &|f| f.emitter_with_normal);
        any("an emitter without NORMAL", &|f| f.emitter_without_normal);
        any("an emissive texture", &|f| f.emissive_texture);
        any("a base-colour texture", &|f| f.base_color_texture);
        any("an emissive strength other than 1", &|f| {
            f.emissive_strength
        });
        any("a one-sided reflector", &|f| f.single_sided);
        any("a point light", &|f| f.point);
        any("a directional or spot light", &|f| f.directional || f.spot);
        if kind != TestSceneKind::City {
            any("a double-sided reflector", &|f| f.double_sided);
            any("a thin emissive box", &|f| f.thin_emissive_box);
            any("a spot light", &|f| f.spot);
        }
        if kind == TestSceneKind::Room {
            any("a directional light", &|f| f.directional);
        }
        let near_any = |what: &str, f: &dyn Fn(&ProximityFeatures) -> bool| {
            assert!(near.iter().any(f), "{kind}: no seed in 0..=8 has {what}");
        };
        near_any(
            "an emitter at the smallest gap the placement allows (1% of its size or the \
             precision floor)",
            &|f| f.smallest_gap,
        );
        near_any("an emitter touching a receiver", &|f| f.touching);
        near_any("an emitter grazing a nearby receiver", &|f| {
            f.grazing_or_touching
        });
        if kind != TestSceneKind::City {
            near_any("a grazing emitter off the receiver", &|f| f.grazing);
        }
        // Placement: far from the origin, small and large scales. (The city's offset is 0:
        // its radius, over 40 m, leaves the 2% cap no room; scales 30-100 take it far.)
        let centres: Vec<f32> = of_kind(kind)
            .map(|g| g.scene.bounds().center().length())
            .collect();
        assert!(centres.iter().any(|&c| c > 100.0), "{kind}: {centres:?}");
        let sizes: Vec<f32> = of_kind(kind)
            .map(|g| {
                let b = g.scene.bounds();
                (b.max - b.min).length()
            })
            .collect();
        let (lo, hi) = (
            sizes.iter().cloned().fold(f32::INFINITY, f32::min),
            sizes.iter().cloned().fold(0.0, f32::max),
        );
        assert!(hi > 100.0 * lo, "{kind}: scene sizes {sizes:?}");
        // Seed 0 sits at the origin, unscaled.
        let g0 = of_kind(kind).next().unwrap();
        assert!(
            g0.scene.bounds().min.y.abs() < 0.2,
            "{kind} seed 0 is not at the origin"
        );
    }
    // Somewhere the whole scene is more than 100 units from the origin.
    let far = scenes().any(|g| {
        g.scene
            .triangles
            .iter()
            .flat_map(|t| t.positions)
            .all(|p| p.length() > 100.0)
    });
    assert!(far, "no scene lies wholly > 100 units from the origin");
    let sizes: Vec<f32> = scenes()
        .map(|g| (g.scene.bounds().max - g.scene.bounds().min).length())
        .collect();
    assert!(
        sizes.iter().any(|&s| s < 4.0) && sizes.iter().any(|&s| s > 10_000.0),
        "scene sizes {sizes:?}"
    );
}
