//! Loader behaviour on valid files: formats, transforms, winding, normals, materials, lights,
//! cameras and warnings.

use crate::common;

use glam::{Mat4, Quat, Vec2, Vec3};
use restir_scene::generate::{GltfBuilder, MaterialDesc, PrimitiveDesc, PrimitiveMode};
use restir_scene::{load_path, load_slice, Camera, Material, PunctualKind, Scene, TextureRef};
use serde_json::Value;

fn load(b: &GltfBuilder) -> Scene {
    load_slice(b.to_gltf_embedded().as_bytes(), None).expect("load")
}

/// The builder's embedded .gltf with its JSON edited by `f`.
fn edited(b: &GltfBuilder, f: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut json: Value = serde_json::from_str(&b.to_gltf_embedded()).unwrap();
    f(&mut json);
    serde_json::to_vec(&json).unwrap()
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

fn white(b: &mut GltfBuilder) -> u32 {
    b.material(&MaterialDesc::diffuse("white", Vec3::ONE))
}

#[test]
fn embedded_external_bin_and_glb_load_identically() {
    let b = common::rich_scene();
    let dir = common::TempDir::new();
    let embedded = dir.path().join("scene.gltf");
    std::fs::write(&embedded, b.to_gltf_embedded()).unwrap();
    let (json, bin) = b.to_gltf_with_bin("scene data.bin");
    let external = dir.path().join("external.gltf");
    std::fs::write(&external, json).unwrap();
    std::fs::write(dir.path().join("scene data.bin"), bin).unwrap();
    let glb = dir.path().join("scene.glb");
    std::fs::write(&glb, b.to_glb()).unwrap();

    let a = load_path(&embedded).unwrap();
    assert!(a.triangles.len() > 20, "{} triangles", a.triangles.len());
    assert_eq!(a.textures.len(), 1);
    assert_eq!(a.punctual_lights.len(), 3);
    assert!(!a.camera_is_default);
    assert_eq!(
        a,
        load_path(&external).unwrap(),
        ".gltf + .bin differs from embedded"
    );
    assert_eq!(a, load_path(&glb).unwrap(), ".glb differs from embedded");
    assert_eq!(a, load_slice(&std::fs::read(&glb).unwrap(), None).unwrap());
    assert_eq!(
        a,
        load_slice(b.to_gltf_embedded().as_bytes(), None).unwrap()
    );
    // The external buffer's uri is percent-encoded ("scene%20data.bin").
    let json: Value = serde_json::from_str(&b.to_gltf_with_bin("scene data.bin").0).unwrap();
    assert_eq!(json["buffers"][0]["uri"], "scene%20data.bin");
    // A UTF-8 byte-order mark is tolerated.
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(b.to_gltf_embedded().as_bytes());
    assert_eq!(a, load_slice(&bom, None).unwrap());
}

#[test]
fn textures_keep_their_stored_bytes() {
    let scene = load(&common::rich_scene());
    let t = &scene.textures[0];
    assert_eq!((t.width, t.height), (2, 2));
    assert_eq!(
        t.texels,
        vec![
            [255, 0, 0, 255],
            [0, 255, 0, 255],
            [0, 0, 255, 255],
            [255, 255, 255, 255]
        ]
    );
    let textured = scene
        .materials
        .iter()
        .find(|m| m.name.as_deref() == Some("textured"));
    assert_eq!(
        textured.unwrap().base_color_texture,
        Some(TextureRef::new(0))
    );
    let lamp = scene
        .materials
        .iter()
        .find(|m| m.name.as_deref() == Some("lamp"))
        .unwrap();
    // The image is shared, so it is decoded once.
    assert_eq!(lamp.emissive_texture, Some(TextureRef::new(0)));
}

/// A triangle in the plane x = 1 whose normal is +x, under `transform`.
fn plane_triangle_scene(transform: Mat4, normals: bool) -> Scene {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let p = [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1.0, 0.0, 1.0),
    ];
    let n = [Vec3::X; 3];
    let mesh = b.mesh(&p, normals.then_some(&n[..]), &[0, 1, 2], m);
    b.node(None, Some(mesh), transform);
    load(&b)
}

