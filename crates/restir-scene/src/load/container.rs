//! The container around the glTF JSON: the GLB chunks, the buffers and the URIs they come
//! from, and which extensions a file may use.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use gltf::json;

use super::labels::display_uri;
use super::usage::Usage;
use super::{Loader, SUPPORTED_EXTENSIONS};
use crate::error::SceneError;

/// Splits a GLB container into its JSON chunk and optional BIN chunk (glTF 2.0 spec,
/// "Binary glTF Layout"). Unknown chunk types after the JSON chunk are skipped, as the spec
/// requires.
pub(super) fn parse_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), SceneError> {
    let word = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(SceneError::Glb(format!(
            "the 12-byte header is cut off ({} bytes in the file)",
            bytes.len()
        )));
    };
    if version != 2 {
        return Err(SceneError::Glb(format!(
            "GLB version {version}; only version 2 (glTF 2.0) is supported"
        )));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(SceneError::Glb(format!(
            "the header says the file has {length} bytes but it has {}",
            bytes.len()
        )));
    }
    if length < 20 {
        return Err(SceneError::Glb(format!(
            "the header says the file has {length} bytes, too few for a JSON chunk"
        )));
    }
    let mut json = None;
    let mut bin = None;
    let mut at = 12usize;
    while at < length {
        let (Some(chunk_length), Some(kind)) = (word(at), bytes.get(at + 4..at + 8)) else {
            return Err(SceneError::Glb(format!(
                "the chunk header at byte {at} is cut off"
            )));
        };
        let start = at + 8;
        let end = start
            .checked_add(chunk_length as usize)
            .filter(|&end| end <= length)
            .ok_or_else(|| {
                SceneError::Glb(format!(
                    "the chunk at byte {at} says it has {chunk_length} bytes but only {} \
                     remain",
                    length.saturating_sub(start)
                ))
            })?;
        let data = &bytes[start..end];
        match (kind, json.is_none()) {
            (b"JSON", true) => json = Some(data),
            (_, true) => {
                return Err(SceneError::Glb(format!(
                    "the first chunk is {:?}, not JSON",
                    String::from_utf8_lossy(kind)
                )))
            }
            (b"BIN\0", false) if bin.is_none() => bin = Some(data),
            _ => {}
        }
        at = end;
    }
    match json {
        Some(json) => Ok((json, bin)),
        None => Err(SceneError::Glb("there is no JSON chunk".into())),
    }
}

/// One warning per unsupported extension in `extensionsUsed`, naming it; an unsupported
/// extension in `extensionsRequired` is an error naming it (the file says it cannot be drawn
/// correctly without it).
pub(super) fn check_extensions(root: &json::Root) -> Result<Vec<String>, SceneError> {
    let unsupported = |name: &&String| !SUPPORTED_EXTENSIONS.contains(&name.as_str());
    let required: Vec<&String> = root
        .extensions_required
        .iter()
        .filter(unsupported)
        .collect();
    if required
        .iter()
        .any(|n| n.as_str() == "KHR_draco_mesh_compression")
    {
        return Err(SceneError::Draco {
            supported: SUPPORTED_EXTENSIONS.join(", "),
        });
    }
    if !required.is_empty() {
        let names: Vec<&str> = required.iter().map(|n| n.as_str()).collect();
        return Err(SceneError::UnsupportedExtensions {
            names: names.join(", "),
            supported: SUPPORTED_EXTENSIONS.join(", "),
        });
    }
    let mut warnings = Vec::new();
    for name in root.extensions_used.iter().filter(unsupported) {
        warnings.push(format!(
            "extension {name} is not supported: its data is ignored"
        ));
    }
    Ok(warnings)
}

/// The bytes of every buffer the scene uses (see [`Usage`]); unused buffers are left empty,
/// not read.
pub(super) fn load_buffers<'a>(
    doc: &gltf::Document,
    usage: &Usage,
    base: Option<&Path>,
    blob: Option<&'a [u8]>,
) -> Result<Vec<Cow<'a, [u8]>>, SceneError> {
    let mut buffers = Vec::new();
    for buffer in doc.buffers() {
        let index = buffer.index();
        if !usage.buffer(index) {
            buffers.push(Cow::Borrowed(&[][..]));
            continue;
        }
        let (data, source_name): (Cow<[u8]>, String) = match buffer.source() {
            gltf::buffer::Source::Bin => (
                Cow::Borrowed(blob.ok_or(SceneError::MissingBinChunk { index })?),
                "the GLB binary chunk".to_string(),
            ),
            gltf::buffer::Source::Uri(uri) => {
                let data = read_uri(uri, base).map_err(|reason| SceneError::Buffer {
                    index,
                    uri: display_uri(uri),
                    reason,
                })?;
                (Cow::Owned(data), format!("uri \"{}\"", display_uri(uri)))
            }
        };
        if data.len() < buffer.length() {
            return Err(SceneError::BufferTooShort {
                index,
                source_name,
                expected: buffer.length(),
                actual: data.len(),
            });
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Reads a buffer or image URI: `data:` (base64 or percent-encoded), `file:` or a path
/// relative to `base`. The error is the reason only; the caller names the URI.
pub(super) fn read_uri(uri: &str, base: Option<&Path>) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, data) = rest
            .split_once(',')
            .ok_or("the data: URI has no ',' before its data")?;
        return if header.ends_with(";base64") {
            base64::engine::general_purpose::STANDARD
                .decode(data.trim_end())
                .or_else(|_| base64::engine::general_purpose::STANDARD_NO_PAD.decode(data))
                .map_err(|e| format!("its base64 data is corrupt ({e})"))
        } else {
            Ok(percent_decode(data))
        };
    }
    let path = if let Some(rest) = uri.strip_prefix("file://") {
        PathBuf::from(decode_path(rest)?)
    } else if let Some(rest) = uri.strip_prefix("file:") {
        PathBuf::from(decode_path(rest)?)
    } else if uri.contains("://") {
        return Err("only data: URIs and file paths are supported".into());
    } else {
        let base = base.ok_or(
            "it refers to an external file, but the glTF was loaded from memory without a \
             base directory",
        )?;
        base.join(decode_path(uri)?)
    };
    std::fs::read(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => format!("file {} not found", path.display()),
        _ => format!("cannot read {}: {e}", path.display()),
    })
}

fn decode_path(uri: &str) -> Result<String, String> {
    String::from_utf8(percent_decode(uri))
        .map_err(|_| "the URI is not valid UTF-8 after percent-decoding".to_string())
}

/// RFC 3986 percent-decoding; a '%' not followed by two hex digits is kept as is.
fn percent_decode(text: &str) -> Vec<u8> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(hi), Some(lo)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((hi * 16 + lo) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    out
}

impl Loader<'_> {
    /// The bytes of buffer view `index`, range-checked against its buffer.
    pub(super) fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8], String> {
        if let Some(Some(decoded)) = self.decoded_views.get(view.index()) {
            return Ok(decoded);
        }
        let buffer = self
            .buffers
            .get(view.buffer().index())
            .ok_or_else(|| format!("buffer view {} names a missing buffer", view.index()))?;
        let start = view.offset();
        start
            .checked_add(view.length())
            .and_then(|end| buffer.get(start..end))
            .ok_or_else(|| {
                format!(
                    "buffer view {} (bytes {start}..{}) lies outside buffer {} ({} bytes)",
                    view.index(),
                    start.saturating_add(view.length()),
                    view.buffer().index(),
                    buffer.len()
                )
            })
    }
}
