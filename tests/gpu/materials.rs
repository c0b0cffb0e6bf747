//! Material features on the GPU against closed forms, on generated glTF files (the loader's
//! path: MikkTSpace tangents, texture slots, alpha modes), rendered with `nee` at pixel
//! centres under a directional light (no randomness but the BSDF ray, which meets no emitter):
//! - a normal texture tilts the shading normal: a Lambertian floor whose constant normal map
//!   leans 30 degrees along +u is lit as `rho / pi E (n_mapped . l)`, not `(n_geometric . l)`;
//!   normalTexture.scale 0 gives the flat value back; a light below the geometric surface
//!   but above the mapped normal's horizon lights nothing (no leak through the surface);
//! - alpha mode MASK cuts out: an occluder whose texture is opaque on one half and clear on
//!   the other casts the shadow of its opaque half only (any-hit traversal), and the camera
//!   sees the floor through its clear half (closest-hit traversal); turned opaque, both fail.
//!
//! No Vulkan adapter is a loud failure, never a skip.

use crate::common;

use std::f32::consts::PI;
use std::io::Cursor;

use glam::{Vec2, Vec3, Vec4};
use restir_gpu::{Method, RenderOutput, RenderSettings, Renderer};
use restir_scene::{
    generate::{look_at, GltfBuilder, MaterialDesc, PrimitiveDesc, QUAD_INDICES},
    lights::LightTable,
    AlphaMode, Scene,
};

const SIZE: u32 = 32;
const FLOOR_ALBEDO: f32 = 0.5;
const SUN: f32 = 2.0;

fn png(width: u32, height: u32, texel: impl Fn(u32, u32) -> [u8; 4]) -> Vec<u8> {
    let img = image::RgbaImage::from_fn(width, height, |x, y| image::Rgba(texel(x, y)));
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
        .expect("encoding a PNG");
    bytes
}

/// A horizontal quad at height `y` over [-h, h]^2, facing up, with u = (x + h) / 2h and
/// v = (z + h) / 2h, and normals.
fn horizontal_quad(b: &mut GltfBuilder, name: &str, y: f32, h: f32, material: u32) {
    let positions = [
        Vec3::new(-h, y, -h),
        Vec3::new(-h, y, h),
        Vec3::new(h, y, h),
        Vec3::new(h, y, -h),
    ];
    let uvs = positions.map(|p| Vec2::new((p.x + h) / (2.0 * h), (p.z + h) / (2.0 * h)));
    let normals = [Vec3::Y; 4];
    let prim = PrimitiveDesc {
        normals: Some(&normals),
        uvs: Some(&uvs),
        ..PrimitiveDesc::triangles(&positions, &QUAD_INDICES, material)
    };
    let mesh = b.mesh_with(Some(name), &[prim]);
    b.node(Some(name), Some(mesh), glam::Mat4::IDENTITY);
}

fn load(b: &GltfBuilder) -> Scene {
    let scene = restir_scene::load_slice(b.to_gltf_embedded().as_bytes(), None).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    scene
}

fn render(scene: &Scene) -> RenderOutput {
    render_with(scene, restir_bvh::BvhLayout::default())
}

fn render_with(scene: &Scene, layout: restir_bvh::BvhLayout) -> RenderOutput {
    let lights = LightTable::build(scene);
    let mut renderer = Renderer::with_bvh(common::gpu(), scene, &lights, layout).unwrap();
    let settings = RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: 2,
        method: Method::Nee,
        pixel_centers: true,
        ..Default::default()
    };
    renderer.render(&settings, &mut |_| {}).unwrap()
}

/// The floor seen from above under a sun travelling along `sun_direction`, with a constant
/// normal map of tangent-space normal `mapped` (None: no normal texture) and `scale`.
fn normal_mapped_floor(mapped: Option<Vec3>, scale: f32, sun_direction: Vec3) -> Scene {
    let mut b = GltfBuilder::new();
    let mut desc = MaterialDesc::diffuse("floor", Vec3::splat(FLOOR_ALBEDO));
    if let Some(n) = mapped {
        let enc = (n * 0.5 + 0.5) * 255.0;
        let rgb = [
            enc.x.round() as u8,
            enc.y.round() as u8,
            enc.z.round() as u8,
            255,
        ];
        desc.normal_texture = Some(b.texture_png(&png(4, 4, |_, _| rgb)));
        desc.normal_scale = scale;
    }
    let floor = b.material(&desc);
    horizontal_quad(&mut b, "floor", 0.0, 4.0, floor);
    b.camera(
        0.6,
        look_at(
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, -1.0),
        ),
    );
    b.directional_light(
        Vec3::ONE,
        SUN,
        look_at(Vec3::ZERO, sun_direction, Vec3::new(0.0, 0.0, 1.0)),
    );
    load(&b)
}