#[test]
fn mirrored_node_flips_winding_so_the_normal_is_mirrored() {
    let plain = plane_triangle_scene(Mat4::IDENTITY, true);
    assert!(close(plain.triangles[0].geometric_normal(), Vec3::X));

    for normals in [true, false] {
        let scene = plane_triangle_scene(Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)), normals);
        let t = &scene.triangles[0];
        // Mirrored by x -> -x: the plane is x = -1 and its normal is -x.
        assert!(t.positions.iter().all(|p| p.x == -1.0));
        assert!(
            close(t.geometric_normal(), -Vec3::X),
            "geometric normal {} (normals given: {normals})",
            t.geometric_normal()
        );
        for n in t.normals {
            assert!(close(n, -Vec3::X), "shading normal {n}");
        }
    }
    // Two mirrors make a rotation: no flip.
    let scene = plane_triangle_scene(Mat4::from_scale(Vec3::new(-1.0, -1.0, 1.0)), true);
    assert!(close(scene.triangles[0].geometric_normal(), -Vec3::X));
    assert!(close(scene.triangles[0].normals[0], -Vec3::X));
}

#[test]
fn missing_zero_or_nan_normals_become_the_geometric_normal() {
    let scene = plane_triangle_scene(Mat4::from_rotation_z(0.7), false);
    let t = &scene.triangles[0];
    assert_eq!(t.normals, [t.geometric_normal(); 3]);
    assert_eq!(t.uvs, [Vec2::ZERO; 3], "TEXCOORD_0 absent -> zero");

    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let n = [Vec3::ZERO, Vec3::splat(f32::NAN), Vec3::new(0.0, 0.6, 0.8)];
    let mesh = b.mesh(&p, Some(&n), &[0, 1, 2], m);
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let t = load(&b).triangles[0];
    assert_eq!(t.normals[0], Vec3::Z);
    assert_eq!(t.normals[1], Vec3::Z);
    assert!(close(t.normals[2], Vec3::new(0.0, 0.6, 0.8)));
}

#[test]
fn node_transforms_are_baked_with_the_inverse_transpose_for_normals() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let p = [
        Vec3::ZERO,
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 1.0),
    ];
    let n_local = Vec3::new(1.0, 1.0, 0.0).normalize();
    let mesh = b.mesh(&p, Some(&[n_local; 3]), &[0, 1, 2], m);
    let parent_m = Mat4::from_rotation_translation(
        Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
        Vec3::new(1.0, 2.0, 3.0),
    );
    let child_m = Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0));
    let parent = b.node(Some("parent"), None, parent_m);
    let child = b.node(Some("child"), Some(mesh), child_m);
    b.add_child(parent, child);
    let t = load(&b).triangles[0];
    let world = parent_m * child_m;
    for (got, local) in t.positions.iter().zip(p) {
        assert!(close(*got, world.transform_point3(local)), "{got}");
    }
    // (1, 2, 3) + R_y(90) (2 * p): p1 = (1, 0, 0) -> (2, 0, 0) -> (0, 0, -2) -> (1, 2, 1).
    assert!(close(t.positions[1], Vec3::new(1.0, 2.0, 1.0)));
    // Inverse transpose of scale (2, 1, 1) maps (1, 1, 0) to (0.5, 1, 0), then R_y(90).
    let expected =
        Quat::from_rotation_y(std::f32::consts::FRAC_PI_2) * Vec3::new(0.5, 1.0, 0.0).normalize();
    assert!(
        close(t.normals[0], expected),
        "{} vs {expected}",
        t.normals[0]
    );
}

