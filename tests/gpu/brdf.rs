//! The metallic-roughness BRDF of `shaders/lib/brdf.wgsl` on the GPU, through the test kernel
//! `bsdf_eval_sample` of `shaders/tests/kernels.wgsl`:
//! - its values, pdfs and sampled directions equal the CPU twin `restir_math::brdf` on random
//!   materials, normals and directions (the twin carries the closed-form and energy tests);
//! - the directions it samples follow its pdf: a chi-square test of 2^18 GPU samples per
//!   configuration against the pdf integrated over (cos theta, phi) cells, the way pbrt-v4
//!   tests its BSDFs, with the samples that fall below the horizon as one more cell;
//! - the pdf integrates to the share of samples above the horizon (1 for the cosine lobe);
//! - a planted error (alpha = roughness instead of roughness^2) fails the same chi-square.
//!
//! No Vulkan adapter is a loud failure, never a skip.

use crate::common;

use glam::Vec3;
use restir_gpu::testing::KernelRunner;
use restir_math::brdf::{sample_cosine, MetalRough, INV_PI};
use restir_math::Pcg32;
use restir_scene::lights::LightTable;

const KERNELS: &str = "kernels";
const ENTRY: &str = "bsdf_eval_sample";
/// `BSDF_WORDS` of kernels.wgsl.
const WORDS: usize = 20;
const WORKGROUP: u32 = 64;

struct Query {
    m: MetalRough,
    n: Vec3,
    wo: Vec3,
    wi: Vec3,
    u: [f32; 2],
}

#[derive(Clone, Copy)]
struct Answer {
    f: Vec3,
    pdf: f32,
    sampled: Vec3,
    sampled_pdf: f32,
}

fn runner() -> KernelRunner {
    let scene = common::scene_from_triangles(&[[Vec3::ZERO, Vec3::X, Vec3::Y]]);
    let lights = LightTable::build(&scene);
    KernelRunner::new(common::gpu(), &scene, &lights).expect("uploading the test scene")
}

fn run(runner: &KernelRunner, queries: &[Query]) -> Vec<Answer> {
    let mut input = Vec::with_capacity(queries.len() * WORDS);
    for q in queries {
        let m = q.m;
        let words = [
            m.base_color.x,
            m.base_color.y,
            m.base_color.z,
            m.metallic,
            m.roughness,
            m.specular,
            q.n.x,
            q.n.y,
            q.n.z,
            q.wo.x,
            q.wo.y,
            q.wo.z,
            q.wi.x,
            q.wi.y,
            q.wi.z,
            q.u[0],
            q.u[1],
            0.0,
            0.0,
            0.0,
        ];
        input.extend(words.iter().map(|w| w.to_bits()));
    }
    let out: Vec<u32> = runner
        .run(
            KERNELS,
            ENTRY,
            &input,
            queries.len() * 8,
            (queries.len() as u32).div_ceil(WORKGROUP),
        )
        .expect(ENTRY);
    out.chunks_exact(8)
        .map(|w| {
            let f = |k: usize| f32::from_bits(w[k]);
            Answer {
                f: Vec3::new(f(0), f(1), f(2)),
                pdf: f(3),
                sampled: Vec3::new(f(4), f(5), f(6)),
                sampled_pdf: f(7),
            }
        })
        .collect()
}

fn unit(rng: &mut Pcg32) -> Vec3 {
    loop {
        let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

fn rel_close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-6)
}

