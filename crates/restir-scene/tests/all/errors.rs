//! Bad input is an `Err` with a message that says what is wrong, never a panic.

use crate::common;

use glam::{Mat4, Vec3};
use restir_scene::generate::{GltfBuilder, MaterialDesc, PrimitiveDesc, PrimitiveMode};
use restir_scene::{load_path, load_slice, SceneError};
use serde_json::{json, Value};

fn triangle_scene(indices: &[u32]) -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::diffuse("white", Vec3::ONE));
    let mesh = b.mesh_with(
        Some("tri"),
        &[PrimitiveDesc::triangles(
            &[Vec3::ZERO, Vec3::X, Vec3::Y],
            indices,
            m,
        )],
    );
    b.node(None, Some(mesh), Mat4::IDENTITY);
    b
}

fn edited(b: &GltfBuilder, f: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut json: Value = serde_json::from_str(&b.to_gltf_embedded()).unwrap();
    f(&mut json);
    serde_json::to_vec(&json).unwrap()
}

/// Loads and returns the error message, failing if the load succeeded (or panicked).
fn error_of(bytes: &[u8]) -> String {
    match load_slice(bytes, None) {
        Ok(_) => panic!("loading succeeded but an error was expected"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn file_not_found_names_the_path() {
    let dir = common::TempDir::new();
    let path = dir.path().join("nope.gltf");
    let e = load_path(&path).unwrap_err();
    assert!(matches!(e, SceneError::NotFound { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("nope.gltf") && msg.contains("not found"),
        "{msg}"
    );
}

#[test]
fn malformed_json_includes_the_parser_message() {
    let msg = error_of(b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
    assert!(msg.starts_with("malformed glTF JSON"), "{msg}");
    assert!(msg.contains("line 1"), "parser position missing: {msg}");
    let msg = error_of(b"this is not gltf");
    assert!(msg.contains("malformed glTF JSON"), "{msg}");
    let msg = error_of(b"");
    assert!(msg.contains("empty"), "{msg}");
}

#[test]
fn malformed_glb_says_what_is_cut_off() {
    let glb = triangle_scene(&[0, 1, 2]).to_glb();
    let msg = error_of(&glb[..glb.len() - 10]);
    assert!(
        msg.contains("malformed GLB") && msg.contains("bytes"),
        "{msg}"
    );
    let msg = error_of(&glb[..7]);
    assert!(msg.contains("header"), "{msg}");
    let mut wrong_version = glb.clone();
    wrong_version[4] = 1;
    let msg = error_of(&wrong_version);
    assert!(msg.contains("version 1"), "{msg}");
}

#[test]
fn invalid_document_lists_the_problem() {
    let b = triangle_scene(&[0, 1, 2]);
    let msg = error_of(&edited(&b, |j| j["nodes"][0]["mesh"] = 7.into()));
    assert!(
        msg.starts_with("invalid glTF") && msg.contains("nodes[0].mesh"),
        "{msg}"
    );
}

#[test]
fn missing_external_buffer_names_the_uri() {
    let dir = common::TempDir::new();
    let (json, _bin) = triangle_scene(&[0, 1, 2]).to_gltf_with_bin("geometry.bin");
    let path = dir.path().join("scene.gltf");
    std::fs::write(&path, json).unwrap();
    let e = load_path(&path).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SceneError::Buffer { index: 0, .. }), "{e:?}");
    assert!(
        msg.contains("\"geometry.bin\"") && msg.contains("not found"),
        "{msg}"
    );
    // The same file from memory has no folder to look in.
    let (json, _) = triangle_scene(&[0, 1, 2]).to_gltf_with_bin("geometry.bin");
    let msg = error_of(json.as_bytes());
    assert!(msg.contains("without a base directory"), "{msg}");
}

#[test]
fn short_or_corrupt_buffer_is_reported() {
    let b = triangle_scene(&[0, 1, 2]);
    let msg = error_of(&edited(&b, |j| {
        j["buffers"][0]["byteLength"] = 100_000.into()
    }));
    assert!(msg.contains("buffer 0") && msg.contains("100000"), "{msg}");
    let msg = error_of(&edited(&b, |j| {
        j["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@".into()
    }));
    assert!(msg.contains("base64"), "{msg}");
}

#[test]
fn index_outside_the_vertices_names_mesh_and_primitive() {
    let e = load_slice(
        triangle_scene(&[0, 1, 7]).to_gltf_embedded().as_bytes(),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            SceneError::IndexOutOfRange {
                value: 7,
                position: 2,
                vertex_count: 3,
                ..
            }
        ),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("mesh 0 \"tri\", primitive 0") && msg.contains("index 7"),
        "{msg}"
    );
}

#[test]
fn accessor_index_out_of_range_names_the_attribute() {
    let b = triangle_scene(&[0, 1, 2]);
    let msg = error_of(&edited(&b, |j| {
        j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99.into()
    }));
    assert!(
        msg.contains("mesh 0 \"tri\", primitive 0, POSITION") && msg.contains("99"),
        "{msg}"
    );
    let msg = error_of(&edited(&b, |j| {
        j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 42.into()
    }));
    assert!(msg.contains("NORMAL") && msg.contains("42"), "{msg}");
}

#[test]
fn accessor_past_its_buffer_view_is_reported() {
    let b = triangle_scene(&[0, 1, 2]);
    let msg = error_of(&edited(&b, |j| j["accessors"][0]["count"] = 1000.into()));
    assert!(
        msg.contains("POSITION") && msg.contains("do not fit in buffer view"),
        "{msg}"
    );
    let msg = error_of(&edited(&b, |j| {
        j["accessors"][1]["componentType"] = 5126.into(); // indices as floats
    }));
    assert!(msg.contains("indices"), "{msg}");
    let msg = error_of(&edited(&b, |j| j["accessors"][0]["type"] = "VEC2".into()));
    assert!(msg.contains("VEC3 is required"), "{msg}");
}

#[test]
fn mismatched_attribute_count_is_reported() {
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::diffuse("white", Vec3::ONE));
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let n = [Vec3::Z, Vec3::Z];
    let mesh = b.mesh(&p, Some(&n), &[0, 1, 2], m);
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let msg = error_of(b.to_gltf_embedded().as_bytes());
    assert!(
        msg.contains("NORMAL") && msg.contains("2 elements"),
        "{msg}"
    );
}

#[test]
fn no_triangles_is_an_error() {
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::diffuse("white", Vec3::ONE));
    let mesh = b.mesh_with(
        None,
        &[PrimitiveDesc {
            mode: PrimitiveMode::Lines,
            ..PrimitiveDesc::triangles(&[Vec3::ZERO, Vec3::X], &[0, 1], m)
        }],
    );
    b.node(None, Some(mesh), Mat4::IDENTITY);
    b.point_light(Vec3::ONE, 1.0, Mat4::IDENTITY);
    let msg = error_of(b.to_gltf_embedded().as_bytes());
    assert!(msg.contains("no triangles"), "{msg}");
    let msg = error_of(br#"{"asset": {"version": "2.0"}}"#);
    assert!(msg.contains("no triangles"), "{msg}");
}

#[test]
fn node_cycles_are_an_error() {
    let b = triangle_scene(&[0, 1, 2]);
    let msg = error_of(&edited(&b, |j| {
        j["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!({"children": [0]}));
        j["nodes"][0]["children"] = json!([1]);
    }));
    assert!(msg.contains("reached twice"), "{msg}");
}

#[test]
fn undecodable_texture_names_the_image() {
    let mut b = GltfBuilder::new();
    let t = b.texture_png(b"definitely not a PNG file");
    let m = b.material(&MaterialDesc {
        base_color_texture: Some(t),
        ..MaterialDesc::diffuse("white", Vec3::ONE)
    });
    let mesh = b.mesh(&[Vec3::ZERO, Vec3::X, Vec3::Y], None, &[0, 1, 2], m);
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let bytes = edited(&b, |j| j["images"][0]["name"] = "brick".into());
    let e = load_slice(&bytes, None).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SceneError::Image { index: 0, .. }), "{e:?}");
    assert!(msg.contains("image 0 \"brick\" cannot be decoded"), "{msg}");
}

/// Loads every truncation and many single-byte corruptions of a feature-rich GLB: each must
/// return (Ok or Err), never panic.
#[test]
fn corrupt_glb_never_panics() {
    sweep(&common::rich_scene().to_glb(), 200);
}

/// The same sweep on meshoptimizer-compressed, quantized GLBs written by gltfpack (`-cc`):
/// corrupt compressed streams, counts and extension objects are errors or garbage that the
/// loader's checks catch, never a panic (nor an abort in the C++ decoders).
#[test]
fn corrupt_meshopt_glb_never_panics() {
    let dir = common::TempDir::new();
    let root = common::gltfpack::repo_root();
    let cornell = root.join("assets/cornell-box.gltf");
    sweep(
        &std::fs::read(common::gltfpack::pack(&cornell, dir.path(), "cb", &["-cc"])).unwrap(),
        200,
    );
    // Normals (OCTAHEDRAL filter) and 16-bit indices: random damage only, it is larger.
    let spheres = root.join("assets/sphere-grid.gltf");
    let glb = std::fs::read(common::gltfpack::pack(&spheres, dir.path(), "sg", &["-cc"])).unwrap();
    random_damage(&glb, 300);
}

/// Loads every truncation of `glb`, four single-byte changes at every byte and `seeds`
/// multi-byte corruptions: none may panic, and enough must fail.
fn sweep(glb: &[u8], seeds: u32) {
    assert!(load_slice(glb, None).is_ok());
    let mut panics = Vec::new();
    let mut errors = 0usize;
    let mut try_load =
        |bytes: &[u8], what: String| match std::panic::catch_unwind(|| load_slice(bytes, None)) {
            Ok(Ok(_)) => {}
            Ok(Err(_)) => errors += 1,
            Err(_) => panics.push(what),
        };
    for len in 0..glb.len() {
        try_load(&glb[..len], format!("truncated to {len} bytes"));
    }
    let mut rng = restir_math::Pcg32::new(99);
    for at in 0..glb.len() {
        for value in [0x00, 0xff, (glb[at] ^ 0x80), rng.next_u32() as u8] {
            let mut bytes = glb.to_vec();
            bytes[at] = value;
            try_load(&bytes, format!("byte {at} set to {value:#04x}"));
        }
    }
    // Multi-byte garbage in the binary chunk (NaN floats, huge indices).
    for seed in 0..seeds {
        let mut rng = restir_math::Pcg32::new(seed);
        let mut bytes = glb.to_vec();
        for _ in 0..8 {
            let at = (rng.next_u32() as usize) % bytes.len();
            bytes[at] = rng.next_u32() as u8;
        }
        try_load(&bytes, format!("random corruption seed {seed}"));
    }
    assert!(
        panics.is_empty(),
        "{} loads panicked, first: {:?}",
        panics.len(),
        &panics[..panics.len().min(10)]
    );
    // Every truncation fails, and so do many corruptions.
    assert!(
        errors > glb.len() + 100,
        "only {errors} errors of {} bytes: the sweep did not bite",
        glb.len()
    );
    eprintln!(
        "{} bytes, {errors} of {} loads were errors",
        glb.len(),
        glb.len() * 5 + seeds as usize
    );
}

/// `seeds` loads of `glb` with 8 random bytes changed and as many truncated at random: none
/// may panic.
fn random_damage(glb: &[u8], seeds: u32) {
    assert!(load_slice(glb, None).is_ok());
    let mut panics = Vec::new();
    for seed in 0..seeds {
        let mut rng = restir_math::Pcg32::new(seed);
        let mut bytes = glb.to_vec();
        for _ in 0..8 {
            let at = (rng.next_u32() as usize) % bytes.len();
            bytes[at] = rng.next_u32() as u8;
        }
        let cut = (rng.next_u32() as usize) % glb.len();
        for (what, b) in [("corrupted", &bytes[..]), ("truncated", &glb[..cut])] {
            if std::panic::catch_unwind(|| load_slice(b, None)).is_err() {
                panics.push(format!("{what}, seed {seed}"));
            }
        }
    }
    assert!(panics.is_empty(), "loads panicked: {panics:?}");
}
