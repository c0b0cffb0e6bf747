//! Closed-form scenes rendered with the NEE baseline on the GPU: a Lambertian plane (albedo
//! 0.5) seen by an oblique camera under a point light, a spot light, a directional light, an
//! emissive quad (exact polygon irradiance, Lambert's formula) and all four together. Each
//! pixel's reference is the closed-form radiance averaged over the pixel's square (8 x 8
//! points: the box filter), and the render must put at least 99% of the plane's pixels within
//! 3 standard errors of it (the errors from the iterations' own variance) and its mean within
//! 0.5%. A quad facing away from the plane must give exactly 0. A glossy plane (the glTF
//! metallic-roughness BRDF, dielectric and metal, roughness 0.05-1) under the point light
//! must match f cos I / d^2 the same way, and two planted BRDF errors must not.

use crate::common;

use std::f32::consts::{FRAC_PI_2, PI};

use glam::{Mat4, Quat, Vec3};
use restir_gpu::{Method, RenderOutput, RenderSettings, Renderer};
use restir_scene::{
    generate::{look_at, GltfBuilder, MaterialDesc},
    lights::{luminance, LightTable},
};

const SIZE: u32 = 48;
const ALBEDO: f32 = 0.5;
const PLANE_HALF: f32 = 10.0;
const EYE: Vec3 = Vec3::new(0.0, 4.0, 4.0);
const YFOV: f32 = 40.0 * PI / 180.0;

const POINT_POS: Vec3 = Vec3::new(0.5, 2.0, -0.5);
const POINT_RGB: Vec3 = Vec3::new(8.0, 6.4, 4.8);
const SPOT_POS: Vec3 = Vec3::new(-0.3, 3.0, 0.2);
const SPOT_RGB: Vec3 = Vec3::new(20.0, 20.0, 16.0);
const SPOT_INNER: f32 = 0.3;
const SPOT_OUTER: f32 = 0.6;
const SUN_RGB: Vec3 = Vec3::new(1.5, 1.4, 1.2);
const QUAD_LE: Vec3 = Vec3::new(12.0, 10.0, 8.0);
/// A 2 x 2 quad at height 5 above the origin: out of the camera's view.
const QUAD_Y: f32 = 5.0;

fn sun_direction() -> Vec3 {
    Vec3::new(0.3, -1.0, 0.2).normalize()
}

#[derive(Clone, Copy)]
struct Lights {
    point: bool,
    spot: bool,
    sun: bool,
    quad: Option<bool>, // Some(facing_down)
}

fn quad_corners(facing_down: bool) -> [Vec3; 4] {
    let c = [
        Vec3::new(-1.0, QUAD_Y, -1.0),
        Vec3::new(1.0, QUAD_Y, -1.0),
        Vec3::new(1.0, QUAD_Y, 1.0),
        Vec3::new(-1.0, QUAD_Y, 1.0),
    ];
    // (c0, c1, c2) turns clockwise seen from above: the normal points down.
    if facing_down {
        c
    } else {
        [c[0], c[3], c[2], c[1]]
    }
}

fn build(lights: Lights) -> restir_scene::Scene {
    build_with(lights, &MaterialDesc::diffuse("plane", Vec3::splat(ALBEDO)))
}

fn build_with(lights: Lights, plane: &MaterialDesc) -> restir_scene::Scene {
    let mut b = GltfBuilder::new();
    let plane = b.material(plane);
    let h = PLANE_HALF;
    b.quad(
        "plane",
        [
            Vec3::new(-h, 0.0, -h),
            Vec3::new(-h, 0.0, h),
            Vec3::new(h, 0.0, h),
            Vec3::new(h, 0.0, -h),
        ],
        plane,
    );
    b.camera(YFOV, look_at(EYE, Vec3::ZERO, Vec3::Y));
    if lights.point {
        b.point_light(POINT_RGB / 8.0, 8.0, Mat4::from_translation(POINT_POS));
    }
    if lights.spot {
        let down = Mat4::from_rotation_translation(Quat::from_rotation_x(-FRAC_PI_2), SPOT_POS);
        b.spot_light(SPOT_RGB / 20.0, 20.0, SPOT_INNER, SPOT_OUTER, down);
    }
    if lights.sun {
        b.directional_light(
            SUN_RGB / 1.5,
            1.5,
            look_at(Vec3::ZERO, sun_direction(), Vec3::Z),
        );
    }
    if let Some(down) = lights.quad {
        let m = b.material(&MaterialDesc::emitter("quad", QUAD_LE, Vec3::ZERO));
        b.quad("quad", quad_corners(down), m);
    }
    let scene = restir_scene::load_slice(b.to_gltf_embedded().as_bytes(), None).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    scene
}

