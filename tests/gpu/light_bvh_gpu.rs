//! The light BVH on the GPU (`shaders/lib/light_bvh.wgsl`, through the test kernels of
//! `shaders/tests/light_bvh_kernels.wgsl`) at fixed shading points of a scene with emissive
//! triangles facing every way, point, spot and directional lights:
//! - its pmf of every light is the host tree's (`restir_scene::light_bvh`, built over the same
//!   records), with the same zeros, and the pmfs plus the host's probability of finding no
//!   light sum to 1;
//! - each sample reports the pmf that `light_bvh_pmf` gives its light, and the samples'
//!   frequencies pass a chi-square test against those pmfs (a miss is a cell of its own),
//!   where a planted 10% error in the pmf fails it;
//! - a generated city of a million emissive triangles builds its tree and renders, nee with
//!   the BVH agreeing with nee with the power pmf block by block (within the noise of 64 spp
//!   at 48 x 48, about 6% on the image mean: a gross error such as a subtree never sampled
//!   fails it; the fine checks are the ones above and tests/stats/blockwise.rs, tests/stats/generated.rs).
//!
//! No Vulkan adapter is a loud failure, never a skip.

use crate::common;

use glam::{Mat4, Vec3, Vec4};
use restir_gpu::{
    constants::NO_LIGHT, light_bvh, testing::KernelRunner, LightSampler, Method, RenderSettings,
    Renderer,
};
use restir_lab::{compare::blocks::bonferroni_z, scenes::test_city};
use restir_math::Pcg32;
use restir_scene::{lights::LightTable, Camera, Material, PunctualKind, PunctualLight, Scene};

use crate::common::{
    chi_square_quantile,
    estimate::{blocks_agree, blocks_single},
    pooled_chi_square,
};

const KERNELS: &str = "light_bvh_kernels";
const WORKGROUP: u32 = 64;
/// Emissive triangles of the scene.
const TRIANGLES: usize = 240;
/// Samples per thread and threads per shading point.
const SAMPLES: u32 = 64;
const THREADS_PER_POINT: u32 = 4096;
/// The chi-square quantile per point: 0.9999, so that five points together fail by chance
/// with probability 5e-4.
const Z_ALPHA: f64 = 3.719;

/// Triangles of random size, power and orientation in a 40 x 40 x 20 box, a point light, a
/// spot light and a directional one.
fn scene() -> Scene {
    let mut rng = Pcg32::new(77);
    let mut r = move || rng.next_f32();
    let mut triangles = Vec::with_capacity(TRIANGLES);
    let mut materials = Vec::with_capacity(TRIANGLES);
    for i in 0..TRIANGLES {
        let c = Vec3::new(40.0 * r() - 20.0, 40.0 * r() - 20.0, 20.0 * r() - 10.0);
        let size = 0.2 + 2.0 * r();
        let mut corner = || Vec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 2.0 * size;
        let positions = [c, c + corner(), c + corner()];
        triangles.push(common::flat_triangle(positions, i as u32));
        materials.push(Material {
            base_color: Vec4::new(0.5, 0.5, 0.5, 1.0),
            emission: Vec3::new(r(), r(), r()) * 10f32.powf(3.0 * r() - 1.5) + 0.01,
            ..Default::default()
        });
    }
    let punctual_lights = vec![
        PunctualLight {
            kind: PunctualKind::Point,
            position: Vec3::new(3.0, -4.0, 6.0),
            direction: Vec3::NEG_Z,
            intensity: Vec3::splat(200.0),
        },
        PunctualLight {
            kind: PunctualKind::Spot {
                cos_inner: 0.9,
                cos_outer: 0.7,
            },
            position: Vec3::new(-8.0, 2.0, 9.0),
            direction: Vec3::new(0.3, 0.0, -1.0).normalize(),
            intensity: Vec3::splat(500.0),
        },
        PunctualLight {
            kind: PunctualKind::Directional,
            position: Vec3::ZERO,
            direction: Vec3::new(-0.2, -0.3, -1.0).normalize(),
            intensity: Vec3::splat(2.0),
        },
    ];
    Scene {
        environment: None,
        triangles,
        materials,
        textures: vec![],
        punctual_lights,
        camera: Camera {
            world_from_camera: Mat4::from_translation(Vec3::new(0.0, 0.0, 60.0)),
            yfov: Camera::DEFAULT_YFOV,
        },
        camera_is_default: false,
        camera_animation: None,
        warnings: vec![],
    }
}

