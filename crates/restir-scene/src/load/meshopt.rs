//! EXT_meshopt_compression: buffer views whose bytes are meshoptimizer-encoded in another
//! buffer. Each used view with the extension is decoded once, before any accessor is read,
//! by meshoptimizer's own decoders (the `meshopt` crate); the decoded bytes then stand for
//! the view's data (the view's own buffer is the extension's fallback, which is never read).
//!
//! Everything the decoders assume (strides, counts, byte ranges, filter and mode pairings) is
//! checked first, so a malformed file is a [`SceneError::Meshopt`] naming the view, never an
//! assertion or a panic.

use std::borrow::Cow;

use gltf::json;
use serde::Deserialize;

use crate::error::SceneError;

/// The extension's name, as in `extensionsUsed`.
pub const NAME: &str = "EXT_meshopt_compression";

/// Decoded views are capped at this many bytes each, so that a tiny file cannot claim a
/// `count * byteStride` of terabytes.
const MAX_DECODED_BYTES: usize = 1 << 30;

#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
enum Mode {
    Attributes,
    Triangles,
    Indices,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
enum Filter {
    #[default]
    None,
    Octahedral,
    Quaternion,
    Exponential,
}

/// The extension object of a buffer view (EXT_meshopt_compression's bufferView schema).
#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct ViewExtension {
    buffer: usize,
    #[serde(default)]
    byte_offset: usize,
    byte_length: usize,
    byte_stride: usize,
    count: usize,
    mode: Mode,
    #[serde(default)]
    filter: Filter,
}

/// The raw extension object of buffer view `view`, if it has one.
fn raw(view: &json::buffer::View) -> Option<&serde_json::Value> {
    view.extensions.as_ref()?.others.get(NAME)
}

/// The buffer that holds view `view`'s compressed bytes, if the view is compressed (and the
/// extension object names one): the buffer the loader must load instead of the view's own.
pub(super) fn source_buffer(view: &json::buffer::View) -> Option<usize> {
    raw(view).map(|ext| {
        ext.get("buffer")
            .and_then(|b| b.as_u64())
            .map_or(usize::MAX, |b| b as usize)
    })
}

/// Decodes every compressed view in `used_views` (the indices the scene reads): entry i is
/// the decoded bytes of view i (`byteLength` of them, zero past `count * byteStride`), or
/// `None` for a view that is not compressed or not used.
pub(super) fn decode_views(
    root: &json::Root,
    used_view: impl Fn(usize) -> bool,
    buffers: &[Cow<[u8]>],
) -> Result<Vec<Option<Vec<u8>>>, SceneError> {
    let mut out = Vec::with_capacity(root.buffer_views.len());
    for (index, view) in root.buffer_views.iter().enumerate() {
        let decoded = match raw(view) {
            Some(ext) if used_view(index) => Some(decode_view(view, ext, buffers).map_err(
                |reason| SceneError::Meshopt {
                    view: index,
                    reason,
                },
            )?),
            _ => None,
        };
        out.push(decoded);
    }
    Ok(out)
}

fn decode_view(
    view: &json::buffer::View,
    ext: &serde_json::Value,
    buffers: &[Cow<[u8]>],
) -> Result<Vec<u8>, String> {
    let ext: ViewExtension = serde_json::from_value(ext.clone())
        .map_err(|e| format!("its extension object is malformed ({e})"))?;
    let buffer = buffers.get(ext.buffer).ok_or_else(|| {
        format!(
            "its compressed data names buffer {}, which does not exist",
            ext.buffer
        )
    })?;
    let encoded = ext
        .byte_offset
        .checked_add(ext.byte_length)
        .and_then(|end| buffer.get(ext.byte_offset..end))
        .ok_or_else(|| {
            format!(
                "its compressed bytes {}..{} lie outside buffer {} ({} bytes)",
                ext.byte_offset,
                ext.byte_offset.saturating_add(ext.byte_length),
                ext.buffer,
                buffer.len()
            )
        })?;
    let (stride, count) = (ext.byte_stride, ext.count);
    if ext.filter != Filter::None && ext.mode != Mode::Attributes {
        return Err(format!(
            "filter {:?} is only valid with mode ATTRIBUTES, not {:?}",
            ext.filter, ext.mode
        ));
    }
    match ext.mode {
        Mode::Attributes => {
            if stride == 0 || stride > 256 || !stride.is_multiple_of(4) {
                return Err(format!(
                    "byteStride {stride} in mode ATTRIBUTES must be a multiple of 4 from 4 to \
                 256"
                ));
            }
            match (ext.filter, stride) {
                (Filter::Octahedral, 4 | 8) | (Filter::Quaternion, 8) => {}
                (Filter::Octahedral, _) => {
                    return Err(format!(
                        "filter OCTAHEDRAL needs byteStride 4 or 8, not {stride}"
                    ))
                }
                (Filter::Quaternion, _) => {
                    return Err(format!(
                        "filter QUATERNION needs byteStride 8, not {stride}"
                    ))
                }
                _ => {}
            }
        }
        Mode::Triangles | Mode::Indices => {
            if stride != 2 && stride != 4 {
                return Err(format!(
                    "byteStride {stride} in mode {:?} must be 2 or 4",
                    ext.mode
                ));
            }
            if ext.mode == Mode::Triangles && !count.is_multiple_of(3) {
                return Err(format!(
                    "count {count} in mode TRIANGLES is not a multiple of 3"
                ));
            }
        }
    }
    let size = stride
        .checked_mul(count)
        .filter(|&s| s <= MAX_DECODED_BYTES)
        .ok_or_else(|| {
            format!("{count} elements of {stride} bytes is more than restir decodes in one view")
        })?;
    let view_length = view.byte_length.0 as usize;
    if size > view_length {
        return Err(format!(
            "{count} elements of {stride} bytes do not fit in the view's byteLength \
             {view_length}"
        ));
    }
    if view_length > MAX_DECODED_BYTES {
        return Err(format!(
            "its byteLength {view_length} is more than restir decodes in one view"
        ));
    }
    let decoded = match ext.mode {
        Mode::Attributes => attributes(encoded, count, stride, ext.filter)?,
        Mode::Triangles | Mode::Indices => indices(encoded, count, stride, ext.mode)?,
    };
    let mut bytes = decoded;
    bytes.resize(view_length, 0);
    Ok(bytes)
}