/// Irradiance at plane point x (normal +Y) from the lights.
fn irradiance(lights: Lights, x: Vec3) -> Vec3 {
    let n = Vec3::Y;
    let mut e = Vec3::ZERO;
    if lights.point {
        let d = POINT_POS - x;
        e += POINT_RGB * n.dot(d.normalize()).max(0.0) / d.length_squared();
    }
    if lights.spot {
        let d = SPOT_POS - x;
        let cos_theta = (-d.normalize()).dot(-Vec3::Y);
        let t = ((cos_theta - SPOT_OUTER.cos()) / (SPOT_INNER.cos() - SPOT_OUTER.cos()))
            .clamp(0.0, 1.0);
        e += SPOT_RGB * t * t * n.dot(d.normalize()).max(0.0) / d.length_squared();
    }
    if lights.sun {
        // The quad (when present) casts the sun's shadow: the only occlusion in these scenes.
        let to_sun = -sun_direction();
        let p = x + to_sun * ((QUAD_Y - x.y) / to_sun.y);
        let shadowed = lights.quad.is_some() && p.x.abs() < 1.0 && p.z.abs() < 1.0;
        if !shadowed {
            e += SUN_RGB * n.dot(to_sun).max(0.0);
        }
    }
    if let Some(down) = lights.quad {
        // Lambert's formula for a uniform polygon: E = Le/2 sum_i theta_i (n . u_i), one-sided.
        let c = quad_corners(down);
        let front = (c[1] - c[0]).cross(c[2] - c[0]);
        if front.dot(x - c[0]) > 0.0 {
            let mut sum = 0.0f64;
            for i in 0..4 {
                let a = (c[i] - x).as_dvec3().normalize();
                let b = (c[(i + 1) % 4] - x).as_dvec3().normalize();
                let theta = a.dot(b).clamp(-1.0, 1.0).acos();
                sum += theta * n.as_dvec3().dot(a.cross(b).normalize());
            }
            e += QUAD_LE * (0.5 * sum.abs()) as f32;
        }
    }
    e
}

/// The reference image: closed-form radiance averaged over each pixel (32 x 32 points, fine enough for the
/// shadow edge), and a
/// mask of the pixels whose whole square sees the plane.
fn reference(lights: Lights) -> (Vec<Vec3>, Vec<bool>) {
    reference_with(|x| irradiance(lights, x) * (ALBEDO / PI))
}

/// The reference image of outgoing radiance `radiance(x)` towards the camera from plane
/// point x, averaged over each pixel, and the mask of pixels that see only the plane.
fn reference_with(radiance: impl Fn(Vec3) -> Vec3) -> (Vec<Vec3>, Vec<bool>) {
    let forward = (Vec3::ZERO - EYE).normalize();
    let right = forward.cross(Vec3::Y).normalize();
    let up = right.cross(forward);
    let tan_half = (0.5 * YFOV).tan();
    let mut image = Vec::new();
    let mut mask = Vec::new();
    for py in 0..SIZE {
        for px in 0..SIZE {
            let mut sum = Vec3::ZERO;
            let mut all_plane = true;
            const S: u32 = 32;
            for sy in 0..S {
                for sx in 0..S {
                    let fx = px as f32 + (sx as f32 + 0.5) / S as f32;
                    let fy = py as f32 + (sy as f32 + 0.5) / S as f32;
                    let ndc_x = (2.0 * fx / SIZE as f32 - 1.0) * tan_half;
                    let ndc_y = (1.0 - 2.0 * fy / SIZE as f32) * tan_half;
                    let dir = (forward + ndc_x * right + ndc_y * up).normalize();
                    let t = -EYE.y / dir.y;
                    let x = EYE + t * dir;
                    if !(t > 0.0 && x.x.abs() < PLANE_HALF && x.z.abs() < PLANE_HALF) {
                        all_plane = false;
                        continue;
                    }
                    sum += radiance(x);
                }
            }
            image.push(sum / (S * S) as f32);
            mask.push(all_plane);
        }
    }
    (image, mask)
}

fn render(lights: Lights, spp: u32) -> RenderOutput {
    render_with(lights, spp, Method::Nee)
}

fn render_with(lights: Lights, spp: u32, method: Method) -> RenderOutput {
    render_scene(&build(lights), spp, method)
}

fn render_scene(scene: &restir_scene::Scene, spp: u32, method: Method) -> RenderOutput {
    let table = LightTable::build(scene);
    let mut renderer = Renderer::new(common::gpu(), scene, &table).unwrap();
    let settings = RenderSettings {
        width: SIZE,
        height: SIZE,
        spp,
        seed: 7,
        method,
        ..Default::default()
    };
    renderer.render(&settings, &mut |_| {}).unwrap()
}

