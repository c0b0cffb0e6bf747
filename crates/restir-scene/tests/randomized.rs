//! The randomised test scenes (`restir_scene::generate::test_scene`): every kind and seeds
//! 0..=8 load without warnings, are exactly Lambertian, are deterministic, cover every feature
//! they promise (checked on the glTF JSON and on the loaded scene, not on the generator's
//! word), stay small, and are exposed reasonably (a small CPU ray tracer estimates the
//! direct light the camera sees).

use std::collections::{HashMap, HashSet};
use std::sync::OnceLock;

use glam::{DMat3, DVec3, Vec2, Vec3, Vec4Swizzles};
use restir_math::Pcg32;
use restir_scene::generate::{test_scene, TestSceneKind, CITY_EMISSIVE_BUDGET};
use restir_scene::lights::{luminance, sample_bilinear, LightSource, LightTable};
use restir_scene::{load_slice, PunctualKind, Scene, Triangle};
use serde_json::Value;

/// Seeds 0..=8 (what the coverage test is about); `RESTIR_TEST_SEEDS=N` checks seeds 0..N
/// instead (N >= 9), for a wider sweep of the other properties.
fn seeds() -> std::ops::Range<u64> {
    let n = std::env::var("RESTIR_TEST_SEEDS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(9u64);
    0..n.max(9)
}

struct Generated {
    kind: TestSceneKind,
    seed: u64,
    text: String,
    json: Value,
    scene: Scene,
}

impl Generated {
    fn label(&self) -> String {
        format!("{} seed {}", self.kind, self.seed)
    }
}

/// Every kind x seeds 0..=8, generated and loaded once for all tests.
fn scenes() -> &'static [Generated] {
    static SCENES: OnceLock<Vec<Generated>> = OnceLock::new();
    SCENES.get_or_init(|| {
        let mut out = Vec::new();
        for kind in TestSceneKind::ALL {
            for seed in seeds() {
                let text = test_scene(kind, seed).to_gltf_embedded();
                let json: Value = serde_json::from_str(&text).expect("the writer writes JSON");
                let scene = load_slice(text.as_bytes(), None)
                    .unwrap_or_else(|e| panic!("{kind} seed {seed} does not load: {e}"));
                out.push(Generated {
                    kind,
                    seed,
                    text,
                    json,
                    scene,
                });
            }
        }
        out
    })
}

fn of_kind(kind: TestSceneKind) -> impl Iterator<Item = &'static Generated> {
    scenes().iter().filter(move |g| g.kind == kind)
}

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

fn emissive_count(scene: &Scene) -> usize {
    let table = LightTable::build(scene);
    table
        .sources
        .iter()
        .filter(|s| matches!(s, LightSource::Triangle { .. }))
        .count()
}

