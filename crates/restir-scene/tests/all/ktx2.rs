//! KHR_texture_basisu: KTX2 textures (written here with the `ktx2` crate's own header, level
//! index and data-format-descriptor serialisers; Zstd levels with the `zstd` crate) load to
//! exactly the texels of the same image as PNG, in the colour space of their slot; a texture
//! with a KTX2 and a PNG source takes the KTX2 one when restir decodes it, else the PNG (with
//! a warning); Basis Universal payloads without a fallback, and corrupt files, are errors.

use crate::common;

use base64::Engine as _;
use glam::{Vec2, Vec3};
use ktx2::{Format, Header, LevelIndex, SupercompressionScheme};
use restir_scene::generate::{GltfBuilder, MaterialDesc, PrimitiveDesc};
use restir_scene::{load_slice, Scene};
use serde_json::{json, Value};

const W: u32 = 5;
const H: u32 = 3;

/// A gradient with every channel different, alpha included (channels wrap around 256).
fn texels(seed: u32) -> Vec<[u8; 4]> {
    (0..W * H)
        .map(|i| [i * 17 + seed, 250 - i * 13, i * 7 + 3 * seed, 255 - i].map(|c| c as u8))
        .collect()
}

/// A KTX2 file of `pixels` (W x H) in `format` (None: a Basis Universal file, BasisLZ,
/// whose payload is just bytes), level 0 only, Zstd-supercompressed at `zstd_level`.
fn ktx2_file(pixels: &[[u8; 4]], format: Option<Format>, zstd_level: Option<i32>) -> Vec<u8> {
    let raw: Vec<u8> = pixels.iter().flatten().copied().collect();
    let (level, scheme) = match (format, zstd_level) {
        (None, _) => (raw.clone(), Some(SupercompressionScheme::BasisLZ)),
        (Some(_), Some(l)) => (
            zstd::bulk::compress(&raw, l).unwrap(),
            Some(SupercompressionScheme::Zstandard),
        ),
        (Some(_), None) => (raw.clone(), None),
    };
    let (dfd, type_size) = match format {
        Some(f) => {
            let (basic, type_size) = ktx2::dfd::Basic::from_format(f).unwrap();
            (ktx2::dfd::Block::Basic(basic).to_vec(), type_size)
        }
        None => {
            let (mut basic, _) = ktx2::dfd::Basic::from_format(Format::R8G8B8A8_SRGB).unwrap();
            basic.color_model = Some(ktx2::ColorModel::ETC1S);
            (ktx2::dfd::Block::Basic(basic).to_vec(), 1)
        }
    };
    let dfd_offset = Header::LENGTH + LevelIndex::LENGTH;
    let dfd_length = 4 + dfd.len();
    let level_offset = (dfd_offset + dfd_length).next_multiple_of(16);
    let header = Header {
        format,
        type_size,
        pixel_width: W,
        pixel_height: H,
        pixel_depth: 0,
        layer_count: 0,
        face_count: 1,
        level_count: 1,
        supercompression_scheme: scheme,
        index: ktx2::Index {
            dfd_byte_offset: dfd_offset as u32,
            dfd_byte_length: dfd_length as u32,
            kvd_byte_offset: 0,
            kvd_byte_length: 0,
            sgd_byte_offset: 0,
            sgd_byte_length: 0,
        },
    };
    let mut out = header.as_bytes().to_vec();
    out.extend(
        LevelIndex {
            byte_offset: level_offset as u64,
            byte_length: level.len() as u64,
            uncompressed_byte_length: if format.is_some() {
                raw.len() as u64
            } else {
                0
            },
        }
        .as_bytes(),
    );
    out.extend((dfd_length as u32).to_le_bytes());
    out.extend(dfd);
    out.resize(level_offset, 0);
    out.extend(level);
    out
}

