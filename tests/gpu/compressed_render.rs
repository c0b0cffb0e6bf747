//! Quantized and meshopt-compressed glTF files render as their uncompressed sources: bundled
//! scenes and sample models packed by meshoptimizer's `gltfpack` at test time (installed by
//! .ci/run; missing, the test fails saying how to install it), rendered with `nee` at pixel
//! centres, against the same file packed with `-noq` (no quantization, no compression).
//!
//! - meshopt alone (`-noq -c`, `-noq -cc`) decodes exactly: the scene's triangles are the
//!   same up to the order of their corners, and the image is the same but for the noise of
//!   light samples on rotated emitters: the image mean within 0.5%, and per pixel the
//!   albedo and depth AOVs (no randomness at pixel centres) equal up to float rounding.
//! - quantized files (gltfpack's default 14-bit positions, 12-bit UVs, 8-bit normals and
//!   tangents; with `-c`, `-cc`) render with the image mean within 0.5% once the 2% of the
//!   pixels that differ most are left out (a glint on the polished water bottle moves a pixel
//!   with its normals; the whole mean within 2%), and per pixel the
//!   albedo and depth within what one quantization step moves them (but where a pixel's
//!   centre changes object at a silhouette: at most 2% of the pixels).
//! - per pixel, radiance within 5 standard errors of the two renders' difference plus 0.01%
//!   (float rounding; exact files) or 5% (quantized files), but at silhouettes (the same 1% /
//!   2% of the pixels).
//!
//! No Vulkan adapter is a loud failure, never a skip.

use crate::common;

#[path = "../../crates/restir-scene/tests/common/gltfpack.rs"]
#[allow(dead_code)] // the scene tests list of sources is not used here
mod gltfpack;

use glam::Vec3;
use restir_gpu::{Method, RenderOutput, RenderSettings, Renderer};
use restir_scene::{lights::LightTable, PunctualKind, PunctualLight, Scene};

const SIZE: u32 = 64;
const SPP: u32 = 64;