/// Shading points (position, normal): inside the cloud, at its edge, far away, and one with
/// no normal (the path tracer's vertices).
fn points() -> Vec<(Vec3, Vec3)> {
    vec![
        (Vec3::ZERO, Vec3::Z),
        (
            Vec3::new(12.0, -6.0, 2.0),
            Vec3::new(-1.0, 0.5, 0.2).normalize(),
        ),
        (Vec3::new(-19.0, 19.0, -9.5), Vec3::new(0.0, -1.0, 0.0)),
        (Vec3::new(4.0, 4.0, 4.0), Vec3::ZERO),
        (
            Vec3::new(150.0, 80.0, 40.0),
            Vec3::new(-1.0, -0.5, -0.3).normalize(),
        ),
    ]
}

fn input(points: &[(Vec3, Vec3)], seed: u32) -> Vec<u32> {
    let mut words = vec![points.len() as u32, SAMPLES, THREADS_PER_POINT, seed];
    for (p, n) in points {
        words.extend(
            p.to_array()
                .iter()
                .chain(n.to_array().iter())
                .map(|x| x.to_bits()),
        );
    }
    words
}

fn runner() -> KernelRunner {
    let ctx = common::gpu();
    let scene = scene();
    let table = LightTable::build(&scene);
    let mut runner = KernelRunner::new(ctx, &scene, &table).expect("uploading the test scene");
    runner.ensure_light_bvh().expect("building the light BVH");
    runner
}

/// The GPU's pmf of every light at every point, point-major.
fn gpu_pmfs(runner: &KernelRunner, points: &[(Vec3, Vec3)]) -> Vec<f32> {
    let n = points.len() * runner.scene().light_records().len();
    let bits: Vec<u32> = runner
        .run(
            KERNELS,
            "light_bvh_pmfs",
            &input(points, 0),
            n,
            (n as u32).div_ceil(WORKGROUP),
        )
        .expect("light_bvh_pmfs");
    bits.into_iter().map(f32::from_bits).collect()
}

#[test]
fn gpu_pmf_is_the_host_trees() {
    let runner = runner();
    let records = runner.scene().light_records();
    let host = light_bvh::build(records).expect("host tree");
    let points = points();
    let gpu = gpu_pmfs(&runner, &points);
    let lights = records.len();
    assert_eq!(lights, TRIANGLES + 3);
    for (k, &(p, n)) in points.iter().enumerate() {
        let mut sum = 0.0f64;
        let mut zeros = 0;
        for j in 0..lights {
            let g = gpu[k * lights + j];
            let h = host.pmf(p, n, j as u32);
            assert!(
                (g - h).abs() <= 2e-4 * h + 1e-9 && ((g == 0.0) == (h == 0.0)),
                "point {k} {p} {n}, light {j}: GPU pmf {g:e}, host {h:e}"
            );
            sum += g as f64;
            zeros += usize::from(g == 0.0);
        }
        let miss = host.miss_probability(p, n) as f64;
        eprintln!("point {k}: pmf sum {sum:.6} + miss {miss:.4}, {zeros} of {lights} lights 0");
        assert!(
            (sum + miss - 1.0).abs() < 1e-4,
            "point {k}: the pmfs sum to {sum}, the miss probability is {miss}"
        );
    }
}

