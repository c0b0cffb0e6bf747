//! The Khronos glTF sample models in tests/data/gltf-samples (see its README): they load, and
//! the material features they exercise come out as the files say. Plus generated files for
//! what no sample has (TEXCOORD_1, analytic tangents, mirrored nodes).

use crate::common;

use std::f32::consts::FRAC_PI_8;
use std::path::PathBuf;

use glam::{Mat4, Vec2, Vec3, Vec4};
use restir_scene::generate::{GltfBuilder, MaterialDesc, PrimitiveDesc};
use restir_scene::{load_path, load_slice, AlphaMode, Material, Scene, TextureTransform, Triangle};
use serde_json::{json, Value};

fn sample_path(name: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/gltf-samples")
        .join(name)
        .join(file)
}

fn sample(name: &str) -> Scene {
    let glb = sample_path(name, &format!("{name}.glb"));
    let path = if glb.exists() {
        glb
    } else {
        sample_path(name, &format!("{name}.gltf"))
    };
    load_path(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn material<'a>(scene: &'a Scene, name: &str) -> &'a Material {
    scene
        .materials
        .iter()
        .find(|m| m.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no material {name}"))
}

/// Warnings about a feature restir now reads.
fn about_supported_features(scene: &Scene) -> Vec<&String> {
    scene
        .warnings
        .iter()
        .filter(|w| {
            [
                "normal texture",
                "metallic-roughness",
                "alpha mode",
                "TEXCOORD",
                "KHR_texture_transform",
                "tangent",
                "MikkTSpace",
            ]
            .iter()
            .any(|f| w.contains(f))
        })
        .collect()
}

#[test]
fn every_sample_loads_with_its_triangle_count() {
    for (name, triangles) in [
        ("NormalTangentTest", 7_774),
        ("NormalTangentMirrorTest", 5_240),
        ("AlphaBlendModeTest", 61),
        ("TextureTransformTest", 24),
        ("BoxTextured", 12),
        ("WaterBottle", 4_510),
        ("TextureCoordinateTest", 10),
        ("OrientationTest", 524),
    ] {
        let scene = sample(name);
        assert_eq!(scene.triangles.len(), triangles, "{name}");
        let bad = about_supported_features(&scene);
        let expected_blend = usize::from(name == "AlphaBlendModeTest");
        assert_eq!(bad.len(), expected_blend, "{name}: {:?}", scene.warnings);
        // Only occlusion textures are still ignored.
        for w in &scene.warnings {
            assert!(
                w.contains("occlusion") || w.contains("BLEND"),
                "{name}: unexpected warning {w}"
            );
        }
    }
}

/// The glTF tangent-frame convention, checked against the UVs: the tangent points along
/// +u (dP/du) and the bitangent `w * cross(n, t)` along -v (glTF's v goes down the image,
/// a normal map's +Y up it). Returns (corners checked, corners agreeing).
fn frames_follow_the_uvs(triangles: &[Triangle]) -> (usize, usize) {
    let (mut checked, mut agree) = (0, 0);
    for t in triangles {
        let [e1, e2] = [
            t.positions[1] - t.positions[0],
            t.positions[2] - t.positions[0],
        ];
        let [d1, d2] = [t.uvs[1] - t.uvs[0], t.uvs[2] - t.uvs[0]];
        let det = d1.perp_dot(d2);
        if det.abs() < 1e-12 {
            continue;
        }
        let dp_du = (e1 * d2.y - e2 * d1.y) / det;
        let dp_dv = (e2 * d1.x - e1 * d2.x) / det;
        for (n, tangent) in t.normals.iter().zip(t.tangents) {
            let bitangent = tangent.w * n.cross(tangent.truncate());
            checked += 1;
            if tangent.truncate().dot(dp_du) > 0.0 && bitangent.dot(dp_dv) < 0.0 {
                agree += 1;
            }
        }
    }
    (checked, agree)
}

/// Every tangent unit, orthogonal to its normal, with w = +-1.
fn assert_valid_frames(name: &str, triangles: &[Triangle]) {
    for t in triangles {
        for (n, tangent) in t.normals.iter().zip(t.tangents) {
            let xyz = tangent.truncate();
            assert!((xyz.length() - 1.0).abs() < 1e-4, "{name}: {tangent}");
            assert!(xyz.dot(*n).abs() < 1e-4, "{name}: {tangent} vs {n}");
            assert!(tangent.w == 1.0 || tangent.w == -1.0, "{name}: {tangent}");
        }
    }
}

#[test]
fn normal_tangent_test_gets_mikktspace_tangents_in_the_gltf_convention() {
    let scene = sample("NormalTangentTest");
    let m = &scene.materials[0];
    assert!(m.normal_texture.is_some() && m.normal_scale == 1.0);
    assert_valid_frames("NormalTangentTest", &scene.triangles);
    let (checked, agree) = frames_follow_the_uvs(&scene.triangles);
    assert!(checked > 20_000, "{checked}");
    // Smooth per-vertex frames may lean away from a facet's own dP/du at a few corners.
    assert!(agree as f64 > 0.99 * checked as f64, "{agree} of {checked}");
    // This file's UVs are not mirrored anywhere.
    assert!(scene
        .triangles
        .iter()
        .all(|t| t.tangents.iter().all(|t| t.w == 1.0)));
}

#[test]
fn normal_tangent_mirror_test_keeps_the_file_tangents_with_their_signs() {
    let scene = sample("NormalTangentMirrorTest");
    assert_valid_frames("NormalTangentMirrorTest", &scene.triangles);
    let corners = |w: f32| {
        scene
            .triangles
            .iter()
            .flat_map(|t| t.tangents)
            .filter(|t| t.w == w)
            .count()
    };
    assert!(corners(-1.0) > 0, "mirrored UVs have w = -1");
    assert!(corners(1.0) > corners(-1.0));
    // The file's frames (w = -1 where the UVs are mirrored) meet the same convention as the
    // generated ones.
    let (checked, agree) = frames_follow_the_uvs(&scene.triangles);
    assert!(agree as f64 > 0.99 * checked as f64, "{agree} of {checked}");
    let mirrored: Vec<Triangle> = scene
        .triangles
        .iter()
        .filter(|t| t.tangents.iter().all(|t| t.w == -1.0))
        .copied()
        .collect();
    assert!(!mirrored.is_empty());
    let (checked, agree) = frames_follow_the_uvs(&mirrored);
    assert!(agree as f64 > 0.99 * checked as f64, "{agree} of {checked}");
}

#[test]
fn texture_transform_test_has_the_files_transforms() {
    let scene = sample("TextureTransformTest");
    let t = |name: &str| material(&scene, name).base_color_texture.unwrap().transform;
    let offset = |x, y| TextureTransform {
        offset: Vec2::new(x, y),
        ..TextureTransform::default()
    };
    assert_eq!(t("Offset U"), offset(0.5, 0.0));
    assert_eq!(t("Offset V"), offset(0.0, 0.5));
    assert_eq!(t("Offset UV"), offset(0.5, 0.5));
    assert_eq!(
        t("Rotation"),
        TextureTransform {
            rotation: FRAC_PI_8, // the file says 0.39269908169872414
            ..TextureTransform::default()
        }
    );
    assert_eq!(
        t("Scale"),
        TextureTransform {
            scale: Vec2::splat(1.5),
            ..TextureTransform::default()
        }
    );
    assert_eq!(
        t("All"),
        TextureTransform {
            offset: Vec2::new(-0.2, -0.1),
            rotation: 0.3,
            scale: Vec2::splat(1.5),
        }
    );
    assert!(t("Correct").is_identity());
    for name in [
        "Offset U",
        "Offset V",
        "Offset UV",
        "Rotation",
        "Scale",
        "All",
    ] {
        assert!(!t(name).is_identity(), "{name}");
        assert_eq!(
            material(&scene, name).base_color_texture.unwrap().tex_coord,
            0
        );
    }
    // The extension's own example: rotation by pi/8 turns (1, 0) to (cos, -sin).
    let r = t("Rotation").apply(Vec2::X);
    assert!((r - Vec2::new(FRAC_PI_8.cos(), -FRAC_PI_8.sin())).length() < 1e-6);
    assert!(!scene
        .warnings
        .iter()
        .any(|w| w.contains("KHR_texture_transform")));
}

#[test]
fn texture_transform_matrix_is_translation_rotation_scale() {
    let t = TextureTransform {
        offset: Vec2::new(0.25, -0.5),
        rotation: 0.7,
        scale: Vec2::new(2.0, 3.0),
    };
    let uv = Vec2::new(0.3, 0.9);
    let (s, c) = 0.7f32.sin_cos();
    let scaled = uv * Vec2::new(2.0, 3.0);
    let rotated = Vec2::new(c * scaled.x + s * scaled.y, -s * scaled.x + c * scaled.y);
    let expected = rotated + Vec2::new(0.25, -0.5);
    assert!((t.apply(uv) - expected).length() < 1e-6);
    let [r0, r1] = t.matrix();
    assert!((Vec2::new(r0.dot(uv.extend(1.0)), r1.dot(uv.extend(1.0))) - expected).length() < 1e-6);
    assert_eq!(TextureTransform::default().apply(uv), uv);
    assert_eq!(TextureTransform::default(), TextureTransform::IDENTITY);
}

#[test]
fn alpha_blend_mode_test_has_its_modes_and_cutoffs() {
    let scene = sample("AlphaBlendModeTest");
    let mode = |name: &str| {
        let m = material(&scene, name);
        (m.alpha_mode, m.alpha_cutoff)
    };
    assert_eq!(mode("MatOpaque"), (AlphaMode::Opaque, 0.5));
    assert_eq!(mode("MatBlend"), (AlphaMode::Blend, 0.5));
    assert_eq!(mode("MatCutoff25"), (AlphaMode::Mask, 0.25));
    assert_eq!(mode("MatCutoff75"), (AlphaMode::Mask, 0.75));
    assert_eq!(mode("MatCutoffDefault"), (AlphaMode::Mask, 0.5));
    let blend: Vec<&String> = scene
        .warnings
        .iter()
        .filter(|w| w.contains("BLEND"))
        .collect();
    assert_eq!(
        blend,
        ["1 materials use alpha mode BLEND, rendered as MASK at 0.5"],
        "{:?}",
        scene.warnings
    );
    // The bed has file tangents under its normal texture.
    let bed = scene
        .materials
        .iter()
        .position(|m| m.name.as_deref() == Some("MatBed"));
    let bed = bed.unwrap() as u32;
    assert!(scene
        .triangles
        .iter()
        .filter(|t| t.material == bed)
        .all(|t| t.tangents.iter().all(|t| t.w.abs() == 1.0)));
}

/// The RGBA8 texels of a PNG beside a sample.
fn png_texels(name: &str, file: &str) -> (u32, u32, Vec<[u8; 4]>) {
    let image = image::open(sample_path(name, file)).unwrap().to_rgba8();
    let (w, h) = image.dimensions();
    (w, h, image.pixels().map(|p| p.0).collect())
}

#[test]
fn water_bottle_has_metallic_roughness_normal_and_emissive_textures() {
    let scene = sample("WaterBottle");
    let m = material(&scene, "BottleMat");
    let texels = |r: Option<restir_scene::TextureRef>| {
        let t = &scene.textures[r.expect("texture present").texture as usize];
        (t.width, t.height, t.texels.clone())
    };
    assert_eq!(
        texels(m.base_color_texture),
        png_texels("WaterBottle", "WaterBottle_baseColor.png")
    );
    assert_eq!(
        texels(m.metallic_roughness_texture),
        png_texels("WaterBottle", "WaterBottle_occlusionRoughnessMetallic.png")
    );
    assert_eq!(
        texels(m.normal_texture),
        png_texels("WaterBottle", "WaterBottle_normal.png")
    );
    assert_eq!(
        texels(m.emissive_texture),
        png_texels("WaterBottle", "WaterBottle_emissive.png")
    );
    assert_eq!(scene.textures.len(), 4);
    assert_eq!((m.metallic, m.roughness), (1.0, 1.0));
    assert_eq!(m.emission, Vec3::ONE);
    assert_valid_frames("WaterBottle", &scene.triangles);
    assert!(scene
        .warnings
        .iter()
        .any(|w| w.contains("1 materials use occlusion textures")));
}

#[test]
fn texture_coordinate_test_and_box_textured_have_base_colour_textures_on_set_0() {
    for name in ["TextureCoordinateTest", "BoxTextured"] {
        let scene = sample(name);
        let textured: Vec<_> = scene
            .materials
            .iter()
            .filter_map(|m| m.base_color_texture)
            .collect();
        assert!(!textured.is_empty(), "{name}");
        for r in textured {
            assert_eq!((r.tex_coord, r.transform), (0, TextureTransform::IDENTITY));
        }
        // No TEXCOORD_1 in these files, no normal textures.
        for t in &scene.triangles {
            assert_eq!(t.uvs1, [Vec2::ZERO; 3]);
            assert_eq!(t.tangents, [Vec4::ZERO; 3]);
        }
    }
}

/// A 2 x 2 PNG.
fn tiny_png() -> Vec<u8> {
    common::png(2, 2, &[[128, 128, 255, 255]; 4])
}

const QUAD: [Vec3; 4] = [
    Vec3::new(0.0, 0.0, 0.0),
    Vec3::new(1.0, 0.0, 0.0),
    Vec3::new(1.0, 1.0, 0.0),
    Vec3::new(0.0, 1.0, 0.0),
];
/// The image upright on the quad: u along +x, v down (-y).
const UPRIGHT: [Vec2; 4] = [
    Vec2::new(0.0, 1.0),
    Vec2::new(1.0, 1.0),
    Vec2::new(1.0, 0.0),
    Vec2::new(0.0, 0.0),
];

/// A quad facing +z with a normal-mapped material, placed by `transform`.
fn normal_mapped_quad(
    uvs: Option<&[Vec2]>,
    uvs1: Option<&[Vec2]>,
    tangents: Option<&[Vec4]>,
    transform: Mat4,
) -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let t = b.texture_png(&tiny_png());
    let m = b.material(&MaterialDesc {
        normal_texture: Some(t),
        normal_scale: 0.5,
        ..MaterialDesc::diffuse("bumpy", Vec3::splat(0.5))
    });
    let normals = [Vec3::Z; 4];
    let mesh = b.mesh_with(
        None,
        &[PrimitiveDesc {
            normals: Some(&normals),
            uvs,
            uvs1,
            tangents,
            ..PrimitiveDesc::triangles(&QUAD, &[0, 1, 2, 0, 2, 3], m)
        }],
    );
    b.node(None, Some(mesh), transform);
    b
}