struct TempDir(std::path::PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn load(path: &std::path::Path) -> Scene {
    restir_scene::load_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `scene` rendered with `nee` at pixel centres from `camera_of`'s camera (the default
/// camera frames the bounds, which quantization moves a little), with `sun`, a directional
/// light from above left of the camera.
fn render(scene: &Scene, camera_of: &Scene, sun: bool) -> RenderOutput {
    let mut scene = scene.clone();
    scene.camera = camera_of.camera;
    let mut lights = LightTable::build(&scene);
    if sun {
        let c = scene.camera;
        scene.punctual_lights.push(PunctualLight {
            kind: PunctualKind::Directional,
            position: Vec3::ZERO,
            direction: (c.forward() - 0.6 * c.up() - 0.4 * c.right()).normalize(),
            intensity: Vec3::splat(3.0),
        });
        lights = LightTable::build(&scene);
    }
    let mut renderer = Renderer::new(common::gpu(), &scene, &lights).unwrap();
    let settings = RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: SPP,
        method: Method::Nee,
        pixel_centers: true,
        ..Default::default()
    };
    renderer.render(&settings, &mut |_| {}).unwrap()
}

fn mean(out: &RenderOutput) -> f64 {
    let sum: f64 = out.mean.iter().map(|p| (p[0] + p[1] + p[2]) as f64).sum();
    sum / (3 * out.mean.len()) as f64
}

/// Pixels whose albedo or depth AOV differ by more than `albedo` (absolute, any channel)
/// or `depth` (relative).
fn aov_mismatches(a: &RenderOutput, b: &RenderOutput, albedo: f32, depth: f32) -> usize {
    (0..a.albedo.len())
        .filter(|&i| {
            let da = (0..3)
                .map(|c| (a.albedo[i][c] - b.albedo[i][c]).abs())
                .fold(0.0, f32::max);
            let (za, zb) = (a.depth[i], b.depth[i]);
            let dz = (za - zb).abs() / za.abs().max(zb.abs()).max(1e-6);
            da > albedo || dz > depth || !(da.is_finite() && dz.is_finite())
        })
        .count()
}

/// The relative difference of the two images' means without the `drop` pixels whose
/// radiance differs most.
fn trimmed_relative(a: &RenderOutput, b: &RenderOutput, drop: usize) -> f64 {
    let sum = |p: &[f32; 4]| (p[0] + p[1] + p[2]) as f64;
    let mut order: Vec<usize> = (0..a.mean.len()).collect();
    order.sort_by(|&i, &j| {
        let d = |k: usize| (sum(&a.mean[k]) - sum(&b.mean[k])).abs();
        d(j).total_cmp(&d(i))
    });
    let keep = &order[drop.min(order.len())..];
    let (sa, sb): (f64, f64) = keep
        .iter()
        .map(|&k| (sum(&a.mean[k]), sum(&b.mean[k])))
        .fold((0.0, 0.0), |(x, y), (p, q)| (x + p, y + q));
    (sa - sb).abs() / sa
}

/// Pixels whose radiance differs by more than 5 standard errors of the difference (from the
/// two renders' per-pixel variances) plus `relative` of the larger value (quantization's
/// share: 8-bit normals tilt the shading a little).
fn radiance_mismatches(a: &RenderOutput, b: &RenderOutput, relative: f32) -> usize {
    let (na, nb) = (a.iterations as f32, b.iterations as f32);
    (0..a.mean.len())
        .filter(|&i| {
            (0..3).any(|c| {
                let (x, y) = (a.mean[i][c], b.mean[i][c]);
                let se = (a.variance[i][c] / na + b.variance[i][c] / nb).sqrt();
                let tolerance = 5.0 * se + relative * x.abs().max(y.abs()) + 1e-6;
                (x - y).abs() > tolerance || !(x - y).is_finite()
            })
        })
        .count()
}

#[test]
fn compressed_files_render_as_their_sources() {
    let dir = TempDir(
        std::env::temp_dir().join(format!("restir-compressed-render-{}", std::process::id())),
    );
    std::fs::create_dir_all(&dir.0).unwrap();
    let root = gltfpack::repo_root();
    let sample = |n: &str, f: &str| root.join("tests/data/gltf-samples").join(n).join(f);
    // (name, file, lit by a sun: all but the Cornell box, which has its own light).
    let sources = [
        ("cornell-box", root.join("assets/cornell-box.gltf"), false),
        (
            "BoxTextured",
            sample("BoxTextured", "BoxTextured.glb"),
            true,
        ),
        (
            "WaterBottle",
            sample("WaterBottle", "WaterBottle.gltf"),
            true,
        ),
        (
            "NormalTangentMirrorTest",
            sample("NormalTangentMirrorTest", "NormalTangentMirrorTest.glb"),
            true,
        ),
    ];
    let pixels = (SIZE * SIZE) as usize;
    for (name, source, sun) in sources {
        let plain = load(&gltfpack::pack(
            &source,
            &dir.0,
            &format!("{name}-noq"),
            &["-noq"],
        ));
        let reference = render(&plain, &plain, sun);
        let reference_mean = mean(&reference);
        assert!(reference_mean > 0.0, "{name}: the reference image is black");
        let variants: [(&str, &[&str], bool); 5] = [
            ("noq-c", &["-noq", "-c"], true),
            ("noq-cc", &["-noq", "-cc"], true),
            ("q", &[], false),
            ("q-c", &["-c"], false),
            ("q-cc", &["-cc"], false),
        ];
        for (tag, flags, exact) in variants {
            let packed = load(&gltfpack::pack(
                &source,
                &dir.0,
                &format!("{name}-{tag}"),
                flags,
            ));
            let out = render(&packed, &plain, sun);
            let m = mean(&out);
            let relative = (m - reference_mean).abs() / reference_mean;
            // Exact decoding: float rounding only (rotated corners interpolate in another
            // order). Quantized: 8-bit normals tilt the shading by up to ~0.5 degree and
            // 12-bit UVs move a texel lookup by up to half a step; the depth moves by one
            // position step over the scene's size.
            let (albedo, depth, allowed) = if exact {
                (1e-4, 1e-4, pixels / 100)
            } else {
                (0.1, 2e-3, pixels / 50)
            };
            let bad = aov_mismatches(&reference, &out, albedo, depth);
            let noisy = radiance_mismatches(&reference, &out, if exact { 1e-4 } else { 0.05 });
            let trimmed = trimmed_relative(&reference, &out, allowed);
            eprintln!(
                "{name} {tag}: mean {m} vs {reference_mean} ({relative:.5}, trimmed {trimmed:.5}), {bad} AOV and \
                 {noisy} radiance mismatches"
            );
            // Quantized: a glint on a polished surface moves a pixel with the normals, so
            // the whole image's mean is held to 2%, and to 0.5% without the `allowed` pixels
            // that differ most (those the per-pixel checks let pass).
            let whole = if exact { 0.005 } else { 0.02 };
            assert!(
                relative <= whole && trimmed <= 0.005,
                "{name} {flags:?}: the image mean {m} differs from the source's \
                 {reference_mean} by {:.3}% (at most {}%), by {:.3}% without the {allowed} \
                 pixels that differ most (at most 0.5%)",
                relative * 100.0,
                whole * 100.0,
                trimmed * 100.0
            );
            assert!(
                bad <= allowed,
                "{name} {flags:?}: {bad} of {pixels} pixels' albedo or depth differ from the \
                 source's by more than {albedo} / {depth} (relative) (at most {allowed} may, \
                 at silhouettes)"
            );
            assert!(
                noisy <= allowed,
                "{name} {flags:?}: {noisy} of {pixels} pixels differ from the source's by more \
                 than their noise allows (at most {allowed} may, at silhouettes)"
            );
        }
    }
}
