//! Exposure of the randomised test scenes: a small CPU ray tracer estimates the direct light
//! the camera sees, which must be of order 0.05-1, mostly over the part of the scene where
//! emitters sit close to receivers. `write_previews` (ignored) writes preview images.

use std::collections::HashMap;

use crate::common::scenes;
use glam::{Vec2, Vec3, Vec4Swizzles};
use restir_lab::scenes::TestSceneKind;
use restir_math::Pcg32;
use restir_scene::lights::{luminance, sample_bilinear, LightSource, LightTable};
use restir_scene::{PunctualKind, Scene, Triangle};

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
/// `RESTIR_PREVIEW_DIR=/tmp/previews cargo test -p restir-lab --test scenes -- --ignored exposure::`.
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
