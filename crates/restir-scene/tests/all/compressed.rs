//! KHR_mesh_quantization and EXT_meshopt_compression on real files: every bundled scene and
//! sample model is packed by meshoptimizer's own `gltfpack` (into a temp folder, at test
//! time) and the loaded triangles compared with those of the same file packed without
//! quantization or compression (`-noq`): bit for bit where the decoding is exact (meshopt
//! alone is lossless), within the quantization's step where gltfpack quantized.

use crate::common;

use crate::common::gltfpack::{pack, sources};
use crate::common::TempDir;
use std::collections::HashMap;

use glam::{IVec3, Vec2, Vec3};
use restir_scene::{Scene, Triangle};

fn load(path: &std::path::Path) -> Scene {
    restir_scene::load_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The JSON chunk of a .glb, parsed.
fn glb_json(path: &std::path::Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

fn required(path: &std::path::Path) -> Vec<String> {
    glb_json(path)["extensionsRequired"]
        .as_array()
        .map(|a| a.iter().map(|v| v.as_str().unwrap().to_string()).collect())
        .unwrap_or_default()
}

/// Whether a primitive of the .glb has a TANGENT attribute.
fn has_tangents(path: &std::path::Path) -> bool {
    let json = glb_json(path);
    let meshes = json["meshes"].as_array().cloned().unwrap_or_default();
    meshes.iter().any(|m| {
        m["primitives"]
            .as_array()
            .is_some_and(|p| p.iter().any(|p| p["attributes"].get("TANGENT").is_some()))
    })
}

/// `t` with its corners rotated by `r` (the winding, and so the front face, is kept: the
/// meshopt index codec may rotate a triangle's corners).
fn rotated(t: &Triangle, r: usize) -> Triangle {
    let rot = |k: usize| (k + r) % 3;
    Triangle {
        positions: [0, 1, 2].map(|k| t.positions[rot(k)]),
        normals: [0, 1, 2].map(|k| t.normals[rot(k)]),
        uvs: [0, 1, 2].map(|k| t.uvs[rot(k)]),
        uvs1: [0, 1, 2].map(|k| t.uvs1[rot(k)]),
        tangents: [0, 1, 2].map(|k| t.tangents[rot(k)]),
        material: t.material,
    }
}

/// The bits of what the file itself says about a triangle: positions, UVs and material.
/// Normals (without NORMAL, the geometric one) and tangents (without TANGENT, MikkTSpace's)
/// are derived from the corners in order, so a rotated triangle may round them differently.
fn key(t: &Triangle) -> Vec<u32> {
    let mut v: Vec<u32> = Vec::new();
    for c in 0..3 {
        v.extend(t.positions[c].to_array().map(f32::to_bits));
        v.extend(t.uvs[c].to_array().map(f32::to_bits));
        v.extend(t.uvs1[c].to_array().map(f32::to_bits));
    }
    v.push(t.material);
    v
}

/// Each triangle rotated to its smallest [`key`], the list sorted by key: two scenes whose
/// triangles are the same up to order and corner rotation give equal keys.
fn canonical(scene: &Scene) -> Vec<(Vec<u32>, Triangle)> {
    let mut all: Vec<(Vec<u32>, Triangle)> = scene
        .triangles
        .iter()
        .map(|t| {
            (0..3)
                .map(|r| rotated(t, r))
                .map(|t| (key(&t), t))
                .min_by(|a, b| a.0.cmp(&b.0))
                .unwrap()
        })
        .collect();
    all.sort_by(|a, b| a.0.cmp(&b.0));
    all
}

/// Largest differences between two triangles' attributes.
#[derive(Clone, Copy, Debug, Default)]
struct Diff {
    position: f32,
    normal: f32,
    uv: f32,
    tangent: f32,
}

fn diff(a: &Triangle, b: &Triangle) -> Diff {
    let mut d = Diff::default();
    for c in 0..3 {
        d.position = d
            .position
            .max((a.positions[c] - b.positions[c]).abs().max_element());
        d.normal = d
            .normal
            .max((a.normals[c] - b.normals[c]).abs().max_element());
        d.uv = d.uv.max((a.uvs[c] - b.uvs[c]).abs().max_element());
        d.uv = d.uv.max((a.uvs1[c] - b.uvs1[c]).abs().max_element());
        d.tangent = d
            .tangent
            .max((a.tangents[c] - b.tangents[c]).abs().max_element());
    }
    d
}

/// The smallest difference between `a` and a rotation of `b`.
fn best_diff(a: &Triangle, b: &Triangle) -> Diff {
    (0..3)
        .map(|r| diff(a, &rotated(b, r)))
        .min_by(|x, y| {
            (x.position, x.uv, x.normal)
                .partial_cmp(&(y.position, y.uv, y.normal))
                .unwrap()
        })
        .unwrap()
}

fn extent(points: impl Iterator<Item = Vec3>) -> f32 {
    let (lo, hi) = points.fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| (lo.min(p), hi.max(p)));
    (hi - lo).max_element()
}

fn uv_extent(scene: &Scene) -> f32 {
    let (lo, hi) = scene
        .triangles
        .iter()
        .flat_map(|t| t.uvs.iter().chain(&t.uvs1))
        .fold((Vec2::MAX, Vec2::MIN), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    (hi - lo).max_element().max(1.0)
}

/// `scene` with each triangle's UVs put through its material's KHR_texture_transform (that
/// of the first texture on each UV set): gltfpack dequantizes texture coordinates there.
fn with_uv_transforms(scene: &Scene) -> Scene {
    let mut out = scene.clone();
    for t in &mut out.triangles {
        let m = &scene.materials[t.material as usize];
        let refs = [
            m.base_color_texture,
            m.metallic_roughness_texture,
            m.normal_texture,
            m.emissive_texture,
        ];
        for (set, uvs) in [(0, &mut t.uvs), (1, &mut t.uvs1)] {
            if let Some(r) = refs.iter().flatten().find(|r| r.tex_coord == set) {
                let [a, b] = r.transform.matrix();
                for uv in uvs.iter_mut() {
                    let p = uv.extend(1.0);
                    *uv = Vec2::new(a.dot(p), b.dot(p));
                }
            }
        }
    }
    out
}

fn centroid(t: &Triangle) -> Vec3 {
    (t.positions[0] + t.positions[1] + t.positions[2]) / 3.0
}

/// Checks that every triangle of `quantized` has one in `plain` (same material, centroid
/// within a step) that it matches within the step of gltfpack's default quantization:
/// 14-bit positions over the scene's extent, 12-bit UVs, 8-bit normals and tangents (gltfpack
/// may reorder triangles when it compresses). Returns the largest differences seen, as
/// fractions of the tolerances (tangents: absolute).
fn assert_within_quantization(
    what: &str,
    plain: &Scene,
    quantized: &Scene,
    file_tangents: bool,
) -> Diff {
    assert_eq!(
        plain.triangles.len(),
        quantized.triangles.len(),
        "{what}: triangle count"
    );
    let (plain, quantized) = (&with_uv_transforms(plain), &with_uv_transforms(quantized));
    let size = extent(plain.triangles.iter().flat_map(|t| t.positions));
    // One full quantization step (the error is at most half of one), and float rounding.
    let position_tolerance = size / ((1 << 14) - 1) as f32 + size * 1e-6;
    let uv_tolerance = uv_extent(plain) / ((1 << 12) - 1) as f32;
    // 8-bit normalized components: half a step is 0.004 before renormalisation.
    let direction_tolerance = 0.03;
    // Tangents without TANGENT are MikkTSpace's, from the quantized UVs: on a sliver a UV
    // step turns them by many degrees, so only their mean difference is bounded then.
    let tangent_tolerance = if file_tangents { 0.03 } else { f32::INFINITY };
    let mut tangent_sum = 0.0f64;
    let cell = 2.0 * position_tolerance;
    let cell_of = |p: Vec3| (p / cell).floor().as_ivec3();
    let mut grid: HashMap<IVec3, Vec<usize>> = HashMap::new();
    for (i, t) in plain.triangles.iter().enumerate() {
        grid.entry(cell_of(centroid(t))).or_default().push(i);
    }
    let mut worst = Diff::default();
    for (i, q) in quantized.triangles.iter().enumerate() {
        let home = cell_of(centroid(q));
        let mut best: Option<(Diff, &Triangle)> = None;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let near = grid.get(&(home + IVec3::new(dx, dy, dz)));
                    for &j in near.into_iter().flatten() {
                        let p = &plain.triangles[j];
                        if p.material != q.material {
                            continue;
                        }
                        let d = best_diff(p, q);
                        let score = |d: &Diff| {
                            d.position / position_tolerance
                                + d.uv / uv_tolerance
                                + d.normal / direction_tolerance
                        };
                        if best.as_ref().is_none_or(|(b, _)| score(&d) < score(b)) {
                            best = Some((d, p));
                        }
                    }
                }
            }
        }
        let Some((d, p)) = best else {
            panic!(
                "{what}: triangle {i} has no triangle of its material near it in the source: {q:?}"
            );
        };
        assert!(
            d.position <= position_tolerance
                && d.uv <= uv_tolerance
                && d.normal <= direction_tolerance
                && d.tangent <= tangent_tolerance,
            "{what}: triangle {i} differs by {d:?}, more than the quantization's step \
             (positions {position_tolerance}, uvs {uv_tolerance}, normals \
             {direction_tolerance}, tangents {tangent_tolerance}):\n{p:?}\n{q:?}"
        );
        worst.position = worst.position.max(d.position / position_tolerance);
        worst.uv = worst.uv.max(d.uv / uv_tolerance);
        worst.normal = worst.normal.max(d.normal / direction_tolerance);
        worst.tangent = worst.tangent.max(d.tangent);
        tangent_sum += d.tangent as f64;
    }
    let tangent_mean = tangent_sum / quantized.triangles.len() as f64;
    // MikkTSpace's tangents on the test's spheres (UV triangles a few 12-bit steps wide)
    // turn by a degree or two on average.
    let mean_tolerance = if file_tangents { 0.01 } else { 0.05 };
    assert!(
        tangent_mean <= mean_tolerance,
        "{what}: the tangents differ by {tangent_mean} on average"
    );
    worst
}

