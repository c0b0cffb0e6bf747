//! The path tracer (`--max-depth`) against closed forms: the furnace of a closed box whose
//! walls all emit Le and reflect as Lambert albedo a, seen from inside. Light that has
//! scattered k times contributes Le a^k, so with max depth N (N scattering vertices) every
//! pixel is Le (1 - a^(N+1)) / (1 - a): the emission seen, the direct light of the first hit
//! (the method's: nee, ris or restir) and N - 1 bounces of the path tracer. Each render must
//! put its mean within 4 standard errors (and 0.3%) of that and 97% of its pixels within 3
//! (not 99%: past the roulette's first vertex the estimates are heavy-tailed, and 64
//! iterations' sample variance underestimates their spread);
//! Russian roulette must leave the mean where it is, and a planted roulette that forgets to
//! divide by the survival probability must not.

use crate::common;

use std::f32::consts::PI;

use glam::Vec3;
use restir_gpu::{Method, RenderOutput, RenderSettings, RestirSettings};
use restir_scene::{
    generate::{look_at, GltfBuilder, MaterialDesc},
    Scene,
};

const SIZE: u32 = 32;
const LE: f32 = 1.0;

/// A closed cube [-1, 1]^3 of six inward-facing quads, each emitting `LE` and reflecting as
/// Lambert `albedo`, with the camera at its centre looking at the middle of the -Z wall (60
/// degrees: the image stays 0.4 from the wall's edges, near which light sampling alone, as ris
/// does, has the adjacent walls' 1/d^2 fireflies).
fn closed_box(albedo: f32) -> Scene {
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::emitter(
        "wall",
        Vec3::splat(LE),
        Vec3::splat(albedo),
    ));
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            // The wall at coordinate `sign` on `axis`; its normal points inward (-sign).
            let mut n = Vec3::ZERO;
            n[axis] = -sign;
            let (u, v) = {
                let mut u = Vec3::ZERO;
                u[(axis + 1) % 3] = 1.0;
                let mut v = Vec3::ZERO;
                v[(axis + 2) % 3] = 1.0;
                (u, v)
            };
            let c = -n;
            let mut corners = [c - u - v, c + u - v, c + u + v, c - u + v];
            // Counter-clockwise seen from the inside: the front face looks inward.
            if (corners[1] - corners[0])
                .cross(corners[2] - corners[0])
                .dot(n)
                < 0.0
            {
                corners.reverse();
            }
            b.quad("wall", corners, m);
        }
    }
    b.camera(60.0 * PI / 180.0, look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y));
    let scene = restir_scene::load_slice(b.to_gltf_embedded().as_bytes(), None).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    scene
}

/// Le (1 + a + ... + a^N).
fn furnace(albedo: f32, max_depth: u32) -> f64 {
    (0..=max_depth)
        .map(|k| LE as f64 * (albedo as f64).powi(k as i32))
        .sum()
}

fn settings(method: Method, max_depth: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: SIZE,
        height: SIZE,
        spp,
        seed: 3,
        method,
        max_depth,
        ..Default::default()
    }
}

/// The image's mean luminance, its standard error (from the pixels' own variances), and the
/// fraction of pixels within 3 standard errors of `expected` in every channel.
fn statistics(out: &RenderOutput, expected: f64) -> (f64, f64, f64) {
    let n = out.iterations as f64;
    let pixels = out.mean.len() as f64;
    let (mut sum, mut var, mut inside) = (0.0, 0.0, 0usize);
    for (m, v) in out.mean.iter().zip(&out.variance) {
        // Grey walls: every channel is the same estimate.
        sum += m[1] as f64;
        var += v[1] as f64 / n;
        inside += (0..3).all(|c| {
            let se = (v[c] as f64 / n).sqrt().max(1e-5 * expected);
            (m[c] as f64 - expected).abs() <= 3.0 * se
        }) as usize;
    }
    (sum / pixels, var.sqrt() / pixels, inside as f64 / pixels)
}

fn check(name: &str, out: &RenderOutput, expected: f64) {
    let (mean, se, fraction) = statistics(out, expected);
    let z = (mean - expected) / se;
    eprintln!(
        "{name}: mean {mean:.5} expected {expected:.5} (z {z:+.2}, se {:.2e}), {:.2}% of pixels within 3 SE",
        se,
        100.0 * fraction
    );
    assert!(
        z.abs() <= 4.0 && ((mean - expected) / expected).abs() <= 3e-3,
        "{name}: mean {mean} against {expected} (z = {z:.2})"
    );
    assert!(
        fraction >= 0.97,
        "{name}: only {:.2}% within 3 SE",
        100.0 * fraction
    );
}

fn methods() -> Vec<(&'static str, Method)> {
    vec![
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("restir", Method::Restir(RestirSettings::default())),
    ]
}

#[test]
fn a_closed_emissive_box_sums_the_geometric_series() {
    let albedo = 0.5;
    let scene = closed_box(albedo);
    for (name, method) in methods() {
        for max_depth in [1, 2, 4] {
            let out = common::render(&scene, &settings(method, max_depth, 64));
            check(
                &format!("{name}, max depth {max_depth}"),
                &out,
                furnace(albedo, max_depth),
            );
        }
    }
}

#[test]
fn russian_roulette_is_unbiased_and_a_planted_one_is_caught() {
    let albedo = 0.8;
    let max_depth = 12;
    let scene = closed_box(albedo);
    let expected = furnace(albedo, max_depth);
    let base = RenderSettings {
        rr_start: 2,
        ..settings(Method::Nee, max_depth, 64)
    };
    let out = common::render(&scene, &base);
    check("nee, roulette from vertex 2", &out, expected);
    // Fewer paths reach the deep vertices than without roulette.
    let no_roulette = common::render(
        &scene,
        &RenderSettings {
            rr_start: max_depth + 1,
            ..base.clone()
        },
    );
    check("nee, no roulette", &no_roulette, expected);
    assert!(
        out.rays.closest < no_roulette.rays.closest * 3 / 4,
        "roulette traced {} closest rays, without it {}",
        out.rays.closest,
        no_roulette.rays.closest
    );
    let planted = common::render(
        &scene,
        &RenderSettings {
            planted_rr_bias: true,
            ..base
        },
    );
    let (mean, se, _) = statistics(&planted, expected);
    eprintln!("planted roulette: mean {mean:.5} against {expected:.5}, se {se:.2e}");
    assert!(
        (expected - mean) / se > 10.0,
        "the planted roulette (no division by the survival probability) went unnoticed: mean {mean}, expected {expected}"
    );
}