#[test]
fn punctual_lights_get_world_position_direction_and_cone_cosines() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let mesh = b.mesh(&[Vec3::ZERO, Vec3::X, Vec3::Y], None, &[0, 1, 2], m);
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let parent_m = Mat4::from_scale_rotation_translation(
        Vec3::splat(3.0),
        Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
        Vec3::new(0.0, 5.0, 0.0),
    );
    let parent = b.node(Some("rig"), None, parent_m);
    let spot = b.spot_light(
        Vec3::new(1.0, 0.5, 0.25),
        8.0,
        0.25,
        0.5,
        Mat4::from_translation(Vec3::new(1.0, 0.0, 0.0)),
    );
    b.add_child(parent, spot);
    b.point_light(
        Vec3::ONE,
        2.0,
        Mat4::from_translation(Vec3::new(-1.0, 2.0, 3.0)),
    );
    b.directional_light(Vec3::new(0.5, 0.5, 1.0), 4.0, Mat4::from_rotation_y(0.5));
    let scene = load(&b);
    let lights = &scene.punctual_lights;
    assert_eq!(lights.len(), 3);
    // Traversal order: the mesh node, then the rig (spot), then the point, then the sun.
    let s = lights[0];
    assert_eq!(
        s.kind,
        PunctualKind::Spot {
            cos_inner: 0.25f32.cos(),
            cos_outer: 0.5f32.cos()
        }
    );
    assert!(
        close(s.position, Vec3::new(3.0, 5.0, 0.0)),
        "{}",
        s.position
    );
    // R_x(90) maps -Z to +Y.
    assert!(close(s.direction, Vec3::Y), "{}", s.direction);
    assert!(close(s.intensity, Vec3::new(8.0, 4.0, 2.0)));
    let p = lights[1];
    assert_eq!(p.kind, PunctualKind::Point);
    assert!(close(p.position, Vec3::new(-1.0, 2.0, 3.0)));
    assert!(close(p.intensity, Vec3::splat(2.0)));
    let d = lights[2];
    assert_eq!(d.kind, PunctualKind::Directional);
    assert!(close(d.direction, Quat::from_rotation_y(0.5) * -Vec3::Z));
    assert!((d.direction.length() - 1.0).abs() < 1e-6);
    assert!(close(d.intensity, Vec3::new(2.0, 2.0, 4.0)));
}

#[test]
fn default_camera_looks_at_the_bounds_from_plus_z_and_fits_them() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    b.cuboid(
        "box",
        Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, 1.0, 1.0),
            Quat::IDENTITY,
            Vec3::new(1.0, 0.5, 0.5),
        ),
        m,
    );
    let scene = load(&b);
    assert!(scene.camera_is_default);
    let c = scene.camera;
    assert_eq!(c.yfov, std::f32::consts::FRAC_PI_4);
    assert!(close(c.forward(), -Vec3::Z) && close(c.up(), Vec3::Y));
    let r = 0.5 * 6f32.sqrt();
    let d = r / (std::f32::consts::PI / 8.0).sin();
    assert!(
        close(c.position(), Vec3::new(1.0, 0.5, 0.5 + d)),
        "{}",
        c.position()
    );
    // Every corner of the bounds is inside the vertical and horizontal half-angle (square
    // output).
    for i in 0..8 {
        let corner = Vec3::new((i & 1) as f32 * 2.0, ((i >> 1) & 1) as f32, (i >> 2) as f32);
        let v = corner - c.position();
        let depth = v.dot(c.forward());
        let tan_half = (0.5 * c.yfov).tan();
        assert!(
            v.dot(c.up()).abs() / depth <= tan_half + 1e-6,
            "corner {corner}"
        );
        assert!(
            v.dot(c.right()).abs() / depth <= tan_half + 1e-6,
            "corner {corner}"
        );
    }
}