fn load(b: &GltfBuilder) -> Scene {
    load_slice(&b.to_glb(), None).expect("load")
}

fn edited(b: &GltfBuilder, f: impl FnOnce(&mut Value)) -> Scene {
    let mut json: Value = serde_json::from_str(&b.to_gltf_embedded()).unwrap();
    f(&mut json);
    load_slice(&serde_json::to_vec(&json).unwrap(), None).expect("load")
}

fn all_tangents(scene: &Scene) -> Vec<Vec4> {
    scene.triangles.iter().flat_map(|t| t.tangents).collect()
}

fn close(a: Vec4, b: Vec4) -> bool {
    (a - b).length() < 1e-5
}

#[test]
fn mikktspace_tangents_on_a_quad_equal_the_analytic_ones() {
    // Upright image: tangent +x, bitangent (image up) +y = cross(+z, +x): w = +1.
    let scene = load(&normal_mapped_quad(
        Some(&UPRIGHT),
        None,
        None,
        Mat4::IDENTITY,
    ));
    assert_eq!(scene.materials[0].normal_scale, 0.5);
    let tangents = all_tangents(&scene);
    assert_eq!(tangents.len(), 6);
    assert!(
        tangents
            .iter()
            .all(|&t| close(t, Vec4::new(1.0, 0.0, 0.0, 1.0))),
        "{tangents:?}"
    );
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    // Mirrored in u: tangent -x; image up is still +y = -cross(+z, -x): w = -1.
    let mirrored_u = UPRIGHT.map(|uv| Vec2::new(1.0 - uv.x, uv.y));
    let scene = load(&normal_mapped_quad(
        Some(&mirrored_u),
        None,
        None,
        Mat4::IDENTITY,
    ));
    let tangents = all_tangents(&scene);
    assert!(
        tangents
            .iter()
            .all(|&t| close(t, Vec4::new(-1.0, 0.0, 0.0, -1.0))),
        "{tangents:?}"
    );
    // Image turned a quarter: u along +y, v along +x. Tangent +y, image up = -x = cross(z, y).
    let turned = [
        Vec2::new(0.0, 0.0),
        Vec2::new(0.0, 1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, 0.0),
    ];
    let scene = load(&normal_mapped_quad(
        Some(&turned),
        None,
        None,
        Mat4::IDENTITY,
    ));
    let tangents = all_tangents(&scene);
    assert!(
        tangents
            .iter()
            .all(|&t| close(t, Vec4::new(0.0, 1.0, 0.0, 1.0))),
        "{tangents:?}"
    );
    // Without a normal texture, no tangents.
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::diffuse("flat", Vec3::ONE));
    let mesh = b.mesh_with(
        None,
        &[PrimitiveDesc {
            uvs: Some(&UPRIGHT),
            ..PrimitiveDesc::triangles(&QUAD, &[0, 1, 2, 0, 2, 3], m)
        }],
    );
    b.node(None, Some(mesh), Mat4::IDENTITY);
    assert!(all_tangents(&load(&b)).iter().all(|&t| t == Vec4::ZERO));
}

