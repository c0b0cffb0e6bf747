//! Lenient where glTF viewers are: an invalid object the scene does not use is a warning
//! naming it, the same object used by the scene is an error; unsupported extensions warn in
//! `extensionsUsed` and fail in `extensionsRequired`.

use crate::common;

use glam::{Mat4, Vec3};
use restir_scene::generate::{GltfBuilder, MaterialDesc};
use restir_scene::{load_slice, Material, Scene, SceneError};
use serde_json::{json, Value};

const CORNELL_BOX: &str = include_str!("../../../../assets/cornell-box.gltf");

fn cornell_box() -> Scene {
    load_slice(CORNELL_BOX.as_bytes(), None).expect("the bundled box loads")
}

/// The bundled Cornell box with its JSON edited by `f`.
fn edited_box(f: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut json: Value = serde_json::from_str(CORNELL_BOX).unwrap();
    f(&mut json);
    serde_json::to_vec(&json).unwrap()
}

fn push(json: &mut Value, array: &str, item: Value) -> usize {
    let array = json
        .as_object_mut()
        .unwrap()
        .entry(array)
        .or_insert_with(|| json!([]))
        .as_array_mut()
        .unwrap();
    array.push(item);
    array.len() - 1
}

/// Loads `bytes`, which must succeed with exactly one warning; returns the scene and it.
fn one_warning(bytes: &[u8]) -> (Scene, String) {
    let scene = load_slice(bytes, None).expect("loads despite the unused invalid object");
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    let w = scene.warnings[0].clone();
    (scene, w)
}

fn error_of(bytes: &[u8]) -> String {
    match load_slice(bytes, None) {
        Ok(s) => panic!(
            "loading succeeded but an error was expected: {:?}",
            s.warnings
        ),
        Err(e) => e.to_string(),
    }
}

/// The scene is the bundled box: the same triangles, materials, lights and camera.
fn assert_is_the_box(scene: &Scene) {
    let reference = cornell_box();
    assert_eq!(scene.triangles, reference.triangles);
    assert_eq!(scene.materials, reference.materials);
    assert_eq!(scene.camera, reference.camera);
}

/// The tutorial's case: a Cornell box whose only texture points at an image that does not
/// exist, and which no material uses. The gltf crate's validation rejects the whole file
/// ("textures[0].source: Index out of bounds"); viewers draw it, and so does restir.
#[test]
fn unused_texture_with_an_out_of_range_image_is_a_warning() {
    let bytes = edited_box(|j| {
        push(j, "textures", json!({"source": 3}));
    });
    let (scene, w) = one_warning(&bytes);
    assert!(
        w.contains("textures[0]") && w.contains("textures[0].source: Index out of bounds"),
        "{w}"
    );
    assert!(w.contains("not used") && w.contains("ignored"), "{w}");
    assert_is_the_box(&scene);
}

#[test]
fn the_same_texture_used_by_a_material_is_an_error() {
    let bytes = edited_box(|j| {
        push(j, "textures", json!({"source": 3}));
        j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0});
    });
    let msg = error_of(&bytes);
    assert!(
        msg.starts_with("invalid glTF") && msg.contains("textures[0].source: Index out of bounds"),
        "{msg}"
    );
}