/// A textured quad: base colour texture 0 (`base`), metallic-roughness texture 1 (`mr`).
fn quad(base: &[[u8; 4]], mr: &[[u8; 4]]) -> Value {
    let mut b = GltfBuilder::new();
    let t0 = b.texture_png(&common::png(W, H, base));
    let t1 = b.texture_png(&common::png(W, H, mr));
    let m = b.material(&MaterialDesc {
        base_color_texture: Some(t0),
        metallic_roughness_texture: Some(t1),
        ..MaterialDesc::diffuse("textured", Vec3::ONE)
    });
    let positions = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    let uvs = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
    let mesh = b.mesh_with(
        Some("quad"),
        &[PrimitiveDesc {
            uvs: Some(&uvs),
            ..PrimitiveDesc::triangles(&positions, &[0, 1, 2, 0, 2, 3], m)
        }],
    );
    b.node(None, Some(mesh), glam::Mat4::IDENTITY);
    serde_json::from_str(&b.to_gltf_embedded()).unwrap()
}

/// Gives texture `texture` of `json` the KTX2 image `ktx2` as its KHR_texture_basisu source;
/// without `keep_fallback` the texture loses its own (PNG) source.
fn add_ktx2(json: &mut Value, texture: usize, ktx2: &[u8], keep_fallback: bool) {
    let uri = format!(
        "data:image/ktx2;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(ktx2)
    );
    let images = json["images"].as_array_mut().unwrap();
    images.push(json!({ "uri": uri, "mimeType": "image/ktx2" }));
    let image = images.len() - 1;
    let t = &mut json["textures"][texture];
    t["extensions"] = json!({ "KHR_texture_basisu": { "source": image } });
    if !keep_fallback {
        t.as_object_mut().unwrap().remove("source");
    }
    for list in ["extensionsUsed", "extensionsRequired"] {
        if !keep_fallback || list == "extensionsUsed" {
            let l = json[list].as_array().cloned().unwrap_or_default();
            let mut l: Vec<Value> = l
                .into_iter()
                .filter(|v| v != "KHR_texture_basisu")
                .collect();
            l.push("KHR_texture_basisu".into());
            json[list] = Value::Array(l);
        }
    }
}

fn load(json: &Value) -> Result<Scene, restir_scene::SceneError> {
    load_slice(&serde_json::to_vec(json).unwrap(), None)
}

fn texture_of(
    scene: &Scene,
    slot: fn(&restir_scene::Material) -> Option<restir_scene::TextureRef>,
) -> &[[u8; 4]] {
    let r = slot(&scene.materials[0]).expect("the slot has a texture");
    &scene.textures[r.texture as usize].texels
}

fn srgb_to_linear(c: u8) -> u8 {
    let c = c as f32 / 255.0;
    let l = if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    };
    (l * 255.0).round() as u8
}