fn dvec(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// The closest point of triangle `t` to `p` (Ericson, Real-Time Collision Detection 5.1.5).
fn closest_on_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// How emitters sit against receivers in the loaded scene.
#[derive(Default, Debug)]
struct ProximityFeatures {
    /// An emitter parallel to a receiver, at a gap > 0 and <= 1.02% of its longest edge.
    one_percent_gap: bool,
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
    let emits = |t: &Triangle| scene.materials[t.material as usize].emission != Vec3::ZERO;
    let receivers: Vec<([DVec3; 3], DVec3, DVec3, DVec3)> = scene
        .triangles
        .iter()
        .filter(|t| !emits(t))
        .map(|t| {
            let p = t.positions.map(dvec);
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            (p, n, p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]))
        })
        .collect();
    for t in scene.triangles.iter().filter(|t| emits(t)) {
        let p = t.positions.map(dvec);
        let size = (p[1] - p[0])
            .length()
            .max((p[2] - p[1]).length())
            .max((p[0] - p[2]).length());
        let ne = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let reach = 0.05 * size;
        let (lo, hi) = (
            p[0].min(p[1]).min(p[2]) - reach,
            p[0].max(p[1]).max(p[2]) + reach,
        );
        for (q, nr, qlo, qhi) in &receivers {
            if qlo.cmpgt(hi).any() || qhi.cmplt(lo).any() {
                continue;
            }
            let dists: Vec<f64> = p
                .iter()
                .map(|&x| (x - closest_on_triangle(x, *q)).length())
                .collect();
            let min = dists.iter().cloned().fold(f64::INFINITY, f64::min);
            let on = dists.iter().filter(|&&d| d <= 1e-5 * size).count();
            let parallel = ne.dot(*nr).abs() > 0.999;
            if parallel && min > 1e-5 * size && dists.iter().all(|&d| d <= 0.0102 * size) {
                f.one_percent_gap = true;
            }
            if on >= 2 {
                f.touching = true;
            }
            // Perpendicular-ish, near, and the receiver's centroid in front of the emitter.
            let centroid = (q[0] + q[1] + q[2]) / 3.0;
            let ahead = (centroid - p[0]).dot(ne) > 0.0;
            if ne.dot(*nr).abs() < 0.5 && min <= reach && ahead {
                f.grazing_or_touching = true;
                f.grazing |= min > 1e-5 * size;
            }
        }
    }
    f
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
        near_any("an emitter within 1% of its size of a receiver", &|f| {
            f.one_percent_gap
        });
        near_any("an emitter touching a receiver", &|f| f.touching);
        near_any("an emitter grazing a nearby receiver", &|f| {
            f.grazing_or_touching
        });
        if kind != TestSceneKind::City {
            near_any("a grazing emitter off the receiver", &|f| f.grazing);
        }
        // Placement: far from the origin, small and large scales.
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

// ---- A small CPU ray tracer: direct light seen from the camera ----

/// A binary BVH over triangles (median split), for the exposure test.
struct Bvh {
    nodes: Vec<BvhNode>,
    order: Vec<u32>,
}

struct BvhNode {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first index into `order` and count; inner: left child, 0.
    first: u32,
    count: u32,
    right: u32,
}

impl Bvh {
    fn new(triangles: &[Triangle]) -> Bvh {
        let mut bvh = Bvh {
            nodes: Vec::new(),
            order: (0..triangles.len() as u32).collect(),
        };
        let centroids: Vec<Vec3> = triangles
            .iter()
            .map(|t| (t.positions[0] + t.positions[1] + t.positions[2]) / 3.0)
            .collect();
        bvh.build(triangles, &centroids, 0, triangles.len());
        bvh
    }

    fn build(&mut self, tris: &[Triangle], centroids: &[Vec3], start: usize, end: usize) -> u32 {
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        let (mut clo, mut chi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for &i in &self.order[start..end] {
            for p in tris[i as usize].positions {
                lo = lo.min(p);
                hi = hi.max(p);
            }
            clo = clo.min(centroids[i as usize]);
            chi = chi.max(centroids[i as usize]);
        }
        let index = self.nodes.len() as u32;
        self.nodes.push(BvhNode {
            lo,
            hi,
            first: start as u32,
            count: (end - start) as u32,
            right: 0,
        });
        let extent = chi - clo;
        if end - start <= 4 || extent.max_element() <= 0.0 {
            return index;
        }
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = (start + end) / 2;
        self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
        });
        let left = self.build(tris, centroids, start, mid);
        let right = self.build(tris, centroids, mid, end);
        let node = &mut self.nodes[index as usize];
        node.first = left;
        node.count = 0;
        node.right = right;
        index
    }

    /// The closest hit (triangle, t, barycentrics) within (0, t_max), skipping `skip`.
    fn hit(
        &self,
        tris: &[Triangle],
        o: Vec3,
        d: Vec3,
        t_max: f32,
        skip: Option<u32>,
        any: bool,
    ) -> Option<(u32, f32, Vec2)> {
        let inv = d.recip();
        let mut best: Option<(u32, f32, Vec2)> = None;
        let mut t_best = t_max;
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let t0 = (node.lo - o) * inv;
            let t1 = (node.hi - o) * inv;
            let near = t0.min(t1).max_element().max(0.0);
            let far = t0.max(t1).min_element();
            if near > far * (1.0 + 1e-6) || near > t_best {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first);
                stack.push(node.right);
                continue;
            }
            for &i in &self.order[node.first as usize..(node.first + node.count) as usize] {
                if Some(i) == skip {
                    continue;
                }
                let [a, b, c] = tris[i as usize].positions;
                let (e1, e2) = (b - a, c - a);
                let pv = d.cross(e2);
                let det = e1.dot(pv);
                if det.abs() < 1e-30 {
                    continue;
                }
                let s = o - a;
                let u = s.dot(pv) / det;
                let qv = s.cross(e1);
                let v = d.dot(qv) / det;
                let t = e2.dot(qv) / det;
                if u < 0.0 || v < 0.0 || u + v > 1.0 || t <= 0.0 || t >= t_best {
                    continue;
                }
                t_best = t;
                best = Some((i, t, Vec2::new(u, v)));
                if any {
                    return best;
                }
            }
        }
        best
    }
}