#[test]
fn unused_nodes_meshes_materials_and_images_are_warnings_naming_them() {
    // A node outside the scene pointing at a mesh that does not exist.
    let (scene, w) = one_warning(&edited_box(|j| {
        push(j, "nodes", json!({"mesh": 99}));
    }));
    assert!(w.contains("nodes[9]") && w.contains("nodes[9].mesh"), "{w}");
    assert_is_the_box(&scene);
    // A mesh no node instances, whose POSITION accessor does not exist (the gltf crate's own
    // validation would index out of range here).
    let (scene, w) = one_warning(&edited_box(|j| {
        push(
            j,
            "meshes",
            json!({"primitives": [{"attributes": {"POSITION": 1000}}]}),
        );
    }));
    assert!(w.contains("meshes[7]") && w.contains("1000"), "{w}");
    assert_is_the_box(&scene);
    // A material no primitive uses, with a texture that does not exist: kept (primitives
    // refer to materials by index) as the default material.
    let (scene, w) = one_warning(&edited_box(|j| {
        push(
            j,
            "materials",
            json!({"name": "spare", "emissiveTexture": {"index": 5}}),
        );
    }));
    assert!(
        w.contains("materials[4]") && w.contains("emissiveTexture"),
        "{w}"
    );
    assert_eq!(
        scene.materials[4],
        Material {
            name: Some("spare".into()),
            ..Material::default()
        }
    );
    assert_eq!(scene.materials[..4], cornell_box().materials[..]);
    // An image in a buffer view that does not exist, and a broken animation.
    let scene = load_slice(
        &edited_box(|j| {
            push(
                j,
                "images",
                json!({"bufferView": 42, "mimeType": "image/png"}),
            );
            push(
                j,
                "animations",
                json!({"channels": [{"sampler": 3, "target": {"node": 0, "path": "rotation"}}],
                       "samplers": []}),
            );
        }),
        None,
    )
    .unwrap();
    let w = scene.warnings.join("\n");
    assert!(w.contains("images[0]") && w.contains("bufferView"), "{w}");
    assert!(w.contains("animations[0]"), "{w}");
    assert_eq!(scene.warnings.len(), 2, "{w}");
}

#[test]
fn used_objects_stay_errors() {
    // The scene's own node pointing at a missing mesh.
    let msg = error_of(&edited_box(|j| j["nodes"][0]["mesh"] = 99.into()));
    assert!(msg.contains("nodes[0].mesh: Index out of bounds"), "{msg}");
    // A default scene that does not exist.
    let msg = error_of(&edited_box(|j| j["scene"] = 4.into()));
    assert!(msg.contains("scene: Index out of bounds"), "{msg}");
    // A used mesh's POSITION accessor out of range: the loader's own message.
    let msg = error_of(&edited_box(|j| {
        j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 1000.into()
    }));
    assert!(
        msg.contains("mesh 0") && msg.contains("POSITION") && msg.contains("1000"),
        "{msg}"
    );
    // The default scene listing a node that does not exist.
    let msg = error_of(&edited_box(|j| {
        j["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(50.into())
    }));
    assert!(
        msg.contains("scenes[0].nodes[9]: Index out of bounds"),
        "{msg}"
    );
    // A used material's texture that does not exist.
    let msg = error_of(&edited_box(|j| {
        j["materials"][1]["emissiveTexture"] = json!({"index": 0})
    }));
    assert!(msg.contains("materials[1].emissiveTexture.index"), "{msg}");
}

#[test]
fn unused_buffers_are_not_read() {
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::diffuse("white", Vec3::ONE));
    let mesh = b.mesh(&[Vec3::ZERO, Vec3::X, Vec3::Y], None, &[0, 1, 2], m);
    b.node(None, Some(mesh), Mat4::IDENTITY);
    let mut json: Value = serde_json::from_str(&b.to_gltf_embedded()).unwrap();
    push(
        &mut json,
        "buffers",
        json!({"uri": "nowhere.bin", "byteLength": 64}),
    );
    let bytes = serde_json::to_vec(&json).unwrap();
    let scene = load_slice(&bytes, None).expect("an unused buffer's file is never opened");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(scene.triangles.len(), 1);
    // Once a buffer view of a used accessor points at it, it is read (and fails).
    json["bufferViews"][0]["buffer"] = 1.into();
    let e = load_slice(&serde_json::to_vec(&json).unwrap(), None).unwrap_err();
    assert!(matches!(e, SceneError::Buffer { index: 1, .. }), "{e:?}");
}