/// Fraction of plane pixels within 3 standard errors (every channel), and the ratio of the
/// mean luminances (render / reference).
fn compare(out: &RenderOutput, reference: &[Vec3], mask: &[bool]) -> (f64, f64) {
    let n = out.iterations as f32;
    let (mut inside, mut count) = (0usize, 0usize);
    let (mut sum_render, mut sum_ref) = (0.0f64, 0.0f64);
    for i in 0..reference.len() {
        if !mask[i] {
            continue;
        }
        count += 1;
        let r = Vec3::from_slice(&out.mean[i][..3]);
        let b = reference[i];
        sum_render += luminance(r) as f64;
        sum_ref += luminance(b) as f64;
        let ok = (0..3).all(|c| {
            // A relative floor of 1e-4 stands for f32 rounding where the estimate has (almost)
            // no variance (a directional light on a plane is the same everywhere).
            let se = (out.variance[i][c] / n).sqrt().max(1e-4 * b[c]);
            (r[c] - b[c]).abs() <= 3.0 * se
        });
        inside += ok as usize;
    }
    assert!(
        count > reference.len() / 2,
        "the plane fills most of the image ({count} pixels)"
    );
    (inside as f64 / count as f64, sum_render / sum_ref)
}

fn check(lights: Lights, spp: u32, name: &str) {
    check_with(lights, spp, name, Method::Nee);
}

fn check_with(lights: Lights, spp: u32, name: &str, method: Method) {
    let out = render_with(lights, spp, method);
    let (reference, mask) = reference(lights);
    let (fraction, ratio) = compare(&out, &reference, &mask);
    eprintln!(
        "{name}: {:.2}% of pixels within 3 SE, mean ratio {ratio:.5}",
        100.0 * fraction
    );
    assert!(
        fraction >= 0.99,
        "{name}: only {:.2}% within 3 SE",
        100.0 * fraction
    );
    assert!((ratio - 1.0).abs() <= 0.005, "{name}: mean ratio {ratio}");
}

const NONE: Lights = Lights {
    point: false,
    spot: false,
    sun: false,
    quad: None,
};

#[test]
fn point_light_on_a_plane() {
    check(
        Lights {
            point: true,
            ..NONE
        },
        64,
        "point",
    );
}

#[test]
fn spot_light_on_a_plane() {
    check(Lights { spot: true, ..NONE }, 64, "spot");
}

#[test]
fn directional_light_on_a_plane() {
    check(Lights { sun: true, ..NONE }, 16, "directional");
}

#[test]
fn emissive_quad_on_a_plane() {
    check(
        Lights {
            quad: Some(true),
            ..NONE
        },
        256,
        "quad",
    );
}

#[test]
fn all_lights_together_on_a_plane() {
    // The spot light gets about 1% of the power-proportional pmf: enough iterations that
    // every pixel samples it a few dozen times and the per-pixel errors are near-normal.
    check(
        Lights {
            point: true,
            spot: true,
            sun: true,
            quad: Some(true),
        },
        2048,
        "all",
    );
}

#[test]
fn quad_facing_away_gives_exactly_zero() {
    let out = render(
        Lights {
            quad: Some(false),
            ..NONE
        },
        16,
    );
    let max = out
        .mean
        .iter()
        .flat_map(|p| p[..3].iter().copied())
        .fold(0.0f32, f32::max);
    assert_eq!(max, 0.0, "a one-sided emitter facing away lights nothing");
    // The same quad facing the plane does light it: the zero is not an empty render.
    let lit = render(
        Lights {
            quad: Some(true),
            ..NONE
        },
        4,
    );
    assert!(lit.mean.iter().any(|p| p[0] > 0.01));
}

/// The planted errors this test is meant to catch: a reference without the receiver's cosine
/// or with a wrong albedo must fail against the same render.
/// RIS whose candidates include BSDF samples (restir's initial RIS with no reuse: 4 light
/// and 2 BSDF candidates, weighted by the MIS of both strategies), against the same closed
/// forms.
#[test]
fn ris_with_bsdf_candidates_matches_the_closed_forms() {
    let ris = Method::Restir(restir_gpu::RestirSettings {
        candidates: 4,
        bsdf_candidates: 2,
        spatial_passes: 0,
        reuse_iterations: false,
        visibility: restir_gpu::Visibility::Reuse,
        shading: restir_gpu::Shading::Selected,
        ..Default::default()
    });
    let quad = Lights {
        quad: Some(true),
        ..NONE
    };
    check_with(quad, 256, "quad, ris with BSDF candidates", ris);
    let all = Lights {
        point: true,
        spot: true,
        sun: true,
        quad: Some(true),
    };
    check_with(all, 1024, "all lights, ris with BSDF candidates", ris);
}