fn codec_error(what: &str, e: meshopt::Error) -> String {
    format!(
        "the {what} decoder rejects its compressed bytes ({e}): the data is truncated or corrupt"
    )
}

/// Mode ATTRIBUTES: `count` vertices of `stride` bytes, then `filter` in place. The words
/// are u32 so that the filters' 16-bit and 32-bit views of them are aligned.
fn attributes(
    encoded: &[u8],
    count: usize,
    stride: usize,
    filter: Filter,
) -> Result<Vec<u8>, String> {
    let mut words = vec![0u32; count * stride / 4];
    if count > 0 {
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut words);
        // SAFETY: `bytes` holds exactly `count * stride` bytes, `stride` is a multiple of 4
        // in 4..=256 (checked by the caller, as the decoder requires) and `encoded` is a
        // valid slice; the decoder reads at most `encoded.len()` bytes of it.
        let code = unsafe {
            meshopt::ffi::meshopt_decodeVertexBuffer(
                bytes.as_mut_ptr().cast(),
                count,
                stride,
                encoded.as_ptr(),
                encoded.len(),
            )
        };
        if code != 0 {
            return Err(format!(
                "the vertex decoder rejects its compressed bytes (code {code}): the data is \
                 truncated or corrupt, or count/byteStride are wrong"
            ));
        }
    }
    match filter {
        Filter::None => {}
        // The caller checked the strides the filters need.
        Filter::Octahedral if stride == 4 => {
            meshopt::decode_filter_oct::<i8>(bytemuck::cast_slice_mut(&mut words))
        }
        Filter::Octahedral => {
            meshopt::decode_filter_oct::<i16>(bytemuck::cast_slice_mut(&mut words))
        }
        Filter::Quaternion => meshopt::decode_filter_quat(bytemuck::cast_slice_mut(&mut words)),
        // Each 32-bit word is decoded on its own, whatever the stride.
        Filter::Exponential => {
            meshopt::decode_filter_exp::<1>(bytemuck::cast_slice_mut(&mut words))
        }
    }
    Ok(bytemuck::cast_slice(&words).to_vec())
}

/// Modes TRIANGLES and INDICES: `count` indices of `stride` (2 or 4) bytes, little-endian.
fn indices(encoded: &[u8], count: usize, stride: usize, mode: Mode) -> Result<Vec<u8>, String> {
    let what = if mode == Mode::Triangles {
        "index buffer"
    } else {
        "index sequence"
    };
    let fail = |e| codec_error(what, e);
    Ok(match (stride, mode) {
        (2, Mode::Triangles) => {
            le16(meshopt::decode_index_buffer::<u16>(encoded, count).map_err(fail)?)
        }
        (2, _) => le16(meshopt::decode_index_sequence::<u16>(encoded, count).map_err(fail)?),
        (_, Mode::Triangles) => {
            le32(meshopt::decode_index_buffer::<u32>(encoded, count).map_err(fail)?)
        }
        _ => le32(meshopt::decode_index_sequence::<u32>(encoded, count).map_err(fail)?),
    })
}

fn le16(v: Vec<u16>) -> Vec<u8> {
    v.iter().flat_map(|i| i.to_le_bytes()).collect()
}

fn le32(v: Vec<u32>) -> Vec<u8> {
    v.iter().flat_map(|i| i.to_le_bytes()).collect()
}