#[test]
fn a_mirroring_node_flips_the_bitangent_sign_of_file_and_generated_tangents() {
    // x -> -x: the image's u now runs along -x, its up is still +y; the loader keeps the
    // front face +z (vertex swap), so cross(+z, -x) = -y: w = -1.
    let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let file = [Vec4::new(1.0, 0.0, 0.0, 1.0); 4];
    for tangents in [None, Some(&file[..])] {
        let scene = load(&normal_mapped_quad(Some(&UPRIGHT), None, tangents, mirror));
        for t in &scene.triangles {
            assert!((t.geometric_normal() - Vec3::Z).length() < 1e-6);
        }
        let got = all_tangents(&scene);
        assert!(
            got.iter()
                .all(|&t| close(t, Vec4::new(-1.0, 0.0, 0.0, -1.0))),
            "file tangents {}: {got:?}",
            tangents.is_some()
        );
        let (checked, agree) = frames_follow_the_uvs(&scene.triangles);
        assert_eq!((checked, agree), (6, 6));
    }
    // A rotation keeps w and turns the tangent; file tangents are re-orthonormalised.
    let turn = Mat4::from_rotation_z(std::f32::consts::FRAC_PI_2);
    let skewed = [Vec4::new(1.0, 0.0, 0.3, 1.0); 4];
    let scene = load(&normal_mapped_quad(
        Some(&UPRIGHT),
        None,
        Some(&skewed),
        turn,
    ));
    let got = all_tangents(&scene);
    assert!(
        got.iter().all(|&t| close(t, Vec4::new(0.0, 1.0, 0.0, 1.0))),
        "{got:?}"
    );
}