#[test]
fn unsupported_used_extensions_warn_and_required_ones_fail() {
    let b = common::rich_scene();
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut json: Value = serde_json::from_str(&b.to_gltf_embedded()).unwrap();
        f(&mut json);
        serde_json::to_vec(&json).unwrap()
    };
    let bytes = edit(&|j| {
        let used = j["extensionsUsed"].as_array_mut().unwrap();
        used.push("KHR_materials_clearcoat".into());
        used.push("EXT_made_up".into());
        j["extensionsRequired"] = json!(["KHR_lights_punctual"]);
    });
    let scene = load_slice(&bytes, None).expect("unsupported used extensions still load");
    let w = &scene.warnings;
    let about = |name: &str| w.iter().filter(|w| w.contains(name)).count();
    assert_eq!(about("KHR_materials_clearcoat"), 1, "{w:?}");
    assert_eq!(about("EXT_made_up"), 1, "{w:?}");
    assert_eq!(about("KHR_lights_punctual"), 0, "{w:?}");
    assert_eq!(scene.punctual_lights.len(), 3);

    let bytes = edit(&|j| {
        j["extensionsUsed"]
            .as_array_mut()
            .unwrap()
            .push("EXT_made_up".into());
        j["extensionsRequired"] = json!(["KHR_lights_punctual", "EXT_made_up", "KHR_draco"]);
    });
    let e = load_slice(&bytes, None).unwrap_err();
    assert!(
        matches!(e, SceneError::UnsupportedExtensions { .. }),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("requires the glTF extension(s) EXT_made_up, KHR_draco, which restir"),
        "{msg}"
    );
}

#[test]
fn many_unused_invalid_objects_are_counted_after_the_first_eight() {
    let reference = cornell_box();
    let scene = load_slice(
        &edited_box(|j| {
            for i in 0..20 {
                push(j, "textures", json!({"source": 100 + i}));
            }
        }),
        None,
    )
    .unwrap();
    let w = &scene.warnings;
    assert_eq!(w.len(), 9, "{w:?}");
    assert!(
        w[0].contains("textures[0]") && w[7].contains("textures[7]"),
        "{w:?}"
    );
    assert!(w[8].starts_with("12 more objects"), "{w:?}");
    assert_eq!(scene.triangles, reference.triangles);
}

/// Every number and string of a feature-rich file (plus unused objects, so that the lenient
/// paths are walked too) set in turn to out-of-range or wrong values: each load returns,
/// none panics. Without the gltf crate's whole-document validation, every index the loader
/// follows is checked by the loader.
#[test]
fn every_field_set_to_a_bad_value_never_panics() {
    let mut base: Value = serde_json::from_str(&common::rich_scene().to_gltf_embedded()).unwrap();
    push(&mut base, "textures", json!({"source": 0, "sampler": 0}));
    push(&mut base, "nodes", json!({"mesh": 0, "children": [0]}));
    push(
        &mut base,
        "materials",
        json!({"normalTexture": {"index": 0}}),
    );
    fn leaves(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
        match v {
            Value::Object(map) => {
                for (k, child) in map {
                    path.push(k.clone().into());
                    leaves(child, path, out);
                    path.pop();
                }
            }
            Value::Array(items) => {
                for (i, child) in items.iter().enumerate() {
                    path.push(i.into());
                    leaves(child, path, out);
                    path.pop();
                }
            }
            _ => out.push(path.clone()),
        }
    }
    let mut paths = Vec::new();
    leaves(&base, &mut Vec::new(), &mut paths);
    assert!(paths.len() > 200, "{} leaves", paths.len());
    let bad = [
        json!(4_294_967_295u32),
        json!(1000),
        json!(0),
        json!(-1),
        json!("bogus"),
    ];
    let (mut loads, mut errors, mut panics) = (0, 0, Vec::new());
    for path in &paths {
        for value in &bad {
            let mut json = base.clone();
            let mut slot = &mut json;
            for key in path {
                slot = match key {
                    Value::String(k) => &mut slot[k.as_str()],
                    Value::Number(i) => &mut slot[i.as_u64().unwrap() as usize],
                    _ => unreachable!(),
                };
            }
            *slot = value.clone();
            let bytes = serde_json::to_vec(&json).unwrap();
            match std::panic::catch_unwind(|| load_slice(&bytes, None)) {
                Ok(Ok(_)) => loads += 1,
                Ok(Err(_)) => errors += 1,
                Err(_) => panics.push(format!("{path:?} = {value}")),
            }
        }
    }
    assert!(
        panics.is_empty(),
        "{} panics, first {:?}",
        panics.len(),
        &panics[..panics.len().min(5)]
    );
    assert!(
        loads > 100 && errors > 100,
        "{loads} loads, {errors} errors: the sweep did not bite"
    );
}