#[test]
fn meshopt_compression_decodes_bit_exactly() {
    let dir = TempDir::new();
    for (name, source) in sources() {
        let plain = load(&pack(
            &source,
            dir.path(),
            &format!("{name}-noq"),
            &["-noq"],
        ));
        for (tag, flags) in [("c", ["-noq", "-c"]), ("cc", ["-noq", "-cc"])] {
            let path = pack(&source, dir.path(), &format!("{name}-noq-{tag}"), &flags);
            assert!(
                required(&path).contains(&"EXT_meshopt_compression".to_string()),
                "{name} {flags:?}: gltfpack did not compress ({:?})",
                required(&path)
            );
            let compressed = load(&path);
            assert_eq!(
                compressed.triangles.len(),
                plain.triangles.len(),
                "{name} {flags:?}: triangle count"
            );
            let (ca, cb) = (canonical(&compressed), canonical(&plain));
            for (i, ((ka, ta), (kb, tb))) in ca.iter().zip(&cb).enumerate() {
                assert!(
                    ka == kb,
                    "{name} {flags:?}: decoded triangle {i} (in sorted order) differs from the \
                     uncompressed file's:\n{ta:?}\n{tb:?}"
                );
                // Derived from the corners in order: rounding only.
                let d = diff(ta, tb);
                assert!(
                    d.normal <= 1e-5 && d.tangent <= 1e-4,
                    "{name} {flags:?}: triangle {i}'s normals or tangents differ by {d:?}"
                );
            }
            assert_eq!(compressed.materials, plain.materials, "{name} {flags:?}");
        }
    }
}