#[test]
fn the_comparison_rejects_a_missing_cosine() {
    let lights = Lights {
        point: true,
        quad: Some(true),
        ..NONE
    };
    let out = render(lights, 64);
    let (mut reference, mask) = reference(lights);
    for r in reference.iter_mut() {
        *r *= 1.0 / 0.7; // as if a cos of about 45 degrees had been dropped
    }
    let (fraction, ratio) = compare(&out, &reference, &mask);
    assert!(
        fraction < 0.5 && (ratio - 1.0).abs() > 0.005,
        "{fraction} {ratio}"
    );
}

/// A glossy plane under the point light: each pixel is exactly the pixel's mean of
/// f(wo, wi) cos I / d^2 with the glTF metallic-roughness BRDF (restir_math::brdf), over
/// roughness 0.05-1 for a dielectric and a metal. Two planted errors in the closed form must
/// fail the same test: the Fresnel term missing (f = diffuse + D V for the dielectric, D V for
/// the metal), and
/// alpha = roughness instead of roughness^2.
#[test]
fn ggx_plane_under_a_point_light() {
    use restir_math::brdf::{ggx_d, smith_visibility, MetalRough};
    #[derive(Clone, Copy, PartialEq, Debug)]
    enum Planted {
        None,
        NoFresnel,
        AlphaIsRoughness,
    }
    let radiance = |m: MetalRough, planted: Planted, x: Vec3| -> Vec3 {
        let n = Vec3::Y;
        let (wo, d) = ((EYE - x).normalize(), POINT_POS - x);
        let wi = d.normalize();
        let f = match planted {
            Planted::None => m.eval(n, wo, wi),
            Planted::AlphaIsRoughness => MetalRough {
                roughness: m.roughness.sqrt(),
                ..m
            }
            .eval(n, wo, wi),
            Planted::NoFresnel => {
                let h = (wo + wi).normalize();
                let alpha = m.alpha();
                let spec = ggx_d(n.dot(h), alpha) * smith_visibility(n.dot(wi), n.dot(wo), alpha);
                // The specular term D V without its F, the diffuse without its (1 - F).
                let dielectric = m.base_color / PI + Vec3::splat(spec);
                dielectric * (1.0 - m.metallic) + Vec3::splat(spec) * m.metallic
            }
        };
        f * n.dot(wi).max(0.0) * POINT_RGB / d.length_squared()
    };
    let lights = Lights {
        point: true,
        ..NONE
    };
    for metallic in [0.0, 1.0] {
        for roughness in [0.05, 0.2, 0.5, 1.0] {
            let m = MetalRough {
                base_color: if metallic == 1.0 {
                    Vec3::new(1.0, 0.78, 0.34)
                } else {
                    Vec3::new(0.3, 0.5, 0.8)
                },
                metallic,
                roughness,
                specular: 1.0,
            };
            let desc = MaterialDesc {
                name: Some("glossy".into()),
                base_color: m.base_color.extend(1.0),
                metallic,
                roughness,
                ..Default::default()
            };
            let out = render_scene(&build_with(lights, &desc), 256, Method::Nee);
            let name = format!("metallic {metallic} roughness {roughness}");
            for planted in [Planted::None, Planted::NoFresnel, Planted::AlphaIsRoughness] {
                if planted == Planted::AlphaIsRoughness && roughness == 1.0 {
                    continue; // sqrt(1) = 1: nothing is planted
                }
                let (reference, mask) = reference_with(|x| radiance(m, planted, x));
                let (fraction, ratio) = compare(&out, &reference, &mask);
                eprintln!(
                    "{name} {planted:?}: {:.2}% of pixels within 3 SE, mean ratio {ratio:.5}",
                    100.0 * fraction
                );
                if planted == Planted::None {
                    assert!(
                        fraction >= 0.99,
                        "{name}: only {:.2}% within 3 SE",
                        100.0 * fraction
                    );
                    // The image mean's standard error: a sharp highlight falls inside one
                    // pixel and carries much of the mean (the channels' errors are taken as
                    // fully correlated, an upper bound).
                    let (mut sum_ref, mut var) = (0.0f64, 0.0f64);
                    for i in (0..reference.len()).filter(|&i| mask[i]) {
                        sum_ref += luminance(reference[i]) as f64;
                        let sd = Vec3::from_slice(&out.variance[i][..3]).map(f32::sqrt);
                        var += (luminance(sd) as f64).powi(2) / out.iterations as f64;
                    }
                    let rel_se = var.sqrt() / sum_ref;
                    assert!(
                        (ratio - 1.0).abs() <= 3.0 * rel_se + 0.005,
                        "{name}: mean ratio {ratio}, standard error {rel_se:.2e}"
                    );
                } else {
                    assert!(
                        fraction < 0.9,
                        "{name}: the planted {planted:?} passes with {:.2}% within 3 SE",
                        100.0 * fraction
                    );
                }
            }
        }
    }
}