#[test]
fn gpu_brdf_matches_cpu_twin() {
    let runner = runner();
    let mut rng = Pcg32::new(12);
    let mut queries = Vec::new();
    for i in 0..20_000 {
        let n = unit(&mut rng);
        let mut wo = unit(&mut rng);
        // Most views above the horizon; one in ten below (seen past the geometric normal).
        if (wo.dot(n) < 0.0) != (i % 10 == 0) {
            wo = -wo;
        }
        let mut wi = unit(&mut rng);
        if wi.dot(n) < 0.0 && i % 10 != 1 {
            wi = -wi;
        }
        let pick = |rng: &mut Pcg32, a: f32, b: f32| match rng.next_u32() % 3 {
            0 => a,
            1 => b,
            _ => rng.next_f32(),
        };
        let m = MetalRough {
            base_color: Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()),
            metallic: pick(&mut rng, 0.0, 1.0),
            roughness: 0.05 + 0.95 * rng.next_f32(),
            specular: pick(&mut rng, 0.0, 1.0),
        };
        queries.push(Query {
            m,
            n,
            wo,
            wi,
            u: [rng.next_f32(), rng.next_f32()],
        });
    }
    let answers = run(&runner, &queries);
    let mut bad = Vec::new();
    let mut lambert = 0;
    for (q, a) in queries.iter().zip(&answers) {
        let f = q.m.eval(q.n, q.wo, q.wi);
        let pdf = q.m.pdf(q.n, q.wo, q.wi);
        let sampled = q.m.sample(q.n, q.wo, q.u[0], q.u[1]);
        if q.m.is_lambert() {
            lambert += 1;
            // The Lambert path is the old code's arithmetic: the same bits on the GPU as the
            // CPU twin's is not promised (sin, cos, sqrt), but the values are.
        }
        let ok = (0..3).all(|k| rel_close(a.f[k], f[k], 2e-3))
            && rel_close(a.pdf, pdf, 2e-3)
            && (a.sampled - sampled).length() < 2e-3
            // The pdf of a sharp lobe (roughness 0.05: alpha 0.0025) at a direction is
            // sensitive to its last bits: D's denominator cancels near the peak.
            && rel_close(a.sampled_pdf, q.m.pdf(q.n, q.wo, a.sampled), 3e-2);
        if !ok {
            bad.push((q.m, a.f, f, a.pdf, pdf, a.sampled, sampled));
        }
    }
    assert!(lambert > 1000, "only {lambert} Lambert queries");
    // A sample whose first uniform sits within rounding of the lobe probability may pick the
    // other lobe on the GPU: allow a few in ten thousand.
    assert!(
        bad.len() * 10_000 <= queries.len() * 5,
        "{} of {} GPU BRDF answers differ from the CPU twin; first: {:?}",
        bad.len(),
        queries.len(),
        &bad[..bad.len().min(3)]
    );
}

const COS_BINS: usize = 16;
const PHI_BINS: usize = 32;
const SUB: usize = 24;

/// Expected share of each (cos theta, phi) cell about +Z under `pdf`, by a SUB x SUB midpoint
/// rule per cell, then the share below the horizon as the last cell (1 - the integral).
fn cell_shares(pdf: impl Fn(Vec3) -> f32) -> Vec<f64> {
    let mut shares = vec![0.0f64; COS_BINS * PHI_BINS + 1];
    let (dc, dp) = (
        1.0 / COS_BINS as f64,
        2.0 * std::f64::consts::PI / PHI_BINS as f64,
    );
    let mut total = 0.0;
    for ci in 0..COS_BINS {
        for pi in 0..PHI_BINS {
            let mut sum = 0.0f64;
            for a in 0..SUB {
                for b in 0..SUB {
                    let c = (ci as f64 + (a as f64 + 0.5) / SUB as f64) * dc;
                    let phi = (pi as f64 + (b as f64 + 0.5) / SUB as f64) * dp;
                    let s = (1.0 - c * c).max(0.0).sqrt();
                    let w = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, c as f32);
                    sum += pdf(w) as f64;
                }
            }
            let share = sum / (SUB * SUB) as f64 * dc * dp;
            shares[ci * PHI_BINS + pi] = share;
            total += share;
        }
    }
    shares[COS_BINS * PHI_BINS] = (1.0 - total).max(0.0);
    shares
}

fn cell_of(w: Vec3) -> usize {
    if w.z <= 0.0 || !w.is_finite() {
        return COS_BINS * PHI_BINS;
    }
    let ci = ((w.z as f64 * COS_BINS as f64) as usize).min(COS_BINS - 1);
    let phi = (w.y as f64)
        .atan2(w.x as f64)
        .rem_euclid(2.0 * std::f64::consts::PI);
    let pi = ((phi / (2.0 * std::f64::consts::PI) * PHI_BINS as f64) as usize).min(PHI_BINS - 1);
    ci * PHI_BINS + pi
}

