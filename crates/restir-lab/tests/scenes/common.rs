//! Shared by the tests of the randomised test scenes (this binary's modules): every kind x seeds
//! 0..=8 generated and loaded once per test binary, and the geometry that says how close
//! emitters sit to receivers (distances, gaps, the float32 precision floor of the gaps).

use std::sync::OnceLock;

use glam::{DVec3, Mat4, Vec3};
use restir_lab::scenes::{test_scene, TestSceneKind, GAP_PRECISION};
use restir_scene::generate::{GltfBuilder, MaterialDesc, PrimitiveDesc};
use restir_scene::lights::{LightSource, LightTable};
use restir_scene::{load_slice, Scene, Triangle};
use serde_json::Value;

/// Seeds 0..=8 (what the coverage test is about); `RESTIR_TEST_SEEDS=N` checks seeds 0..N
/// instead (N >= 9), for a wider sweep of the other properties.
pub fn seeds() -> std::ops::Range<u64> {
    let n = std::env::var("RESTIR_TEST_SEEDS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(9u64);
    0..n.max(9)
}

pub struct Generated {
    pub kind: TestSceneKind,
    pub seed: u64,
    pub text: String,
    pub json: Value,
    pub scene: Scene,
}

impl Generated {
    pub fn label(&self) -> String {
        format!("{} seed {}", self.kind, self.seed)
    }
}

/// Every kind x [`seeds`], generated and loaded once for all the tests of a binary.
pub fn scenes() -> &'static [Generated] {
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

pub fn of_kind(kind: TestSceneKind) -> impl Iterator<Item = &'static Generated> {
    scenes().iter().filter(move |g| g.kind == kind)
}

/// How many emissive triangles the light table samples.
pub fn emissive_count(scene: &Scene) -> usize {
    let table = LightTable::build(scene);
    table
        .sources
        .iter()
        .filter(|s| matches!(s, LightSource::Triangle { .. }))
        .count()
}

pub fn emits(scene: &Scene, t: &Triangle) -> bool {
    scene.materials[t.material as usize].emission != Vec3::ZERO
}

// ---- Distances between triangles (f64) ----

/// The closest point of triangle `t` to `p` (Ericson, Real-Time Collision Detection 5.1.5).
pub fn closest_on_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> DVec3 {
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

/// Keeps the part of the convex polygon `poly` where `side(p) >= 0` (Sutherland-Hodgman).
fn clip(poly: &[DVec3], side: impl Fn(DVec3) -> f64) -> Vec<DVec3> {
    let mut out = Vec::new();
    for (i, &p) in poly.iter().enumerate() {
        let q = poly[(i + 1) % poly.len()];
        let (sp, sq) = (side(p), side(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
    out
}

/// The least height above or below triangle `r`'s plane of the points of triangle `e` that
/// lie over `r` (project orthogonally into it): 0 where `e` crosses `r`, `None` where no
/// point of `e` lies over `r`. What a ray leaving `r` along its normal meets first.
pub fn height_over(e: [DVec3; 3], r: [DVec3; 3]) -> Option<f64> {
    let n = (r[1] - r[0]).cross(r[2] - r[0]).try_normalize()?;
    let mut poly = e.to_vec();
    for i in 0..3 {
        // n x edge points into a counter-clockwise (about n) triangle.
        let (a, b) = (r[i], r[(i + 1) % 3]);
        let inward = n.cross(b - a);
        poly = clip(&poly, |p| inward.dot(p - a));
        if poly.is_empty() {
            return None;
        }
    }
    let heights = poly.iter().map(|&p| n.dot(p - r[0]));
    let (lo, hi) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
        (lo.min(h), hi.max(h))
    });
    Some(if lo < 0.0 && hi > 0.0 {
        0.0
    } else {
        lo.abs().min(hi.abs())
    })
}

/// The gap between two triangles as a renderer sees it: the least height of either over the
/// other ([`height_over`]); `None` when neither lies over the other (side by side, as the
/// triangles of one face are: they meet no ray leaving the other along its normal).
pub fn surface_gap(a: [DVec3; 3], b: [DVec3; 3]) -> Option<f64> {
    match (height_over(a, b), height_over(b, a)) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, y) => x.or(y),
    }
}

// ---- Emitters next to receivers ----

/// The scene-wide precision floor: [`GAP_PRECISION`] x (1 + max |p| over `scene`'s
/// vertices). About the smallest gap the placement allows: the generator raises every gap
/// to GAP_PRECISION x (1 + offset + scale x the scene's radius), its bound on |p|.
pub fn precision_floor(scene: &Scene) -> f64 {
    let far = scene
        .triangles
        .iter()
        .flat_map(|t| t.positions)
        .map(|p| p.as_dvec3().length())
        .fold(0.0, f64::max);
    GAP_PRECISION as f64 * (1.0 + far)
}

/// The precision floor where an emitter is: [`GAP_PRECISION`] x (1 + the largest world
/// coordinate of its vertices, max |p_i|). What a float32 renderer resolves there: its ray
/// offsets grow with the coordinates of the point they leave (Mitsuba 3: 8.9e-5 (1 + max
/// |p_i|); restir: 256 ulps of each), and a receiver closer than that to the emitter
/// starts its rays beyond it.
pub fn local_floor(emitter: &[DVec3; 3]) -> f64 {
    let far = emitter
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    GAP_PRECISION as f64 * (1.0 + far)
}

/// An emitter triangle and a receiver (non-emissive) triangle near it.
pub struct NearPair {
    pub emitter: [DVec3; 3],
    pub receiver: [DVec3; 3],
    /// The emitter's longest edge.
    pub size: f64,
    /// [`local_floor`] of the emitter.
    pub floor: f64,
    /// Unit geometric normals.
    pub emitter_normal: DVec3,
    pub receiver_normal: DVec3,
    /// The distance of each of the emitter's vertices to the receiver.
    pub vertex_distances: [f64; 3],
}