#[test]
fn quantized_and_compressed_files_match_their_sources_within_the_quantization_step() {
    let dir = TempDir::new();
    for (name, source) in sources() {
        let plain_path = pack(&source, dir.path(), &format!("{name}-noq"), &["-noq"]);
        let plain = load(&plain_path);
        for flags in [&[][..], &["-c"], &["-cc"]] {
            let tag = flags.join("");
            let path = pack(&source, dir.path(), &format!("{name}-q{tag}"), flags);
            assert!(
                required(&path).contains(&"KHR_mesh_quantization".to_string()),
                "{name} {flags:?}: gltfpack did not quantize"
            );
            let quantized = load(&path);
            let worst = assert_within_quantization(
                &format!("{name} {flags:?}"),
                &plain,
                &quantized,
                has_tangents(&plain_path),
            );
            eprintln!("{name} {flags:?}: worst / tolerance {worst:?}");
        }
    }
}

/// `glb` with its JSON chunk edited by `f` (the binary chunk kept).
fn edit_glb(glb: &[u8], f: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    f(&mut json);
    let mut text = serde_json::to_vec(&json).unwrap();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let rest = &glb[20 + json_len..];
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + text.len() + rest.len()) as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(text);
    out.extend(rest);
    out
}

/// Malformed EXT_meshopt_compression views: each a clear error naming the view and the
/// extension (what is wrong in it), never a panic or an abort in the decoder.
#[test]
fn malformed_meshopt_views_are_clear_errors() {
    let dir = TempDir::new();
    let root = common::gltfpack::repo_root();
    let source = root.join("assets/sphere-grid.gltf");
    let glb = std::fs::read(pack(&source, dir.path(), "sg", &["-cc"])).unwrap();
    restir_scene::load_slice(&glb, None).expect("the unedited file loads");
    let json = glb_json(&dir.path().join("sg.glb"));
    let views = json["bufferViews"].as_array().unwrap();
    let find = |mode: &str, filter: Option<&str>| {
        views
            .iter()
            .position(|v| {
                let e = &v["extensions"]["EXT_meshopt_compression"];
                e["mode"] == mode && e["filter"].as_str() == filter
            })
            .unwrap_or_else(|| panic!("gltfpack wrote no {mode} {filter:?} view"))
    };
    let attributes = find("ATTRIBUTES", None);
    let octahedral = find("ATTRIBUTES", Some("OCTAHEDRAL"));
    let triangles = find("TRIANGLES", None);
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let ext = |view: usize, field: &'static str, value: serde_json::Value| -> Edit {
        Box::new(move |j| {
            j["bufferViews"][view]["extensions"]["EXT_meshopt_compression"][field] = value.clone()
        })
    };
    let get = |view: usize, field: &str| {
        views[view]["extensions"]["EXT_meshopt_compression"][field]
            .as_u64()
            .unwrap()
    };
    let cases: Vec<(&str, usize, Edit, &str)> = vec![
        (
            "truncated vertex stream",
            attributes,
            ext(
                attributes,
                "byteLength",
                (get(attributes, "byteLength") / 2).into(),
            ),
            "truncated or corrupt",
        ),
        (
            "truncated index stream",
            triangles,
            ext(
                triangles,
                "byteLength",
                (get(triangles, "byteLength") / 2).into(),
            ),
            "truncated or corrupt",
        ),
        (
            "more vertices than the view holds",
            attributes,
            ext(attributes, "count", (get(attributes, "count") + 1).into()),
            "do not fit in the view's byteLength",
        ),
        (
            "fewer indices than encoded",
            triangles,
            ext(triangles, "count", (get(triangles, "count") - 3).into()),
            "truncated or corrupt",
        ),
        (
            "TRIANGLES count not a multiple of 3",
            triangles,
            ext(triangles, "count", (get(triangles, "count") - 1).into()),
            "not a multiple of 3",
        ),
        (
            "unknown filter",
            octahedral,
            ext(octahedral, "filter", "WAVELET".into()),
            "malformed",
        ),
        (
            "unknown mode",
            attributes,
            ext(attributes, "mode", "STRIPS".into()),
            "malformed",
        ),
        (
            "OCTAHEDRAL on a 12-byte stride",
            octahedral,
            Box::new(move |j| {
                let e = &mut j["bufferViews"][octahedral]["extensions"]["EXT_meshopt_compression"];
                e["byteStride"] = 12.into();
                e["count"] = 1.into();
            }),
            "OCTAHEDRAL needs byteStride 4 or 8",
        ),
        (
            "a filter on an index stream",
            triangles,
            ext(triangles, "filter", "EXPONENTIAL".into()),
            "only valid with mode ATTRIBUTES",
        ),
        (
            "stride not a multiple of 4",
            attributes,
            ext(attributes, "byteStride", 6.into()),
            "must be a multiple of 4",
        ),
        (
            "3-byte indices",
            triangles,
            ext(triangles, "byteStride", 3.into()),
            "must be 2 or 4",
        ),
        (
            "compressed bytes outside their buffer",
            attributes,
            ext(attributes, "byteOffset", 1_000_000_000u64.into()),
            "lie outside buffer",
        ),
        (
            "a missing buffer",
            attributes,
            ext(attributes, "buffer", 7.into()),
            "buffer 7, which does not exist",
        ),
        (
            "a huge count",
            attributes,
            ext(attributes, "count", (1u64 << 40).into()),
            "more than restir decodes",
        ),
    ];
    for (what, view, edit, expected) in cases {
        let bytes = edit_glb(&glb, edit);
        let result = std::panic::catch_unwind(|| restir_scene::load_slice(&bytes, None));
        let Ok(result) = result else {
            panic!("{what}: the loader panicked");
        };
        let e = result
            .err()
            .unwrap_or_else(|| panic!("{what}: the file loaded"));
        let msg = e.to_string();
        assert!(
            msg.contains(&format!("buffer view {view} (EXT_meshopt_compression)"))
                && msg.contains(expected),
            "{what}: {msg}"
        );
    }
}