/// What a pixel sees: (luminance of the emitted plus directly reflected radiance, the hit).
struct Tracer<'a> {
    scene: &'a Scene,
    bvh: Bvh,
    table: LightTable,
    /// Ray offsets: a small fraction of the scene's size plus a few ulps of its coordinates.
    eps: f32,
}

impl<'a> Tracer<'a> {
    fn new(scene: &'a Scene) -> Self {
        let b = scene.bounds();
        let eps =
            1e-5 * (b.max - b.min).length() + 1e-6 * b.min.abs().max(b.max.abs()).max_element();
        Tracer {
            scene,
            bvh: Bvh::new(&scene.triangles),
            table: LightTable::build(scene),
            eps,
        }
    }

    fn texel(&self, t: &Triangle, r: Option<restir_scene::TextureRef>, bary: Vec2) -> Vec3 {
        let Some(r) = r else { return Vec3::ONE };
        let uv = t.texture_uvs(&r);
        let uv = uv[0] * (1.0 - bary.x - bary.y) + uv[1] * bary.x + uv[2] * bary.y;
        sample_bilinear(&self.scene.textures[r.texture as usize], uv).xyz()
    }

    fn visible(&self, from: Vec3, to: Vec3, skip: u32) -> bool {
        let d = to - from;
        let len = d.length();
        let dir = d / len;
        self.bvh
            .hit(
                &self.scene.triangles,
                from,
                dir,
                len - self.eps,
                Some(skip),
                true,
            )
            .is_none()
    }

