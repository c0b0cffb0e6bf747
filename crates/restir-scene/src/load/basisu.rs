//! KHR_texture_basisu: textures whose image is a KTX2 file. The container is read by the
//! `ktx2` crate; restir decodes RGBA8 payloads (VK_FORMAT_R8G8B8A8_UNORM or _SRGB),
//! uncompressed or Zstandard-supercompressed (the `zstd` crate), level 0 only (restir makes
//! its own mips). Basis Universal payloads (BasisLZ/ETC1S, UASTC) and other formats are
//! [`Ktx2Error::Unsupported`]: the loader then takes the texture's PNG/JPEG fallback
//! `source` when it has one (with a warning), else fails saying how to convert the file.
//!
//! The texels come out as restir keeps every texture: base colour and emissive sRGB-encoded,
//! the others linear; a KTX2 payload in the other transfer function is converted.

use gltf::json;

/// The extension's name, as in `extensionsUsed`.
pub const NAME: &str = "KHR_texture_basisu";

/// The first bytes of every KTX2 file.
const MAGIC: [u8; 12] = [
    0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
];

/// Textures larger than this many texels are refused (a corrupt header must not make the
/// loader allocate gigabytes).
const MAX_TEXELS: u64 = 1 << 28;

/// How to get a file restir reads from one with Basis Universal textures.
const CONVERT: &str = "convert the textures to PNG, e.g. `gltf-transform ktxdecompress in.glb \
                       out.glb` (npm i -g @gltf-transform/cli), or re-export without \
                       KTX2/Basis textures";

#[derive(Debug)]
pub enum Ktx2Error {
    /// A valid KTX2 file whose payload restir does not decode.
    Unsupported(String),
    /// Not a valid KTX2 file, or its payload is cut off or corrupt.
    Corrupt(String),
}

impl std::fmt::Display for Ktx2Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ktx2Error::Unsupported(why) | Ktx2Error::Corrupt(why) => f.write_str(why),
        }
    }
}

pub fn is_ktx2(bytes: &[u8]) -> bool {
    bytes.starts_with(&MAGIC)
}

/// The image index of texture `texture`'s KHR_texture_basisu source, if it has one (None
/// also when the extension object is malformed: validation reports nothing for it, and the
/// texture then uses its `source`).
pub(super) fn basisu_source(texture: &json::Texture) -> Option<usize> {
    let ext = texture.extensions.as_ref()?.others.get(NAME)?;
    ext.get("source")?.as_u64().map(|s| s as usize)
}

/// A texture with a KHR_texture_basisu source and no `source` of its own gets the KTX2 image
/// as its `source`, so that the document is valid and the texture names its image (the
/// loader decodes it as KTX2 by its content).
pub(super) fn adopt_sources(root: &mut json::Root) {
    for texture in &mut root.textures {
        if texture.source.value() == u32::MAX as usize {
            if let Some(source) = basisu_source(texture) {
                texture.source = json::Index::new(source as u32);
            }
        }
    }
}