#[test]
fn gpu_samples_follow_the_gpu_pmf() {
    let runner = runner();
    let lights = runner.scene().light_records().len();
    let points = points();
    let pmfs = gpu_pmfs(&runner, &points);
    let per_point = (SAMPLES * THREADS_PER_POINT) as usize;
    let threads = points.len() as u32 * THREADS_PER_POINT;
    let out: Vec<u32> = runner
        .run(
            KERNELS,
            "light_bvh_samples",
            &input(&points, 9),
            3 * per_point * points.len(),
            threads.div_ceil(WORKGROUP),
        )
        .expect("light_bvh_samples");
    for (k, pmf) in pmfs.chunks(lights).enumerate() {
        let mut counts = vec![0u64; lights + 1];
        for s in out[3 * k * per_point..3 * (k + 1) * per_point].chunks(3) {
            let (light, reported, recomputed) = (s[0], f32::from_bits(s[1]), f32::from_bits(s[2]));
            if light == NO_LIGHT {
                counts[lights] += 1;
                continue;
            }
            let l = light as usize;
            assert!(l < lights, "point {k}: sampled light {light} of {lights}");
            assert!(
                reported > 0.0 && (reported - recomputed).abs() <= 1e-5 * recomputed,
                "point {k}, light {l}: the sample reports pmf {reported:e}, light_bvh_pmf says \
                 {recomputed:e}"
            );
            assert!(
                (reported - pmf[l]).abs() <= 1e-5 * pmf[l],
                "point {k}, light {l}: the sample reports {reported:e}, the pmf kernel {:e}",
                pmf[l]
            );
            counts[l] += 1;
        }
        let chi2 = |pmf: &[f64]| {
            let miss = (1.0 - pmf.iter().sum::<f64>()).max(0.0);
            let expected: Vec<f64> = pmf
                .iter()
                .chain(std::iter::once(&miss))
                .map(|p| p * per_point as f64)
                .collect();
            let (chi2, cells) = pooled_chi_square(&counts, &expected);
            (chi2, chi_square_quantile(cells - 1, Z_ALPHA), cells)
        };
        let exact: Vec<f64> = pmf.iter().map(|&p| p as f64).collect();
        let (c, q, cells) = chi2(&exact);
        // Planted: the most probable light, the third, the fifth, ... 10% more probable,
        // renormalised over the lights.
        let lit: f64 = exact.iter().sum();
        let mut by_pmf: Vec<usize> = (0..lights).collect();
        by_pmf.sort_by(|&a, &b| exact[b].total_cmp(&exact[a]));
        let mut planted = exact.clone();
        for &j in by_pmf.iter().step_by(2) {
            planted[j] *= 1.1;
        }
        let scale = lit / planted.iter().sum::<f64>();
        planted.iter_mut().for_each(|p| *p *= scale);
        let (cp, qp, _) = chi2(&planted);
        eprintln!(
            "point {k}: chi2 {c:.1} over {cells} cells (0.9999 quantile {q:.1}); planted {cp:.1}; \
             misses {}",
            counts[lights]
        );
        assert!(cells > 20, "point {k}: only {cells} cells");
        assert!(
            c < q,
            "point {k}: samples do not follow the pmf: chi2 {c:.1} >= {q:.1}"
        );
        assert!(
            cp > qp,
            "point {k}: a planted 10% error passes: chi2 {cp:.1} <= {qp:.1}"
        );
    }
}

/// 500,000 emissive quads: a million emissive triangles (the most whose attributes fit
/// lavapipe's 128 MiB storage buffers), rendered at 48 x 48 by nee with either sampler.
#[test]
fn a_million_emitters_build_and_render() {
    let start = std::time::Instant::now();
    let glb = test_city(21, 500_000).expect("a city").to_glb();
    let scene = restir_scene::load_slice(&glb, None).expect("loading the city");
    let lights = LightTable::build(&scene);
    assert!(lights.len() >= 1_000_000, "{} lights", lights.len());
    let mut renderer = Renderer::new(common::gpu(), &scene, &lights).expect("uploading");
    let loaded = start.elapsed();
    let power = RenderSettings {
        width: 48,
        height: 48,
        spp: 64,
        seed: 4,
        method: Method::Nee,
        ..Default::default()
    };
    let bvh = RenderSettings {
        light_sampler: LightSampler::Bvh,
        ..power.clone()
    };
    let block = 16;
    let a = blocks_single(&mut renderer, &power, block);
    let rendered = start.elapsed();
    let b = blocks_single(&mut renderer, &bvh, block);
    eprintln!(
        "{} lights: generated, loaded and uploaded in {loaded:.1?}, power render {:.1?}, \
         BVH build and render {:.1?}",
        lights.len(),
        rendered - loaded,
        start.elapsed() - rendered
    );
    let z = bonferroni_z(a.mean.len(), 0.01);
    assert!(
        blocks_agree(
            "1M emitters, nee bvh against nee power",
            &b,
            &a,
            z,
            0.02,
            0.02
        ),
        "nee with the light BVH disagrees with nee with the power pmf"
    );
}