impl NearPair {
    pub fn min_vertex_distance(&self) -> f64 {
        self.vertex_distances
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    }

    pub fn max_vertex_distance(&self) -> f64 {
        self.vertex_distances.iter().cloned().fold(0.0, f64::max)
    }

    /// The distance under which the emitter touches the receiver: 1e-5 of its size, or
    /// what the float32 vertices' rounding leaves at its coordinates (its floor / 50, about
    /// 80 ulps); always well under the floor.
    pub fn touch_tolerance(&self) -> f64 {
        (1e-5 * self.size).max(self.floor / 50.0)
    }

    /// Whether the emitter touches the receiver: a vertex on it, or no gap over it.
    pub fn touches(&self) -> bool {
        let tolerance = self.touch_tolerance();
        self.min_vertex_distance() <= tolerance
            || surface_gap(self.emitter, self.receiver).is_some_and(|d| d <= tolerance)
    }

    /// Whether the receiver lies in the plane of receiver `other` (the same face of a box,
    /// a floor's other triangle).
    pub fn coplanar_with(&self, other: &NearPair) -> bool {
        let n = other.receiver_normal;
        n.dot(self.receiver_normal).abs() > 1.0 - 1e-6
            && self
                .receiver
                .iter()
                .all(|&q| n.dot(q - other.receiver[0]).abs() <= self.touch_tolerance())
    }
}

/// Calls `visit` once per emitter triangle of `scene` with its pairs with every receiver
/// whose bounding box comes within `reach(emitter size, its local floor)` of its own.
pub fn near_pairs(
    scene: &Scene,
    reach: impl Fn(f64, f64) -> f64,
    mut visit: impl FnMut(&[NearPair]),
) {
    let normal = |p: &[DVec3; 3]| (p[1] - p[0]).cross(p[2] - p[0]).normalize();
    let receivers: Vec<([DVec3; 3], DVec3, DVec3, DVec3)> = scene
        .triangles
        .iter()
        .filter(|t| !emits(scene, t))
        .map(|t| {
            let p = t.positions.map(Vec3::as_dvec3);
            (
                p,
                normal(&p),
                p[0].min(p[1]).min(p[2]),
                p[0].max(p[1]).max(p[2]),
            )
        })
        .collect();
    let mut pairs = Vec::new();
    for t in scene.triangles.iter().filter(|t| emits(scene, t)) {
        let p = t.positions.map(Vec3::as_dvec3);
        let size = (p[1] - p[0])
            .length()
            .max((p[2] - p[1]).length())
            .max((p[0] - p[2]).length());
        let floor = local_floor(&p);
        let reach = reach(size, floor);
        let (lo, hi) = (
            p[0].min(p[1]).min(p[2]) - reach,
            p[0].max(p[1]).max(p[2]) + reach,
        );
        let emitter_normal = normal(&p);
        pairs.clear();
        for &(q, receiver_normal, qlo, qhi) in &receivers {
            if qlo.cmpgt(hi).any() || qhi.cmplt(lo).any() {
                continue;
            }
            pairs.push(NearPair {
                emitter: p,
                receiver: q,
                size,
                floor,
                emitter_normal,
                receiver_normal,
                vertex_distances: p.map(|x| (x - closest_on_triangle(x, q)).length()),
            });
        }
        visit(&pairs);
    }
}

/// Every emitter-receiver pair of `scene` whose [`surface_gap`] is below the emitter's
/// [`local_floor`], whatever their angle, as (gap / floor, a description): gaps no float32
/// renderer resolves. Empty when every gap is drawable. Not gaps: an emitter touching the
/// receiver, or touching another receiver triangle in its plane (the receiver is then the
/// same surface, and the emitter's small heights over it the wedge next to the contact).
pub fn gaps_below_floor(scene: &Scene) -> Vec<(f64, String)> {
    let mut out = Vec::new();
    near_pairs(
        scene,
        |_, floor| floor,
        |pairs| {
            let touched: Vec<&NearPair> = pairs.iter().filter(|p| p.touches()).collect();
            for pair in pairs {
                if touched.iter().any(|t| pair.coplanar_with(t)) {
                    continue;
                }
                let Some(d) = surface_gap(pair.emitter, pair.receiver) else {
                    continue;
                };
                if d < pair.floor {
                    out.push((
                        d / pair.floor,
                        format!(
                            "emitter {:?} is {d:.3e} from receiver {:?} (floor {:.3e})",
                            pair.emitter, pair.receiver, pair.floor
                        ),
                    ));
                }
            }
        },
    );
    out
}

/// A hand-made scene of quads (corners counter-clockwise seen from their front): receivers
/// and emitters, for testing the checks above on known gaps.
pub fn quad_scene(receivers: &[[Vec3; 4]], emitters: &[[Vec3; 4]]) -> Scene {
    let mut b = GltfBuilder::new();
    let grey = b.material(&MaterialDesc::diffuse("receiver", Vec3::splat(0.5)));
    let lamp = b.material(&MaterialDesc::emitter(
        "emitter",
        Vec3::ONE,
        Vec3::splat(0.5),
    ));
    let quads = receivers
        .iter()
        .map(|q| (q, grey))
        .chain(emitters.iter().map(|q| (q, lamp)));
    for (corners, m) in quads {
        let mesh = b.mesh_with(
            None,
            &[PrimitiveDesc::triangles(corners, &[0, 1, 2, 0, 2, 3], m)],
        );
        b.node(None, Some(mesh), Mat4::IDENTITY);
    }
    load_slice(b.to_gltf_embedded().as_bytes(), None).expect("the quad scene loads")
}