fn linear_to_srgb(c: u8) -> u8 {
    let c = c as f32 / 255.0;
    let s = if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

#[test]
fn ktx2_rgba8_textures_load_as_their_pngs() {
    let (base, mr) = (texels(1), texels(40));
    let reference = load(&quad(&base, &mr)).unwrap();
    for zstd in [None, Some(3), Some(19)] {
        let mut json = quad(&base, &mr);
        add_ktx2(
            &mut json,
            0,
            &ktx2_file(&base, Some(Format::R8G8B8A8_SRGB), zstd),
            false,
        );
        add_ktx2(
            &mut json,
            1,
            &ktx2_file(&mr, Some(Format::R8G8B8A8_UNORM), zstd),
            false,
        );
        let scene = load(&json).unwrap_or_else(|e| panic!("zstd {zstd:?}: {e}"));
        // The same texels, so the same scene (and, the renderer being deterministic, the
        // same image).
        assert_eq!(scene.textures, reference.textures, "zstd {zstd:?}");
        assert_eq!(scene.triangles, reference.triangles);
        assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    }
}

#[test]
fn ktx2_in_the_other_colour_space_is_converted_to_the_slots() {
    let (base, mr) = (texels(1), texels(40));
    let mut json = quad(&base, &mr);
    // Linear data in the sRGB base-colour slot, sRGB data in the linear one.
    add_ktx2(
        &mut json,
        0,
        &ktx2_file(&base, Some(Format::R8G8B8A8_UNORM), Some(3)),
        false,
    );
    add_ktx2(
        &mut json,
        1,
        &ktx2_file(&mr, Some(Format::R8G8B8A8_SRGB), None),
        false,
    );
    let scene = load(&json).unwrap();
    let convert = |t: &[[u8; 4]], f: fn(u8) -> u8| -> Vec<[u8; 4]> {
        t.iter()
            .map(|p| [f(p[0]), f(p[1]), f(p[2]), p[3]])
            .collect()
    };
    assert_eq!(
        texture_of(&scene, |m| m.base_color_texture),
        convert(&base, linear_to_srgb)
    );
    assert_eq!(
        texture_of(&scene, |m| m.metallic_roughness_texture),
        convert(&mr, srgb_to_linear)
    );
}

#[test]
fn a_texture_with_ktx2_and_png_sources_takes_the_one_restir_decodes() {
    let (base, mr, other) = (texels(1), texels(40), texels(90));
    // Decodable KTX2 (different texels from the PNG, to tell them apart): the KTX2 one.
    let mut json = quad(&base, &mr);
    add_ktx2(
        &mut json,
        0,
        &ktx2_file(&other, Some(Format::R8G8B8A8_SRGB), Some(3)),
        true,
    );
    let scene = load(&json).unwrap();
    assert_eq!(texture_of(&scene, |m| m.base_color_texture), &other[..]);
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    // Basis Universal: the PNG, with a warning that says why.
    let mut json = quad(&base, &mr);
    add_ktx2(&mut json, 0, &ktx2_file(&other, None, None), true);
    let scene = load(&json).unwrap();
    assert_eq!(texture_of(&scene, |m| m.base_color_texture), &base[..]);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("KHR_texture_basisu image is not used")
                && w.contains("Basis Universal")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn basis_universal_without_fallback_is_an_error_saying_how_to_convert() {
    let (base, mr) = (texels(1), texels(40));
    let mut json = quad(&base, &mr);
    add_ktx2(&mut json, 0, &ktx2_file(&base, None, None), false);
    let msg = load(&json).unwrap_err().to_string();
    assert!(
        msg.contains("Basis Universal (ETC1S/BasisLZ)")
            && msg.contains("gltf-transform ktxdecompress"),
        "{msg}"
    );
    // Another format: named.
    let mut json = quad(&base, &mr);
    let mut file = ktx2_file(&base, Some(Format::R8G8B8A8_SRGB), None);
    // VK_FORMAT_R8G8B8A8_UINT
    file[12..16].copy_from_slice(&41u32.to_le_bytes());
    add_ktx2(&mut json, 0, &file, false);
    let msg = load(&json).unwrap_err().to_string();
    assert!(msg.contains("R8G8B8A8_UINT"), "{msg}");
}

/// Every truncation and many byte changes of a KTX2 texture (Zstd and not): an error or a
/// texture, never a panic; the truncations are all errors.
#[test]
fn corrupt_ktx2_is_an_error_never_a_panic() {
    let (base, mr) = (texels(1), texels(40));
    for zstd in [None, Some(3)] {
        let file = ktx2_file(&base, Some(Format::R8G8B8A8_SRGB), zstd);
        let try_load = |bytes: &[u8], what: String, must_fail: bool| {
            let mut json = quad(&base, &mr);
            add_ktx2(&mut json, 0, bytes, false);
            let result = std::panic::catch_unwind(|| load(&json));
            match result {
                Err(_) => panic!("zstd {zstd:?}, {what}: the loader panicked"),
                Ok(Ok(_)) if must_fail => panic!("zstd {zstd:?}, {what}: it loaded"),
                Ok(Err(e)) => {
                    let msg = e.to_string();
                    assert!(msg.contains("image 2"), "{what}: {msg}");
                }
                Ok(Ok(_)) => {}
            }
        };
        for len in 12..file.len() {
            try_load(&file[..len], format!("truncated to {len} bytes"), true);
        }
        let mut rng = restir_math::Pcg32::new(7);
        for at in 12..file.len() {
            for value in [0x00, 0xff, file[at] ^ 0x80, rng.next_u32() as u8] {
                let mut bytes = file.clone();
                bytes[at] = value;
                try_load(&bytes, format!("byte {at} set to {value:#04x}"), false);
            }
        }
    }
}