/// Decodes level 0 of a KTX2 file to RGBA8 texels (row-major from the top-left), as
/// sRGB-encoded values when `srgb` (base colour, emissive), linear otherwise.
pub fn decode(bytes: &[u8], srgb: bool) -> Result<(u32, u32, Vec<[u8; 4]>), Ktx2Error> {
    if let Some(at) = bad_block_dimension(bytes) {
        return Err(Ktx2Error::Corrupt(format!(
            "its data format descriptor is corrupt (texel block dimension 256 at byte {at})"
        )));
    }
    let reader = ::ktx2::Reader::new(bytes)
        .map_err(|e| Ktx2Error::Corrupt(format!("not a valid KTX2 file ({e:?})")))?;
    let header = reader.header();
    let (width, height) = (header.pixel_width, header.pixel_height.max(1));
    if header.pixel_depth > 1 || header.layer_count > 1 || header.face_count != 1 {
        return Err(Ktx2Error::Unsupported(format!(
            "a 3D, array or cube-map KTX2 texture (depth {}, layers {}, faces {}); glTF \
             textures are 2D",
            header.pixel_depth, header.layer_count, header.face_count
        )));
    }
    let texels = width as u64 * height as u64;
    if texels > MAX_TEXELS {
        return Err(Ktx2Error::Corrupt(format!(
            "{width} x {height} texels is more than restir loads"
        )));
    }
    let scheme = header.supercompression_scheme;
    let file_srgb = match header.format {
        Some(::ktx2::Format::R8G8B8A8_SRGB) => true,
        Some(::ktx2::Format::R8G8B8A8_UNORM) => {
            reader.transfer_function() == Some(::ktx2::TransferFunction::SRGB)
        }
        None => {
            return Err(Ktx2Error::Unsupported(format!(
                "a Basis Universal ({}) KTX2 texture, which restir does not transcode; {CONVERT}",
                if scheme == Some(::ktx2::SupercompressionScheme::BasisLZ) {
                    "ETC1S/BasisLZ"
                } else {
                    "UASTC"
                }
            )))
        }
        Some(format) => {
            return Err(Ktx2Error::Unsupported(format!(
                "a KTX2 texture in {format:?}; restir decodes R8G8B8A8_UNORM and _SRGB \
                 (uncompressed or Zstd); {CONVERT}"
            )))
        }
    };
    let level = reader
        .levels()
        .next()
        .ok_or_else(|| Ktx2Error::Corrupt("the KTX2 file has no mip level".into()))?;
    let size = (texels * 4) as usize;
    let data = match scheme {
        None => level.data.to_vec(),
        Some(::ktx2::SupercompressionScheme::Zstandard) => {
            let mut out = Vec::with_capacity(size);
            let mut decoder = zstd::stream::read::Decoder::new(level.data)
                .map_err(|e| Ktx2Error::Corrupt(format!("its Zstd stream is corrupt ({e})")))?;
            // At most one byte more than a level holds, to tell a too-long level from a
            // right one without reading an arbitrarily long stream.
            std::io::Read::read_to_end(
                &mut std::io::Read::take(&mut decoder, size as u64 + 1),
                &mut out,
            )
            .map_err(|e| {
                Ktx2Error::Corrupt(format!("its Zstd stream is truncated or corrupt ({e})"))
            })?;
            out
        }
        Some(other) => {
            return Err(Ktx2Error::Unsupported(format!(
                "KTX2 supercompression {other:?}; restir reads uncompressed and Zstd levels; \
                 {CONVERT}"
            )))
        }
    };
    if data.len() != size {
        return Err(Ktx2Error::Corrupt(format!(
            "level 0 holds {} bytes, but {width} x {height} RGBA8 texels are {size}",
            data.len()
        )));
    }
    let convert = match (file_srgb, srgb) {
        (true, false) => Some(srgb_to_linear_table()),
        (false, true) => Some(linear_to_srgb_table()),
        _ => None,
    };
    let texels = data
        .chunks_exact(4)
        .map(|t| {
            let mut t = [t[0], t[1], t[2], t[3]];
            if let Some(table) = &convert {
                for c in &mut t[..3] {
                    *c = table[*c as usize];
                }
            }
            t
        })
        .collect();
    Ok((width, height, texels))
}

/// The byte of a basic data format descriptor block whose texel block dimension is 0xff
/// (dimension 256), which the `ktx2` crate's parser (0.5) panics on. A DFD too short to
/// hold a block is left to the parser, which reports it.
fn bad_block_dimension(bytes: &[u8]) -> Option<usize> {
    let word = |at: usize| -> Option<u32> {
        Some(u32::from_le_bytes(
            bytes.get(at..at.checked_add(4)?)?.try_into().ok()?,
        ))
    };
    let (offset, length) = (word(48)? as usize, word(52)? as usize);
    let end = offset.checked_add(length)?.min(bytes.len());
    // The DFD's total size, then blocks: a two-word header (vendor and type, then version
    // and size), the basic block's data starting with its model, primaries, transfer and
    // flags bytes, then the four texel block dimensions.
    let mut at = offset.checked_add(4)?;
    while at.checked_add(16)? <= end {
        let kind = word(at)?;
        let size = (word(at + 4)? >> 16) as usize;
        if kind == 0 {
            let dims = at + 12..at + 16;
            if let Some(i) = dims.clone().find(|&i| bytes[i] == 0xff) {
                return Some(i);
            }
        }
        if size == 0 {
            return None;
        }
        at = at.checked_add(size)?;
    }
    None
}

fn to_u8(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// 8-bit sRGB-encoded value -> 8-bit linear value (IEC 61966-2-1).
fn srgb_to_linear_table() -> [u8; 256] {
    std::array::from_fn(|i| {
        let c = i as f32 / 255.0;
        to_u8(if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        })
    })
}

/// 8-bit linear value -> 8-bit sRGB-encoded value.
fn linear_to_srgb_table() -> [u8; 256] {
    std::array::from_fn(|i| {
        let c = i as f32 / 255.0;
        to_u8(if c <= 0.003_130_8 {
            c * 12.92
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        })
    })
}