    /// Radiance (RGB) towards -`d` from the first hit of the ray (o, d): what it emits and
    /// what it reflects of the direct light (`samples` light samples), and the hit point.
    fn radiance(
        &self,
        o: Vec3,
        d: Vec3,
        rng: &mut Pcg32,
        samples: u32,
    ) -> Option<(Vec3, Vec3, Vec3)> {
        let tris = &self.scene.triangles;
        let (i, t, bary) = self.bvh.hit(tris, o, d, f32::INFINITY, None, false)?;
        let tri = &tris[i as usize];
        let m = &self.scene.materials[tri.material as usize];
        let x = o + d * t;
        let mut n = tri.geometric_normal();
        if n.dot(d) > 0.0 {
            if !m.double_sided {
                return Some((Vec3::ZERO, Vec3::ZERO, x));
            }
            n = -n;
        }
        let emitted = m.emission * self.texel(tri, m.emissive_texture, bary);
        let albedo = m.base_color.xyz() * self.texel(tri, m.base_color_texture, bary);
        let Some(alias) = &self.table.alias else {
            return Some((emitted, Vec3::ZERO, x));
        };
        let origin = x + n * self.eps;
        let mut e = Vec3::ZERO;
        for _ in 0..samples {
            let k = alias.sample(rng.next_f32(), rng.next_f32());
            let pmf = alias.pmf(k) as f64;
            let contribution = match self.table.sources[k as usize] {
                LightSource::Triangle { triangle } => {
                    let lt = &tris[triangle as usize];
                    // Uniform in area: b0 = 1 - sqrt(u), b1 = sqrt(u) (1 - v), b2 = sqrt(u) v.
                    let (u, v) = (rng.next_f32().sqrt(), rng.next_f32());
                    let (b1, b2) = (u * (1.0 - v), u * v);
                    let [a, bb, c] = lt.positions;
                    let y = a + (bb - a) * b1 + (c - a) * b2;
                    let ny = lt.geometric_normal();
                    let w = y - origin;
                    let dist2 = w.length_squared();
                    let w = w / dist2.sqrt();
                    let (cx, cy) = (n.dot(w), -ny.dot(w));
                    if cx <= 0.0 || cy <= 0.0 {
                        continue;
                    }
                    let lm = &self.scene.materials[lt.material as usize];
                    let le = lm.emission * self.texel(lt, lm.emissive_texture, Vec2::new(b1, b2));
                    if !self.visible(origin, y + ny * self.eps, triangle) {
                        continue;
                    }
                    le * (cx * cy / dist2 * lt.area()) / pmf as f32
                }
                LightSource::Punctual { index } => {
                    let light = &self.scene.punctual_lights[index as usize];
                    let (w, dist2, falloff) = match light.kind {
                        PunctualKind::Directional => (-light.direction, f32::INFINITY, 1.0),
                        _ => {
                            let w = light.position - origin;
                            let dist2 = w.length_squared();
                            let w = w / dist2.sqrt();
                            let falloff = match light.kind {
                                PunctualKind::Spot {
                                    cos_inner,
                                    cos_outer,
                                } => {
                                    let c = (-w).dot(light.direction);
                                    ((c - cos_outer) / (cos_inner - cos_outer))
                                        .clamp(0.0, 1.0)
                                        .powi(2)
                                }
                                _ => 1.0,
                            };
                            (w, dist2, falloff)
                        }
                    };
                    let cx = n.dot(w);
                    if cx <= 0.0 || falloff == 0.0 {
                        continue;
                    }
                    let far = if dist2.is_finite() {
                        light.position
                    } else {
                        origin + w * 1e7
                    };
                    if !self.visible(origin, far, u32::MAX) {
                        continue;
                    }
                    let g = if dist2.is_finite() { cx / dist2 } else { cx };
                    light.intensity * (g * falloff) / pmf as f32
                }
                LightSource::Environment => Vec3::ZERO,
            };
            e += contribution;
        }
        let reflected = albedo / std::f32::consts::PI * e / samples as f32;
        Some((emitted, reflected, x))
    }
}

/// Per pixel of an `n` x `n` image: the luminance emitted and reflected towards the camera,
/// and the hit point, if any.
fn render(scene: &Scene, n: u32, samples: u32) -> Vec<(f32, f32, Option<Vec3>)> {
    let tracer = Tracer::new(scene);
    let cam = &scene.camera;
    let tan = (0.5 * cam.yfov).tan();
    let mut rng = Pcg32::new(7);
    let mut out = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let x = (2.0 * (i as f32 + 0.5) / n as f32 - 1.0) * tan;
            let y = (1.0 - 2.0 * (j as f32 + 0.5) / n as f32) * tan;
            let d = (cam.right() * x + cam.up() * y + cam.forward()).normalize();
            match tracer.radiance(cam.position(), d, &mut rng, samples) {
                Some((e, r, p)) => out.push((luminance(e), luminance(r), Some(p))),
                None => out.push((0.0, 0.0, None)),
            }
        }
    }
    out
}

