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
//!   tangents; with `-c`, `-cc`) render with the image mean within 0.5%, and per pixel the
//!   albedo and depth within what one quantization step moves them (but where a pixel's
//!   centre changes object at a silhouette: at most 2% of the pixels).
//!
//! No Vulkan adapter is a loud failure, never a skip.

mod common;

#[path = "../crates/restir-scene/tests/common/gltfpack.rs"]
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
/// camera frames the bounds, which quantization moves a little), lit by a directional light
/// when it has none.
fn render(scene: &Scene, camera_of: &Scene) -> RenderOutput {
    let mut scene = scene.clone();
    scene.camera = camera_of.camera;
    let mut lights = LightTable::build(&scene);
    if lights.is_empty() {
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

#[test]
fn compressed_files_render_as_their_sources() {
    let dir = TempDir(
        std::env::temp_dir().join(format!("restir-compressed-render-{}", std::process::id())),
    );
    std::fs::create_dir_all(&dir.0).unwrap();
    let root = gltfpack::repo_root();
    let sample = |n: &str, f: &str| root.join("tests/data/gltf-samples").join(n).join(f);
    let sources = [
        ("cornell-box", root.join("assets/cornell-box.gltf")),
        ("BoxTextured", sample("BoxTextured", "BoxTextured.glb")),
        ("WaterBottle", sample("WaterBottle", "WaterBottle.gltf")),
        (
            "NormalTangentMirrorTest",
            sample("NormalTangentMirrorTest", "NormalTangentMirrorTest.glb"),
        ),
    ];
    let pixels = (SIZE * SIZE) as usize;
    for (name, source) in sources {
        let plain = load(&gltfpack::pack(
            &source,
            &dir.0,
            &format!("{name}-noq"),
            &["-noq"],
        ));
        let reference = render(&plain, &plain);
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
            let out = render(&packed, &plain);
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
            eprintln!(
                "{name} {tag}: mean {m} vs {reference_mean} ({relative:.5}), {bad} AOV mismatches"
            );
            assert!(
                relative <= 0.005,
                "{name} {flags:?}: the image mean {m} differs from the source's \
                 {reference_mean} by {:.3}%",
                relative * 100.0
            );
            assert!(
                bad <= allowed,
                "{name} {flags:?}: {bad} of {pixels} pixels' albedo or depth differ from the \
                 source's by more than {albedo} / {depth} (relative) (at most {allowed} may, \
                 at silhouettes)"
            );
        }
    }
}
