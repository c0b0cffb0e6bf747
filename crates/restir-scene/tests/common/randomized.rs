//! Shared by the tests of the randomised test scenes (`randomized*.rs`): every kind x seeds
//! 0..=8 generated and loaded once per test binary, and the geometry that says how close
//! emitters sit to receivers (triangle distances, the float32 precision floor of the gaps).

use std::sync::OnceLock;

use glam::{DVec3, Vec3};
use restir_scene::generate::{test_scene, TestSceneKind, GAP_PRECISION};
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

/// The distance between segments `p0 p1` and `q0 q1` (Ericson 5.1.9).
pub fn segment_distance(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> f64 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    let (s, t) = if a <= 1e-300 && e <= 1e-300 {
        (0.0, 0.0)
    } else if a <= 1e-300 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= 1e-300 {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p0 + d1 * s) - (q0 + d2 * t)).length()
}

/// Whether segment `p0 p1` crosses triangle `t` (Moller-Trumbore, the segment's ends
/// included).
fn segment_crosses(p0: DVec3, p1: DVec3, [a, b, c]: [DVec3; 3]) -> bool {
    let (d, e1, e2) = (p1 - p0, b - a, c - a);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() <= 1e-300 {
        return false; // parallel: the edge-edge and vertex distances see it
    }
    let s = p0 - a;
    let u = s.dot(pv) / det;
    let qv = s.cross(e1);
    let v = d.dot(qv) / det;
    let t = e2.dot(qv) / det;
    (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && (0.0..=1.0).contains(&t)
}

/// The distance between two triangles: 0 when they cross, else the least of the vertex-
/// triangle and edge-edge distances (where the closest points of disjoint triangles lie).
pub fn triangle_distance(a: [DVec3; 3], b: [DVec3; 3]) -> f64 {
    let edges = |t: [DVec3; 3]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
    if edges(a).iter().any(|&(p, q)| segment_crosses(p, q, b))
        || edges(b).iter().any(|&(p, q)| segment_crosses(p, q, a))
    {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for &p in &a {
        d = d.min((p - closest_on_triangle(p, b)).length());
    }
    for &p in &b {
        d = d.min((p - closest_on_triangle(p, a)).length());
    }
    for (p0, p1) in edges(a) {
        for (q0, q1) in edges(b) {
            d = d.min(segment_distance(p0, p1, q0, q1));
        }
    }
    d
}

// ---- Emitters next to receivers ----

/// The largest gap a float32 renderer cannot resolve in `scene`: [`GAP_PRECISION`] x (1 +
/// the largest world coordinate of its vertices, max |p_i|, what a renderer's ray offsets
/// grow with: Mitsuba 3's are 8.9e-5 (1 + max |p_i|)).
pub fn precision_floor(scene: &Scene) -> f64 {
    let far = scene
        .triangles
        .iter()
        .flat_map(|t| t.positions)
        .map(|p| p.abs().max_element() as f64)
        .fold(0.0, f64::max);
    GAP_PRECISION as f64 * (1.0 + far)
}

/// An emitter triangle and a receiver (non-emissive) triangle near it.
pub struct NearPair {
    pub emitter: [DVec3; 3],
    pub receiver: [DVec3; 3],
    /// The emitter's longest edge.
    pub size: f64,
    /// Unit geometric normals.
    pub emitter_normal: DVec3,
    pub receiver_normal: DVec3,
    /// The distance of each of the emitter's vertices to the receiver.
    pub vertex_distances: [f64; 3],
}

/// Calls `visit` on every (emitter, receiver) pair of `scene` whose bounding boxes come
/// within `reach(emitter size)` of each other.
pub fn near_pairs(scene: &Scene, reach: impl Fn(f64) -> f64, mut visit: impl FnMut(&NearPair)) {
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
    for t in scene.triangles.iter().filter(|t| emits(scene, t)) {
        let p = t.positions.map(Vec3::as_dvec3);
        let size = (p[1] - p[0])
            .length()
            .max((p[2] - p[1]).length())
            .max((p[0] - p[2]).length());
        let reach = reach(size);
        let (lo, hi) = (
            p[0].min(p[1]).min(p[2]) - reach,
            p[0].max(p[1]).max(p[2]) + reach,
        );
        let emitter_normal = normal(&p);
        for &(q, receiver_normal, qlo, qhi) in &receivers {
            if qlo.cmpgt(hi).any() || qhi.cmplt(lo).any() {
                continue;
            }
            visit(&NearPair {
                emitter: p,
                receiver: q,
                size,
                emitter_normal,
                receiver_normal,
                vertex_distances: p.map(|x| (x - closest_on_triangle(x, q)).length()),
            });
        }
    }
}

/// The distance under which an emitter touches a receiver: 1e-5 of its size, or what the
/// float32 vertices' rounding leaves at the scene's coordinates (`floor` / 50, ~80 ulps).
pub fn touch_tolerance(size: f64, floor: f64) -> f64 {
    (1e-5 * size).max(floor / 50.0)
}

/// Every emitter-receiver pair of `scene` closer than [`precision_floor`] without touching
/// (see [`touch_tolerance`]), as (distance / floor, a description): gaps no float32
/// renderer resolves. Empty when the scene's gaps are all drawable.
pub fn gaps_below_floor(scene: &Scene) -> Vec<(f64, String)> {
    let floor = precision_floor(scene);
    let mut out = Vec::new();
    near_pairs(
        scene,
        |_| floor,
        |pair| {
            let d = triangle_distance(pair.emitter, pair.receiver);
            if d > touch_tolerance(pair.size, floor) && d < floor {
                out.push((
                    d / floor,
                    format!(
                        "emitter {:?} is {d:.3e} from receiver {:?} (floor {floor:.3e})",
                        pair.emitter, pair.receiver
                    ),
                ));
            }
        },
    );
    out
}
