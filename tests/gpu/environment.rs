//! The environment light on the GPU against closed forms and the CPU's map
//! (restir_scene::environment, whose own tests check its sampling and pdf):
//! - a diffuse plane under a constant sky reflects albedo x Le, for nee, ris and restir, with
//!   and without indirect light (nothing above the plane: the bounces escape), and the sky
//!   pixels show Le itself;
//! - a small bright patch of an otherwise dim map: the importance-sampled map gives at least
//!   10x lower variance than the same map sampled uniformly on the sphere, with the same mean;
//! - the camera sees, through every sky pixel, the texel the CPU looks up for that direction,
//!   the map rotated.
//! - a plane under a bright patch over a dim sky, black below the horizon and rotated: nee,
//!   ris, restir and restir with a BSDF candidate give albedo / pi x the exact irradiance of
//!   the piecewise-constant map.

use crate::common;

use std::f32::consts::PI;

use glam::Vec3;
use restir_gpu::{Method, RenderSettings, RestirSettings};
use restir_scene::{
    environment::Environment,
    generate::{look_at, GltfBuilder, MaterialDesc},
    Scene,
};

const SIZE: u32 = 32;
const ALBEDO: f32 = 0.5;
const PLANE_HALF: f32 = 10.0;
const EYE: Vec3 = Vec3::new(0.0, 2.0, 6.0);
const TARGET: Vec3 = Vec3::new(0.0, 1.2, 0.0);
const YFOV: f32 = 50.0 * PI / 180.0;
const SKY: Vec3 = Vec3::new(0.5, 0.6, 1.0);

/// A Lambert plane y = 0 (half size 10) seen from above, the horizon in the image.
fn plane(environment: Environment) -> Scene {
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::diffuse("plane", Vec3::splat(ALBEDO)));
    let h = PLANE_HALF;
    b.quad(
        "plane",
        [
            Vec3::new(-h, 0.0, -h),
            Vec3::new(-h, 0.0, h),
            Vec3::new(h, 0.0, h),
            Vec3::new(h, 0.0, -h),
        ],
        m,
    );
    b.camera(YFOV, look_at(EYE, TARGET, Vec3::Y));
    let mut scene = restir_scene::load_slice(b.to_gltf_embedded().as_bytes(), None).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    scene.environment = Some(environment);
    scene
}

fn settings(method: Method, max_depth: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: SIZE,
        height: SIZE,
        spp,
        seed: 5,
        method,
        max_depth,
        pixel_centers: true,
        ..Default::default()
    }
}

/// The camera ray's direction through the centre of pixel (x, y), as camera.wgsl makes it.
fn pixel_direction(scene: &Scene, x: u32, y: u32) -> Vec3 {
    let c = scene.camera;
    let tan_half = (0.5 * c.yfov).tan();
    let fx = x as f32 + 0.5;
    let fy = y as f32 + 0.5;
    let ndc_x = (2.0 * fx / SIZE as f32 - 1.0) * tan_half;
    let ndc_y = (1.0 - 2.0 * fy / SIZE as f32) * tan_half;
    (c.forward() + ndc_x * c.right() + ndc_y * c.up()).normalize()
}

/// Whether pixel (x, y)'s centre sees the plane.
fn sees_plane(scene: &Scene, x: u32, y: u32) -> bool {
    let d = pixel_direction(scene, x, y);
    let t = -EYE.y / d.y;
    let p = EYE + t * d;
    t > 0.0 && p.x.abs() < PLANE_HALF && p.z.abs() < PLANE_HALF
}