#[test]
fn exposure_is_reasonable_and_the_camera_sees_emitters_near_receivers() {
    let mut report = Vec::new();
    for g in scenes() {
        let pixels = render(&g.scene, 24, 24);
        let count = pixels.len() as f32;
        let reflected = pixels.iter().map(|p| p.1).sum::<f32>() / count;
        let mean = reflected + pixels.iter().map(|p| p.0).sum::<f32>() / count;
        let covered = pixels.iter().filter(|p| p.2.is_some()).count() as f32 / count;
        // Pixels whose hit lies within twice an emitter's size of it: the camera looks at
        // the part of the scene where emitters are close to receivers.
        let emitters: Vec<(Vec3, f32)> = g
            .scene
            .triangles
            .iter()
            .filter(|t| g.scene.materials[t.material as usize].emission != Vec3::ZERO)
            .map(|t| {
                let c = (t.positions[0] + t.positions[1] + t.positions[2]) / 3.0;
                let size = (t.positions[1] - t.positions[0])
                    .length()
                    .max((t.positions[2] - t.positions[0]).length());
                (c, size)
            })
            .collect();
        let near = pixels
            .iter()
            .filter_map(|p| p.2)
            .filter(|&x| emitters.iter().any(|&(c, s)| (x - c).length() < 2.0 * s))
            .count() as f32
            / pixels.len() as f32;
        // The mean may be dominated by a small bright emitter in view (a street lamp
        // overhead): bound it loosely, and what the receivers reflect more tightly.
        let ok = (0.03..=4.0).contains(&mean)
            && (0.01..=1.0).contains(&reflected)
            && covered >= 0.4
            && near > 0.03;
        report.push(format!(
            "{}: mean radiance {mean:.3} ({reflected:.3} reflected), {covered:.2} of the \
             pixels hit, {near:.2} near emitters{}",
            g.label(),
            if ok { "" } else { "  <- out of range" }
        ));
    }
    let report = report.join("\n");
    println!("{report}");
    assert!(!report.contains("<-"), "{report}");
}

/// Writes a 128 x 128 preview (direct light, 16 light samples per pixel, tone-mapped
/// x / (1 + x), sRGB) of every scene to `$RESTIR_PREVIEW_DIR/KIND-SEED.png`, and a 3 x 3
/// sheet of seeds 0..=8 per kind to `KIND.png` (more seeds with `RESTIR_TEST_SEEDS`):
/// `RESTIR_PREVIEW_DIR=/tmp/previews cargo test -p restir-scene --test randomized -- --ignored`.
#[test]
#[ignore = "writes preview images; run by hand"]
fn write_previews() {
    let Some(dir) = std::env::var_os("RESTIR_PREVIEW_DIR") else {
        eprintln!("set RESTIR_PREVIEW_DIR to write the previews");
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut sheets: HashMap<TestSceneKind, image::RgbImage> = HashMap::new();
    for g in scenes() {
        let n = 128;
        let tracer = Tracer::new(&g.scene);
        let cam = &g.scene.camera;
        let tan = (0.5 * cam.yfov).tan();
        let mut rng = Pcg32::new(7);
        let mut image = image::RgbImage::new(n, n);
        for j in 0..n {
            for i in 0..n {
                let x = (2.0 * (i as f32 + 0.5) / n as f32 - 1.0) * tan;
                let y = (1.0 - 2.0 * (j as f32 + 0.5) / n as f32) * tan;
                let d = (cam.right() * x + cam.up() * y + cam.forward()).normalize();
                let l = tracer
                    .radiance(cam.position(), d, &mut rng, 16)
                    .map_or(Vec3::ZERO, |r| r.0 + r.1);
                let encode = |c: f32| {
                    let c = c / (1.0 + c);
                    let s = if c <= 0.0031308 {
                        12.92 * c
                    } else {
                        1.055 * c.powf(1.0 / 2.4) - 0.055
                    };
                    (s.clamp(0.0, 1.0) * 255.0).round() as u8
                };
                image.put_pixel(i, j, image::Rgb([encode(l.x), encode(l.y), encode(l.z)]));
            }
        }
        image
            .save(dir.join(format!("{}-{}.png", g.kind, g.seed)))
            .unwrap();
        if g.seed > 8 {
            continue;
        }
        let sheet = sheets
            .entry(g.kind)
            .or_insert_with(|| image::RgbImage::new(3 * n + 4, 3 * n + 4));
        let (x0, y0) = ((g.seed % 3) as u32 * (n + 2), (g.seed / 3) as u32 * (n + 2));
        for (x, y, p) in image.enumerate_pixels() {
            sheet.put_pixel(x0 + x, y0 + y, *p);
        }
    }
    for (kind, sheet) in sheets {
        sheet.save(dir.join(format!("{kind}.png"))).unwrap();
    }
}