#[test]
fn first_camera_in_traversal_order_without_scale() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let mesh = b.mesh(&[Vec3::ZERO, Vec3::X, Vec3::Y], None, &[0, 1, 2], m);
    let rig_m = Mat4::from_scale_rotation_translation(
        Vec3::new(3.0, 2.0, 1.0),
        Quat::from_rotation_y(0.4),
        Vec3::new(0.0, 1.0, 0.0),
    );
    let rig = b.node(Some("rig"), Some(mesh), rig_m); // root 0
    let _late = b.camera(0.9, Mat4::from_translation(Vec3::Z * 9.0)); // root 1
    let early = b.camera(0.5, Mat4::from_translation(Vec3::new(0.0, 0.0, 2.0)));
    b.add_child(rig, early); // visited before root 1
    let scene = load(&b);
    assert!(!scene.camera_is_default);
    let c: Camera = scene.camera;
    assert_eq!(c.yfov, 0.5);
    let w = c.world_from_camera;
    let axes = [
        w.x_axis.truncate(),
        w.y_axis.truncate(),
        w.z_axis.truncate(),
    ];
    for (i, a) in axes.iter().enumerate() {
        assert!((a.length() - 1.0).abs() < 1e-5, "axis {i} not unit: {a}");
        for b in &axes[i + 1..] {
            assert!(a.dot(*b).abs() < 1e-5);
        }
    }
    assert!(close(
        c.position(),
        rig_m.transform_point3(Vec3::new(0.0, 0.0, 2.0))
    ));
    assert!(close(c.forward(), Quat::from_rotation_y(0.4) * -Vec3::Z));
}