/// Every pixel's red channel (all pixels see the floor).
fn pixels(out: &RenderOutput) -> Vec<f32> {
    out.mean.iter().map(|p| p[0]).collect()
}

fn assert_all_close(values: &[f32], expected: f32, what: &str) {
    let worst = values
        .iter()
        .map(|v| (v - expected).abs())
        .fold(0.0f32, f32::max);
    assert!(
        worst <= 2e-3 * expected.max(1e-3) + 1e-6,
        "{what}: a pixel is off by {worst} from {expected}"
    );
}

#[test]
fn a_normal_map_tilts_the_shading_normal() {
    // Tilted 30 degrees towards +u (+x on the floor: the MikkTSpace tangent).
    let theta = 30f32.to_radians();
    let mapped = Vec3::new(theta.sin(), 0.0, theta.cos());
    let world = Vec3::new(theta.sin(), theta.cos(), 0.0);
    let to_sun = Vec3::new(0.6, 1.0, 0.2).normalize();
    let sun_direction = -to_sun;
    let radiance = |n: Vec3| FLOOR_ALBEDO / PI * SUN * n.dot(to_sun).max(0.0);

    let tilted = pixels(&render(&normal_mapped_floor(
        Some(mapped),
        1.0,
        sun_direction,
    )));
    // The 8-bit encoding of the normal moves it by up to 1/255 per component.
    let expected = radiance(world);
    let worst = tilted
        .iter()
        .map(|v| (v - expected).abs() / expected)
        .fold(0.0f32, f32::max);
    assert!(
        worst < 0.01,
        "normal-mapped floor off by {worst:.4} (relative)"
    );
    let flat = radiance(Vec3::Y);
    assert!(
        (expected - flat).abs() > 0.1 * flat,
        "the test needs a normal map that changes the shading"
    );

    // No normal texture, and a normal texture of scale 0: the geometric normal's value.
    let plain = pixels(&render(&normal_mapped_floor(None, 1.0, sun_direction)));
    assert_all_close(&plain, flat, "no normal texture");
    let scaled = pixels(&render(&normal_mapped_floor(
        Some(mapped),
        0.0,
        sun_direction,
    )));
    let worst = scaled
        .iter()
        .map(|v| (v - flat).abs() / flat)
        .fold(0.0f32, f32::max);
    assert!(worst < 0.01, "normalTexture.scale 0 off by {worst:.4}");
}

#[test]
fn a_normal_map_does_not_let_light_through_the_surface() {
    // Tilted 60 degrees towards +u; the sun comes from +x, 10 degrees below the floor's
    // plane: above the mapped normal's horizon, below the geometric one.
    let theta = 60f32.to_radians();
    let mapped = Vec3::new(theta.sin(), 0.0, theta.cos());
    let below = 10f32.to_radians();
    let to_sun = Vec3::new(below.cos(), -below.sin(), 0.0);
    let world = Vec3::new(theta.sin(), theta.cos(), 0.0);
    assert!(world.dot(to_sun) > 0.3 && Vec3::Y.dot(to_sun) < 0.0);
    let out = render(&normal_mapped_floor(Some(mapped), 1.0, -to_sun));
    let max = pixels(&out).into_iter().fold(0.0f32, f32::max);
    assert_eq!(max, 0.0, "light from below the floor reached its top");
}

/// Occluder (red, its texture opaque where x < 0, clear where x > 0) over [-1, 1]^2 at
/// height 1 above a white floor, the sun at 45 degrees travelling along +x, the camera 5 above
/// looking down.
fn masked_occluder(mode: AlphaMode) -> Scene {
    let mut b = GltfBuilder::new();
    let floor = b.material(&MaterialDesc::diffuse("floor", Vec3::splat(FLOOR_ALBEDO)));
    let texture = b.texture_png(&png(64, 4, |x, _| {
        [255, 255, 255, if x < 32 { 255 } else { 0 }]
    }));
    let occluder = b.material(&MaterialDesc {
        base_color: Vec4::new(0.8, 0.1, 0.1, 1.0),
        base_color_texture: Some(texture),
        alpha_mode: mode,
        alpha_cutoff: Some(0.5),
        double_sided: true,
        ..MaterialDesc::diffuse("occluder", Vec3::ONE)
    });
    horizontal_quad(&mut b, "floor", 0.0, 6.0, floor);
    horizontal_quad(&mut b, "occluder", 1.0, 1.0, occluder);
    b.camera(
        1.2,
        look_at(
            Vec3::new(0.0, 5.0, 0.0),
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, -1.0),
        ),
    );
    let to_sun = Vec3::new(-1.0, 1.0, 0.0).normalize();
    b.directional_light(
        Vec3::ONE,
        SUN,
        look_at(Vec3::ZERO, -to_sun, Vec3::new(0.0, 0.0, 1.0)),
    );
    load(&b)
}