#[test]
fn missing_or_degenerate_uvs_give_zero_tangents_and_a_warning() {
    let scene = load(&normal_mapped_quad(None, None, None, Mat4::IDENTITY));
    assert!(all_tangents(&scene).iter().all(|&t| t == Vec4::ZERO));
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("TEXCOORD_0") && w.contains("lacks")),
        "{:?}",
        scene.warnings
    );
    let flat = [Vec2::splat(0.5); 4];
    let scene = load(&normal_mapped_quad(Some(&flat), None, None, Mat4::IDENTITY));
    assert!(all_tangents(&scene).iter().all(|&t| t == Vec4::ZERO));
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("degenerate") && w.contains("normal texture is not applied")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn texcoord_1_fills_uvs1_and_the_normal_texture_can_use_it() {
    let uvs1 = UPRIGHT.map(|uv| uv * 0.5 + Vec2::new(0.25, 0.0));
    let b = normal_mapped_quad(Some(&[Vec2::ZERO; 4]), Some(&uvs1), None, Mat4::IDENTITY);
    // With the normal texture on TEXCOORD_0 (all zero), no frames; on TEXCOORD_1, frames.
    let scene = load(&b);
    assert!(all_tangents(&scene).iter().all(|&t| t == Vec4::ZERO));
    let t = &scene.triangles[0];
    assert_eq!(t.uvs, [Vec2::ZERO; 3]);
    assert_eq!(t.uvs1, [0, 1, 2].map(|i| uvs1[i]));
    let scene = edited(&b, |j| {
        j["materials"][0]["normalTexture"]["texCoord"] = 1.into();
    });
    assert_eq!(scene.materials[0].normal_texture.unwrap().tex_coord, 1);
    let tangents = all_tangents(&scene);
    assert!(
        tangents
            .iter()
            .all(|&t| close(t, Vec4::new(1.0, 0.0, 0.0, 1.0))),
        "{tangents:?}"
    );
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
}