#[test]
fn gpu_samples_follow_the_pdf() {
    const SAMPLES: usize = 1 << 18;
    // Standard normal upper quantile for alpha = 1e-3.
    const Z_ALPHA: f64 = 3.090_232;
    let runner = runner();
    let n = Vec3::Z;
    let gold = Vec3::new(1.0, 0.78, 0.34);
    let configs = [
        (
            MetalRough::lambert(Vec3::splat(0.7)),
            Vec3::new(0.6, 0.0, 0.8),
        ),
        (
            MetalRough {
                base_color: gold,
                metallic: 1.0,
                roughness: 0.3,
                specular: 1.0,
            },
            Vec3::new(0.6, 0.0, 0.8),
        ),
        (
            MetalRough {
                base_color: gold,
                metallic: 1.0,
                roughness: 0.6,
                specular: 1.0,
            },
            Vec3::new(0.95, 0.0, 0.312).normalize(),
        ),
        (
            MetalRough {
                base_color: Vec3::new(0.2, 0.4, 0.8),
                metallic: 0.0,
                roughness: 0.3,
                specular: 1.0,
            },
            Vec3::new(-0.3, 0.5, 0.81).normalize(),
        ),
        (
            MetalRough {
                base_color: Vec3::new(0.8, 0.8, 0.8),
                metallic: 0.5,
                roughness: 1.0,
                specular: 0.5,
            },
            Vec3::Z,
        ),
    ];
    let mut rng = Pcg32::new(77);
    for (m, wo) in configs {
        // Directions for the pdf's integral: from the defensive mixture (cos / pi + pdf) / 2.
        let mut queries = Vec::with_capacity(SAMPLES);
        for k in 0..SAMPLES {
            let (u1, u2) = (rng.next_f32(), rng.next_f32());
            let wi = if k % 2 == 0 {
                sample_cosine(n, rng.next_f32(), rng.next_f32())
            } else {
                m.sample(n, wo, rng.next_f32(), rng.next_f32())
            };
            queries.push(Query {
                m,
                n,
                wo,
                wi,
                u: [u1, u2],
            });
        }
        let answers = run(&runner, &queries);

        let mut counts = vec![0u64; COS_BINS * PHI_BINS + 1];
        for a in &answers {
            counts[cell_of(a.sampled)] += 1;
        }
        let valid = 1.0 - counts[COS_BINS * PHI_BINS] as f64 / SAMPLES as f64;
        // The GPU pdf's integral over the hemisphere against the valid share.
        let mut integral = 0.0f64;
        for (q, a) in queries.iter().zip(&answers) {
            if q.wi.z > 0.0 {
                let p = a.pdf as f64;
                integral += p / (0.5 * (q.wi.z * INV_PI) as f64 + 0.5 * m.pdf(n, wo, q.wi) as f64);
            }
        }
        integral /= SAMPLES as f64;
        assert!(
            (integral - valid).abs() < 0.01,
            "{m:?}: the pdf integrates to {integral:.4}, but {valid:.4} of the samples are valid"
        );
        if m.is_lambert() {
            assert_eq!(valid, 1.0, "cosine samples never fall below the horizon");
        }

        let chi = |pdf: &dyn Fn(Vec3) -> f32| {
            let expected: Vec<f64> = cell_shares(pdf)
                .iter()
                .map(|s| s * SAMPLES as f64)
                .collect();
            let (chi2, cells) = common::pooled_chi_square(&counts, &expected);
            (chi2, common::chi_square_quantile(cells - 1, Z_ALPHA))
        };
        let (chi2, limit) = chi(&|w| m.pdf(n, wo, w));
        assert!(
            chi2 < limit,
            "{m:?} wo {wo}: GPU samples against the pdf: chi2 {chi2:.1} > {limit:.1}"
        );
        if !m.is_lambert() && m.roughness < 1.0 {
            // Planted: alpha = roughness (the pdf of a material of roughness sqrt(roughness)).
            let planted = MetalRough {
                roughness: m.roughness.sqrt(),
                ..m
            };
            let (chi2, limit) = chi(&|w| planted.pdf(n, wo, w));
            assert!(
                chi2 > limit,
                "{m:?}: the planted pdf (alpha = roughness) passes: chi2 {chi2:.1} <= {limit:.1}"
            );
        }
    }
}