#[test]
fn a_diffuse_plane_under_a_constant_sky_reflects_albedo_times_le() {
    let scene = plane(Environment::constant(SKY, 1.0));
    let methods = [
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("restir", Method::Restir(RestirSettings::default())),
    ];
    for (name, method) in methods {
        for max_depth in [1, 3] {
            let out = common::render(&scene, &settings(method, max_depth, 64));
            let n = out.iterations as f64;
            let (mut plane_pixels, mut inside, mut sky_pixels) = (0usize, 0usize, 0usize);
            let (mut sum, mut sum_expected, mut var) = (0.0f64, 0.0f64, 0.0f64);
            for y in 0..SIZE {
                for x in 0..SIZE {
                    let i = (y * SIZE + x) as usize;
                    let m = Vec3::from_slice(&out.mean[i][..3]);
                    if !sees_plane(&scene, x, y) {
                        sky_pixels += 1;
                        assert!(
                            (m - SKY).abs().max_element() <= 1e-6,
                            "{name}: sky pixel ({x}, {y}) is {m}, not {SKY}"
                        );
                        continue;
                    }
                    plane_pixels += 1;
                    let expected = SKY * ALBEDO;
                    sum += m.x as f64 + m.y as f64 + m.z as f64;
                    sum_expected += expected.element_sum() as f64;
                    var += out.variance[i].iter().map(|&v| v as f64).sum::<f64>() / n;
                    inside += (0..3).all(|c| {
                        let se = (out.variance[i][c] as f64 / n).sqrt().max(1e-5);
                        (m[c] - expected[c]).abs() as f64 <= 3.0 * se
                    }) as usize;
                }
            }
            assert!(
                plane_pixels > 300 && sky_pixels > 100,
                "{plane_pixels} / {sky_pixels}"
            );
            let z = (sum - sum_expected) / var.sqrt();
            let ratio = sum / sum_expected;
            let fraction = inside as f64 / plane_pixels as f64;
            eprintln!(
                "{name}, max depth {max_depth}: mean ratio {ratio:.5} (z {z:+.2}), {:.2}% of plane pixels within 3 SE",
                100.0 * fraction
            );
            assert!(
                z.abs() <= 4.0 && (ratio - 1.0).abs() <= 5e-3,
                "{name}, max depth {max_depth}: mean ratio {ratio} (z = {z:.2})"
            );
            assert!(
                fraction >= 0.98,
                "{name}, max depth {max_depth}: only {:.2}% within 3 SE",
                100.0 * fraction
            );
        }
    }
}

/// A 64 x 32 map of radiance 0.05 with a 2 x 2 patch 4000x brighter at 45 degrees above the
/// horizon.
fn patch_texels() -> Vec<Vec3> {
    let (w, h) = (64usize, 32usize);
    let mut texels = vec![Vec3::splat(0.05); w * h];
    for y in 8..10 {
        for x in 20..22 {
            texels[y * w + x] = Vec3::splat(200.0);
        }
    }
    texels
}

#[test]
fn importance_sampling_a_bright_patch_beats_uniform_sampling() {
    let importance = Environment::from_texels(64, 32, patch_texels(), 1.0, 0.0).unwrap();
    // The same radiance with the tables of a constant map: uniform on the sphere.
    let mut uniform = Environment::constant(Vec3::ONE, 1.0);
    assert_eq!((uniform.width, uniform.height), (64, 32));
    uniform.texels = patch_texels();
    let mut stats = Vec::new();
    for (name, env) in [("importance", importance), ("uniform", uniform)] {
        let scene = plane(env);
        let out = common::render(&scene, &settings(Method::Nee, 1, 64));
        let n = out.iterations as f64;
        let (mut sum, mut var, mut count) = (0.0f64, 0.0f64, 0usize);
        for y in 0..SIZE {
            for x in 0..SIZE {
                if sees_plane(&scene, x, y) {
                    let i = (y * SIZE + x) as usize;
                    sum += out.mean[i][1] as f64;
                    var += out.variance[i][1] as f64;
                    count += 1;
                }
            }
        }
        let mean = sum / count as f64;
        let variance = var / count as f64;
        let se = (variance / n / count as f64).sqrt();
        eprintln!("{name}: mean {mean:.5} (se {se:.2e}), mean per-pixel variance {variance:.4e}");
        stats.push((mean, variance, se));
    }
    let (importance, uniform) = (stats[0], stats[1]);
    let ratio = uniform.1 / importance.1;
    eprintln!("variance ratio uniform / importance: {ratio:.1}");
    assert!(
        ratio >= 10.0,
        "importance sampling lowered the variance only {ratio:.2}x"
    );
    let z = (importance.0 - uniform.0) / (importance.2.powi(2) + uniform.2.powi(2)).sqrt();
    assert!(z.abs() <= 4.0, "the means differ: z = {z:.2}");
}