/// No Draco decoder is in: a file that requires KHR_draco_mesh_compression is an error that
/// names it and gives the commands that convert it; one that only uses it (uncompressed
/// fallback data beside) loads, with the usual warning.
#[test]
fn draco_is_an_error_that_says_how_to_convert() {
    let mut b = restir_scene::generate::GltfBuilder::new();
    let m = b.material(&restir_scene::generate::MaterialDesc::diffuse(
        "white",
        Vec3::ONE,
    ));
    let positions = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let mesh = b.mesh_with(
        None,
        &[restir_scene::generate::PrimitiveDesc::triangles(
            &positions,
            &[0, 1, 2],
            m,
        )],
    );
    b.node(None, Some(mesh), glam::Mat4::IDENTITY);
    let mut json: serde_json::Value = serde_json::from_str(&b.to_gltf_embedded()).unwrap();
    json["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    let scene = restir_scene::load_slice(&serde_json::to_vec(&json).unwrap(), None).unwrap();
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("KHR_draco_mesh_compression is not supported")),
        "{:?}",
        scene.warnings
    );
    json["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    let msg = restir_scene::load_slice(&serde_json::to_vec(&json).unwrap(), None)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("requires KHR_draco_mesh_compression")
            && msg.contains("gltfpack -i in.glb -o out.glb -noq")
            && msg.contains("gltf-transform copy in.glb out.glb"),
        "{msg}"
    );
}