/// What a camera ray through the centre of pixel (px, py) sees, in closed form: the
/// occluder's opaque half (its lit red), or the floor, lit unless the occluder's opaque half
/// (or, when `opaque`, all of it) lies between it and the sun. None near an edge.
fn expected_pixel(scene: &Scene, px: u32, py: u32, opaque: bool) -> Option<f32> {
    let c = scene.camera;
    let tan_half = (0.5 * c.yfov).tan();
    let ndc = Vec2::new(
        (2.0 * (px as f32 + 0.5) / SIZE as f32 - 1.0) * tan_half,
        (1.0 - 2.0 * (py as f32 + 0.5) / SIZE as f32) * tan_half,
    );
    let dir = (c.forward() + ndc.x * c.right() + ndc.y * c.up()).normalize();
    let origin = c.position();
    let at = |y: f32| origin + dir * ((y - origin.y) / dir.y);
    let near_edge = |p: Vec3| {
        let m = 0.15;
        (p.x.abs() - 1.0).abs() < m || (p.z.abs() - 1.0).abs() < m || p.x.abs() < m
    };
    let inside = |p: Vec3| p.x.abs() < 1.0 && p.z.abs() < 1.0;
    let on_occluder = at(1.0);
    if near_edge(on_occluder) {
        return None;
    }
    let to_sun = Vec3::new(-1.0, 1.0, 0.0).normalize();
    let lit = |cos: f32| SUN * cos / PI;
    if inside(on_occluder) && (opaque || on_occluder.x < 0.0) {
        // Red base colour 0.8 times the white texel, lit from above at 45 degrees.
        return Some(0.8 * lit(to_sun.y));
    }
    let floor = at(0.0);
    // The sun ray from the floor point crosses the occluder's plane at x + 1.
    let crossing = floor + to_sun * (1.0 / to_sun.y);
    if near_edge(crossing) {
        return None;
    }
    let shadowed = inside(crossing) && (opaque || crossing.x < 0.0);
    Some(if shadowed {
        0.0
    } else {
        FLOOR_ALBEDO * lit(to_sun.y)
    })
}

/// (pixels checked, pixels off by more than 1e-3 relative) of `out` against the closed form
/// of `opaque`.
fn mismatches(scene: &Scene, out: &RenderOutput, opaque: bool) -> (usize, usize) {
    let (mut checked, mut off) = (0, 0);
    for py in 0..SIZE {
        for px in 0..SIZE {
            if let Some(e) = expected_pixel(scene, px, py, opaque) {
                checked += 1;
                let r = out.mean[(py * SIZE + px) as usize][0];
                if (r - e).abs() > 1e-3 * e.max(0.01) {
                    off += 1;
                }
            }
        }
    }
    (checked, off)
}

/// Every traversal, the hardware ray queries' candidate confirmation included.
#[test]
fn alpha_mask_cuts_out_shadows_and_view_with_every_bvh_layout() {
    for layout in restir_bvh::BvhLayout::ALL {
        let masked = masked_occluder(AlphaMode::Mask);
        let out = render_with(&masked, layout);
        let (checked, off) = mismatches(&masked, &out, false);
        assert!(
            checked > 500,
            "{layout}: only {checked} pixels away from edges"
        );
        assert_eq!(
            off, 0,
            "{layout}: {off} of {checked} pixels differ from the cut-out"
        );
        let opaque = masked_occluder(AlphaMode::Opaque);
        let out = render_with(&opaque, layout);
        assert_eq!(
            mismatches(&opaque, &out, true).1,
            0,
            "{layout}: the opaque occluder"
        );
    }
}

#[test]
fn alpha_mask_cuts_out_shadows_and_view() {
    let masked = masked_occluder(AlphaMode::Mask);
    let out = render(&masked);
    let (checked, off) = mismatches(&masked, &out, false);
    assert!(checked > 500, "only {checked} pixels away from edges");
    assert_eq!(
        off, 0,
        "{off} of {checked} pixels differ from the cut-out's closed form"
    );
    // The closed form of the opaque occluder does not describe the masked render (the test
    // sees the cut-out), and the opaque occluder's render does not pass the cut-out's.
    let (_, off_opaque) = mismatches(&masked, &out, true);
    assert!(
        off_opaque > checked / 20,
        "only {off_opaque} of {checked} pixels tell the two apart"
    );
    let opaque = masked_occluder(AlphaMode::Opaque);
    let out = render(&opaque);
    assert_eq!(mismatches(&opaque, &out, true).1, 0, "the opaque occluder");
    assert!(mismatches(&opaque, &out, false).1 > checked / 20);
    // BLEND renders as MASK at 0.5 (with the loader's warning).
    let mut blend = masked_occluder(AlphaMode::Mask);
    for m in &mut blend.materials {
        if m.alpha_mode == AlphaMode::Mask {
            m.alpha_mode = AlphaMode::Blend;
        }
    }
    let out = render(&blend);
    assert_eq!(mismatches(&blend, &out, false).1, 0, "BLEND as MASK");
}