#[test]
fn the_camera_sees_the_texel_the_cpu_looks_up() {
    // Texels of distinct values, the map turned by 60 degrees.
    let (w, h) = (16u32, 8u32);
    let texels = (0..w * h)
        .map(|i| Vec3::new(1.0 + i as f32, 0.5 + (i % 7) as f32, 2.0 + (i % 5) as f32))
        .collect();
    let env = Environment::from_texels(w, h, texels, 1.0, 60.0).unwrap();
    let scene = plane(env.clone());
    let out = common::render(&scene, &settings(Method::Nee, 1, 1));
    let (mut sky, mut same) = (0usize, 0usize);
    for y in 0..SIZE {
        for x in 0..SIZE {
            if sees_plane(&scene, x, y) {
                continue;
            }
            sky += 1;
            let i = (y * SIZE + x) as usize;
            let gpu = Vec3::from_slice(&out.mean[i][..3]);
            let cpu = env.radiance(pixel_direction(&scene, x, y));
            same += ((gpu - cpu).abs().max_element() <= 1e-4 * cpu.max_element()) as usize;
        }
    }
    eprintln!("{same} of {sky} sky pixels match the CPU's texel");
    assert!(sky > 100);
    // Directions within rounding of a texel border may land on either side.
    assert!(
        same as f64 >= 0.97 * sky as f64,
        "only {same} of {sky} sky pixels show the CPU's texel"
    );
}

/// A map of a bright patch over a dim sky, black below the horizon band (rows 20-31: light
/// sampling never picks them).
fn patch_with_black_rows() -> Environment {
    let mut texels = patch_texels();
    for t in texels.iter_mut().skip(20 * 64) {
        *t = Vec3::ZERO;
    }
    Environment::from_texels(64, 32, texels, 1.0, 30.0).unwrap()
}

/// The irradiance from `env` on an upward-facing plane, exactly: each texel is constant over
/// its (phi, theta) rectangle, on which the integral of cos theta over solid angle is
/// (2 pi / W) (sin^2 theta_1 - sin^2 theta_0) / 2, theta clipped to the upper hemisphere.
fn irradiance_from(env: &Environment) -> Vec3 {
    let (w, h) = (env.width as usize, env.height as usize);
    let mut sum = Vec3::ZERO;
    for y in 0..h {
        let theta = |row: usize| {
            (row as f64 * std::f64::consts::PI / h as f64).min(std::f64::consts::FRAC_PI_2)
        };
        let band = (theta(y + 1).sin().powi(2) - theta(y).sin().powi(2)) / 2.0;
        for x in 0..w {
            sum += env.texels[y * w + x] * (band * 2.0 * std::f64::consts::PI / w as f64) as f32;
        }
    }
    sum
}

#[test]
fn a_plane_under_a_bright_patch_matches_the_exact_integral() {
    let env = patch_with_black_rows();
    let expected = irradiance_from(&env) * (ALBEDO / PI);
    let scene = plane(env);
    let methods = [
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("restir", Method::Restir(RestirSettings::default())),
        (
            "restir, a BSDF candidate",
            Method::Restir(RestirSettings {
                bsdf_candidates: 1,
                ..Default::default()
            }),
        ),
    ];
    for (name, method) in methods {
        let out = common::render(&scene, &settings(method, 1, 64));
        let n = out.iterations as f64;
        let (mut sum, mut var, mut count, mut inside) = (0.0f64, 0.0f64, 0usize, 0usize);
        for y in 0..SIZE {
            for x in 0..SIZE {
                if !sees_plane(&scene, x, y) {
                    continue;
                }
                let i = (y * SIZE + x) as usize;
                let m = out.mean[i][1] as f64;
                let v = out.variance[i][1] as f64 / n;
                sum += m;
                var += v;
                count += 1;
                inside += ((m - expected.y as f64).abs() <= 3.0 * v.sqrt()) as usize;
            }
        }
        let mean = sum / count as f64;
        let z = (sum - count as f64 * expected.y as f64) / var.sqrt();
        let fraction = inside as f64 / count as f64;
        eprintln!(
            "{name}: mean {mean:.5} against {:.5} (z {z:+.2}), {:.2}% of plane pixels within 3 SE",
            expected.y,
            100.0 * fraction
        );
        // restir's neighbours share samples: its pixels' errors are correlated, so its z is
        // wider than independent pixels' would be.
        let z_limit = if name.starts_with("restir") { 6.0 } else { 4.0 };
        assert!(
            z.abs() <= z_limit && (mean / expected.y as f64 - 1.0).abs() <= 0.01,
            "{name}: mean {mean} against {} (z = {z:.2})",
            expected.y
        );
        assert!(
            fraction >= 0.97,
            "{name}: only {:.2}% within 3 SE",
            100.0 * fraction
        );
    }
}