/// The EXPONENTIAL filter (float positions) and mode INDICES (an index sequence), which
/// gltfpack 0.18 does not write for meshes: a file made with meshoptimizer's own encoders
/// (the `meshopt` crate), loaded back within the filter's 16-bit mantissa.
#[test]
fn exponential_filter_and_index_sequences_decode() {
    use base64::Engine as _;
    let mut rng = restir_math::Pcg32::new(5);
    let n = 63;
    let mut r = || rng.next_f32() * 200.0 - 100.0;
    let positions: Vec<[f32; 3]> = (0..n).map(|_| [r(), r() * 0.01, r() * 1e3]).collect();
    let indices: Vec<u32> = (0..n as u32).collect();
    let exp = meshopt::encode_filter_exp(&positions, 16, meshopt::EncodeExpMode::Separate);
    let mut data = meshopt::encode_vertex_buffer(&exp).unwrap();
    while !data.len().is_multiple_of(4) {
        data.push(0);
    }
    let vertex_bytes = data.len();
    data.extend(meshopt::encode_index_sequence(&indices, n).unwrap());
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&data)
    );
    let meshopt = |offset: usize, length: usize, stride: usize, mode: &str, filter: &str| {
        let mut e = serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": length,
            "byteStride": stride, "count": n, "mode": mode});
        if !filter.is_empty() {
            e["filter"] = filter.into();
        }
        serde_json::json!({ "EXT_meshopt_compression": e })
    };
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["EXT_meshopt_compression"],
        "extensionsRequired": ["EXT_meshopt_compression"],
        "buffers": [
            {"uri": uri, "byteLength": data.len()},
            {"byteLength": n * 16, "extensions": {"EXT_meshopt_compression": {"fallback": true}}}
        ],
        "bufferViews": [
            {"buffer": 1, "byteOffset": 0, "byteLength": n * 12, "byteStride": 12,
             "extensions": meshopt(0, vertex_bytes, 12, "ATTRIBUTES", "EXPONENTIAL")},
            {"buffer": 1, "byteOffset": n * 12, "byteLength": n * 4,
             "extensions": meshopt(vertex_bytes, data.len() - vertex_bytes, 4, "INDICES", "")}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
             "min": [-1e6, -1e6, -1e6], "max": [1e6, 1e6, 1e6]},
            {"bufferView": 1, "componentType": 5125, "count": n, "type": "SCALAR"}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    });
    let scene = restir_scene::load_slice(&serde_json::to_vec(&json).unwrap(), None).unwrap();
    assert_eq!(scene.triangles.len(), n / 3);
    for (k, t) in scene.triangles.iter().enumerate() {
        for c in 0..3 {
            let expected = Vec3::from(positions[3 * k + c]);
            let d = (t.positions[c] - expected).abs();
            let tolerance = expected.abs() * 2f32.powi(-15) + Vec3::splat(1e-30);
            assert!(
                d.cmple(tolerance).all(),
                "triangle {k} corner {c}: {} vs {expected}",
                t.positions[c]
            );
        }
    }
}