#[test]
fn orthographic_camera_is_skipped_with_a_warning() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    b.cuboid("box", Mat4::IDENTITY, m);
    b.camera(0.5, Mat4::IDENTITY);
    let bytes = edited(&b, |j| {
        j["cameras"][0] = serde_json::json!({"type": "orthographic",
            "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0}});
    });
    let scene = load_slice(&bytes, None).unwrap();
    assert!(scene.camera_is_default);
    assert!(
        scene.warnings.iter().any(|w| w.contains("orthographic")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn strips_and_fans_become_counter_clockwise_triangles() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let strip = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
    let fan = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    let mesh = b.mesh_with(
        None,
        &[
            PrimitiveDesc {
                indices: None,
                mode: PrimitiveMode::TriangleStrip,
                ..PrimitiveDesc::triangles(&strip, &[], m)
            },
            PrimitiveDesc {
                mode: PrimitiveMode::TriangleFan,
                ..PrimitiveDesc::triangles(&fan, &[0, 1, 2, 3], m)
            },
        ],
    );
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let scene = load(&b);
    assert_eq!(scene.triangles.len(), 4);
    for t in &scene.triangles {
        assert!(close(t.geometric_normal(), Vec3::Z), "{:?}", t.positions);
        assert!((t.area() - 0.5).abs() < 1e-6);
    }
    // Strip triangle 1 is (v1, v3, v2).
    assert_eq!(scene.triangles[1].positions, [strip[1], strip[3], strip[2]]);
    // Fan triangle 0 is (v1, v2, v0).
    assert_eq!(scene.triangles[2].positions, [fan[1], fan[2], fan[0]]);
}

#[test]
fn points_are_skipped_degenerates_dropped_and_each_is_reported() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
    let mesh = b.mesh_with(
        Some("mixed"),
        &[
            // One good triangle, two degenerate ones (collinear, repeated vertex).
            PrimitiveDesc::triangles(&p, &[0, 1, 2, 0, 1, 3, 2, 2, 1], m),
            PrimitiveDesc {
                mode: PrimitiveMode::Points,
                ..PrimitiveDesc::triangles(&p, &[0, 1, 2], m)
            },
        ],
    );
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let scene = load(&b);
    assert_eq!(scene.triangles.len(), 1);
    let w = scene.warnings.join("\n");
    assert!(
        w.contains("mesh 0 \"mixed\", primitive 1") && w.contains("POINTS"),
        "{w}"
    );
    assert!(w.contains("2 degenerate"), "{w}");
    assert_eq!(scene.warnings.len(), 2, "{w}");
}

#[test]
fn primitives_without_material_share_one_appended_default() {
    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let none = PrimitiveDesc {
        material: None,
        ..PrimitiveDesc::triangles(&p, &[0, 1, 2], 0)
    };
    let mesh = b.mesh_with(
        None,
        &[none, PrimitiveDesc::triangles(&p, &[0, 1, 2], m), none],
    );
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let scene = load(&b);
    assert_eq!(scene.materials.len(), 2);
    assert_eq!(scene.materials[1], Material::default());
    let materials: Vec<u32> = scene.triangles.iter().map(|t| t.material).collect();
    assert_eq!(materials, vec![1, 0, 1]);
}

#[test]
fn material_factors_extensions_and_defaults() {
    let mut b = GltfBuilder::new();
    let lamp = b.material(&MaterialDesc {
        double_sided: true,
        specular_factor: None,
        ..MaterialDesc::emitter("lamp", Vec3::new(40.0, 30.0, 20.0), Vec3::splat(0.25))
    });
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let mesh = b.mesh(&p, None, &[0, 1, 2], lamp);
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let scene = load(&b);
    let m = &scene.materials[0];
    assert_eq!(m.name.as_deref(), Some("lamp"));
    assert!(
        close(m.emission, Vec3::new(40.0, 30.0, 20.0)),
        "{}",
        m.emission
    );
    assert_eq!(m.base_color, Vec3::splat(0.25).extend(1.0));
    assert_eq!(
        m.specular_factor, 1.0,
        "absent KHR_materials_specular means 1"
    );
    assert!(m.double_sided);
    assert_eq!((m.metallic, m.roughness), (0.0, 1.0));

    let mut b = GltfBuilder::new();
    let m = white(&mut b);
    let mesh = b.mesh(&p, None, &[0, 1, 2], m);
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let m = &load(&b).materials[0];
    assert_eq!(m.specular_factor, 0.0);
    assert!(!m.double_sided);
}

#[test]
fn texture_with_a_texcoord_set_above_1_is_reported_and_uses_set_0() {
    let b = common::rich_scene();
    let bytes = edited(&b, |j| {
        j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 2.into();
    });
    let scene = load_slice(&bytes, None).unwrap();
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("material 0 \"textured\"") && w.contains("TEXCOORD_2")),
        "{:?}",
        scene.warnings
    );
    assert_eq!(
        scene.materials[0].base_color_texture.unwrap().tex_coord,
        0,
        "falls back to TEXCOORD_0"
    );
    // TEXCOORD_1 is read, without a warning.
    let bytes = edited(&b, |j| {
        j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 1.into();
    });
    let scene = load_slice(&bytes, None).unwrap();
    assert!(
        !scene.warnings.iter().any(|w| w.contains("TEXCOORD")),
        "{:?}",
        scene.warnings
    );
    assert_eq!(scene.materials[0].base_color_texture.unwrap().tex_coord, 1);
}

#[test]
fn timed_loads_give_the_same_scene_and_disjoint_stage_times() {
    let b = common::rich_scene();
    let dir = common::TempDir::new();
    let path = dir.path().join("scene.glb");
    std::fs::write(&path, b.to_glb()).unwrap();
    let start = std::time::Instant::now();
    let (scene, times) = restir_scene::load_path_timed(&path).unwrap();
    let elapsed = start.elapsed().as_secs_f64();
    assert_eq!(scene, load_path(&path).unwrap());
    let parts = [
        times.read,
        times.parse,
        times.buffers,
        times.images,
        times.triangles,
    ];
    assert!(
        parts.iter().all(|&t| t >= 0.0 && t.is_finite()),
        "{times:?}"
    );
    assert!(times.parse > 0.0 && times.images > 0.0, "{times:?}");
    assert!(times.total() <= elapsed, "{times:?} in {elapsed} s");
    let (from_memory, times) = restir_scene::load_slice_timed(&b.to_glb(), None).unwrap();
    assert_eq!(from_memory, scene);
    assert_eq!(times.read, 0.0);
}