#[test]
fn transforms_and_texcoord_overrides_are_read_on_every_texture_slot() {
    let mut b = normal_mapped_quad(Some(&UPRIGHT), Some(&UPRIGHT), None, Mat4::IDENTITY);
    let t = b.texture_png(&tiny_png());
    b.material(&MaterialDesc {
        base_color_texture: Some(t),
        metallic_roughness_texture: Some(t),
        emissive_texture: Some(t),
        ..MaterialDesc::emitter("all", Vec3::ONE, Vec3::ONE)
    });
    let transform = json!({"KHR_texture_transform": {
        "offset": [0.1, 0.2], "rotation": 0.5, "scale": [2.0, 4.0], "texCoord": 1}});
    let scene = edited(&b, |j| {
        // Material 1 is unused unless a primitive draws it: add one.
        j["meshes"][0]["primitives"][0]["material"] = 1.into();
        let m = &mut j["materials"][1];
        m["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = transform.clone();
        m["pbrMetallicRoughness"]["metallicRoughnessTexture"]["extensions"] = transform.clone();
        m["emissiveTexture"]["extensions"] = transform.clone();
        m["normalTexture"] = json!({"index": 0, "scale": 2.0, "extensions": transform});
        j["extensionsUsed"]
            .as_array_mut()
            .unwrap()
            .push("KHR_texture_transform".into());
        j["extensionsRequired"] = json!(["KHR_texture_transform"]);
    });
    let expected = TextureTransform {
        offset: Vec2::new(0.1, 0.2),
        rotation: 0.5,
        scale: Vec2::new(2.0, 4.0),
    };
    let m = &scene.materials[1];
    for r in [
        m.base_color_texture,
        m.metallic_roughness_texture,
        m.emissive_texture,
        m.normal_texture,
    ] {
        let r = r.unwrap();
        assert_eq!((r.tex_coord, r.transform), (1, expected));
    }
    assert_eq!(m.normal_scale, 2.0);
    // The light table looks the emissive texture up at the transformed TEXCOORD_1.
    let t = &scene.triangles[0];
    assert_eq!(
        t.texture_uvs(&m.emissive_texture.unwrap()),
        t.uvs1.map(|uv| expected.apply(uv))
    );
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
}

#[test]
fn unsupported_required_extensions_still_fail() {
    let b = normal_mapped_quad(Some(&UPRIGHT), None, None, Mat4::IDENTITY);
    let mut json: Value = serde_json::from_str(&b.to_gltf_embedded()).unwrap();
    json["extensionsRequired"] = json!(["KHR_texture_transform", "KHR_materials_anisotropy"]);
    let e = load_slice(&serde_json::to_vec(&json).unwrap(), None).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("extension(s) KHR_materials_anisotropy, which"),
        "{msg}"
    );
}

#[test]
fn mikktspace_survives_non_finite_and_repeated_vertices() {
    let mut b = GltfBuilder::new();
    let t = b.texture_png(&tiny_png());
    let m = b.material(&MaterialDesc {
        normal_texture: Some(t),
        ..MaterialDesc::diffuse("bumpy", Vec3::splat(0.5))
    });
    let positions = [
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(f32::NAN, 1.0, 0.0),
        Vec3::Y,
        Vec3::new(1e30, 1e30, 0.0),
    ];
    let uvs = [
        Vec2::ZERO,
        Vec2::X,
        Vec2::ONE,
        Vec2::new(f32::INFINITY, 0.0),
        Vec2::Y,
    ];
    let indices = [0, 1, 2, 0, 2, 3, 0, 0, 0, 1, 4, 3, 0, 1, 3, 3, 3, 4];
    let mesh = b.mesh_with(
        None,
        &[PrimitiveDesc {
            uvs: Some(&uvs),
            ..PrimitiveDesc::triangles(&positions, &indices, m)
        }],
    );
    b.node(None, Some(mesh), Mat4::IDENTITY);
    // The NaN and infinity are in the binary buffer (POSITION's min/max become null in the
    // JSON). Accepted or not, the file must not panic MikkTSpace or the loader, and every
    // tangent that comes out is finite.
    let scene = load_slice(&b.to_glb(), None);
    if let Ok(scene) = scene {
        for t in &scene.triangles {
            for tangent in t.tangents {
                assert!(tangent == Vec4::ZERO || tangent.is_finite(), "{tangent}");
            }
        }
    }
}
