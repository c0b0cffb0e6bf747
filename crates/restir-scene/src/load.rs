//! glTF 2.0 (.gltf with data: URIs or external files, and .glb) -> [`Scene`].
//!
//! What is read, following DESIGN.md "Scene conventions":
//! - every TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN primitive of every mesh instance in the
//!   default scene (else the first scene), with the node's world transform baked in (normals
//!   by the inverse transpose). A node with a negative determinant swaps two vertices of each
//!   triangle, so the front face is counter-clockwise in the output whatever the node did.
//! - NORMAL (the geometric normal where absent, zero or non-finite), TEXCOORD_0 (zero where
//!   absent), metallic-roughness materials with KHR_materials_emissive_strength and
//!   KHR_materials_specular, base-colour and emissive textures decoded to RGBA8,
//!   KHR_lights_punctual lights, the first perspective camera.
//!
//! The gltf crate parses and validates the JSON; this module loads the buffers and reads the
//! accessors itself. Why not `gltf::import` and `gltf::mesh::Reader`: on a malformed file they
//! can panic (an index-out-of-range in the POSITION validation hook, a `usize` underflow in
//! the GLB header, debug assertions on accessor component types, an `unwrap` on a
//! percent-encoded URI, on an image without a source) and their I/O errors do not name the
//! file. Here every byte range, index and count is checked before use and becomes a
//! [`SceneError`] that names the mesh, primitive, buffer or image.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::json;
use gltf::json::validation::Checked;
use gltf::mesh::Mode;

use crate::error::SceneError;
use crate::scene::{Camera, Material, PunctualKind, PunctualLight, Scene, Texture, Triangle};

/// The glTF extensions restir reads. Any other one in `extensionsUsed` or
/// `extensionsRequired` produces a warning (and the file still loads).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
];

/// An accessor without a bufferView is all zeros (possibly patched by sparse values); this
/// caps how many components such an accessor may claim, so a tiny file cannot make the loader
/// allocate gigabytes.
const MAX_IMPLICIT_COMPONENTS: usize = 1 << 28;

/// Loads a .gltf or .glb file (decided by content: a GLB starts with the bytes `glTF`).
/// External buffers and images are resolved relative to the file's folder.
pub fn load_path(path: &Path) -> Result<Scene, SceneError> {
    let bytes = std::fs::read(path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            SceneError::NotFound {
                path: path.to_owned(),
            }
        } else {
            SceneError::Read {
                path: path.to_owned(),
                source,
            }
        }
    })?;
    let base = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
        _ => PathBuf::from("."),
    };
    load_slice(&bytes, Some(&base))
}

/// Loads a glTF from memory (.gltf JSON or .glb bytes). `base_dir` resolves external
/// buffer/image files; with `None` only data: URIs and the GLB binary chunk are available
/// (the Cornell box embedded in the binary is loaded this way).
pub fn load_slice(bytes: &[u8], base_dir: Option<&Path>) -> Result<Scene, SceneError> {
    if bytes.is_empty() {
        return Err(SceneError::Empty);
    }
    // A UTF-8 byte-order mark (some exporters write one) is not JSON.
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let (json_bytes, blob) = if bytes.starts_with(b"glTF") {
        parse_glb(bytes)?
    } else {
        (bytes, None)
    };
    let mut root: json::Root =
        json::deserialize::from_slice(json_bytes).map_err(|e| SceneError::Json(e.to_string()))?;
    let mut warnings = extension_warnings(&root);
    // Unsupported required extensions are a validation error in the gltf crate; restir loads
    // the file anyway (the warnings above say what may be wrong), so they are dropped before
    // validating.
    root.extensions_required.clear();
    precheck(&root)?;
    let document = gltf::Document::from_json(root).map_err(validation_message)?;
    let buffers = load_buffers(&document, base_dir, blob)?;
    let mut loader = Loader {
        doc: &document,
        buffers: &buffers,
        base: base_dir,
        triangles: Vec::new(),
        materials: Vec::new(),
        textures: Vec::new(),
        image_textures: HashMap::new(),
        punctual_lights: Vec::new(),
        warnings: Vec::new(),
        default_material: None,
        degenerate: 0,
        skipped_primitives: 0,
        mesh_instances: 0,
    };
    loader.load_materials()?;
    let camera = loader.walk_scene()?;
    warnings.append(&mut loader.warnings);
    if loader.degenerate > 0 {
        warnings.push(format!(
            "{} degenerate (zero-area or non-finite) triangles were dropped",
            loader.degenerate
        ));
    }
    if loader.triangles.is_empty() {
        return Err(SceneError::NoTriangles {
            detail: format!(
                "{} mesh instances, {} non-triangle primitives skipped, {} degenerate \
                 triangles dropped",
                loader.mesh_instances, loader.skipped_primitives, loader.degenerate
            ),
        });
    }
    let mut scene = Scene {
        triangles: loader.triangles,
        materials: loader.materials,
        textures: loader.textures,
        punctual_lights: loader.punctual_lights,
        camera: Camera::looking_at(crate::scene::Bounds::EMPTY),
        camera_is_default: true,
        warnings,
    };
    match camera {
        Some(camera) => {
            scene.camera = camera;
            scene.camera_is_default = false;
        }
        None => scene.camera = Camera::looking_at(scene.bounds()),
    }
    Ok(scene)
}

/// Splits a GLB container into its JSON chunk and optional BIN chunk (glTF 2.0 spec,
/// "Binary glTF Layout"). Unknown chunk types after the JSON chunk are skipped, as the spec
/// requires.
fn parse_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), SceneError> {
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

/// One warning per unsupported extension, naming it.
fn extension_warnings(root: &json::Root) -> Vec<String> {
    let mut warnings = Vec::new();
    for name in &root.extensions_required {
        if !SUPPORTED_EXTENSIONS.contains(&name.as_str()) {
            warnings.push(format!(
                "extension {name} is required by the file but restir does not support it: \
                 loading anyway, the image may be wrong"
            ));
        }
    }
    for name in &root.extensions_used {
        if !SUPPORTED_EXTENSIONS.contains(&name.as_str())
            && !root.extensions_required.contains(name)
        {
            warnings.push(format!(
                "extension {name} is not supported: its data is ignored"
            ));
        }
    }
    warnings
}

/// Checks what the gltf crate's validation indexes without checking (its primitive hook reads
/// `root.accessors[POSITION]` directly), so a bad index is an error, not a panic.
fn precheck(root: &json::Root) -> Result<(), SceneError> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &primitive.attributes {
                if index.value() >= root.accessors.len() {
                    let attribute = match semantic {
                        Checked::Valid(s) => s.to_string(),
                        Checked::Invalid => "an attribute".to_string(),
                    };
                    return Err(SceneError::Accessor {
                        mesh: mesh_label(m, mesh.name.as_deref()),
                        primitive: p,
                        attribute,
                        reason: format!(
                            "accessor index {} is out of range (the file has {} accessors)",
                            index.value(),
                            root.accessors.len()
                        ),
                    });
                }
            }
        }
    }
    Ok(())
}

fn validation_message(error: gltf::Error) -> SceneError {
    match error {
        gltf::Error::Validation(errors) => {
            const SHOWN: usize = 8;
            let mut text: Vec<String> = errors
                .iter()
                .take(SHOWN)
                .map(|(path, error)| format!("{path}: {error}"))
                .collect();
            if errors.len() > SHOWN {
                text.push(format!("and {} more", errors.len() - SHOWN));
            }
            SceneError::Invalid(text.join("; "))
        }
        other => SceneError::Invalid(other.to_string()),
    }
}

fn mesh_label(index: usize, name: Option<&str>) -> String {
    match name {
        Some(name) => format!("mesh {index} \"{name}\""),
        None => format!("mesh {index}"),
    }
}

/// A data: URI is shown by its first characters only.
fn display_uri(uri: &str) -> String {
    const SHOWN: usize = 48;
    if uri.len() > SHOWN && uri.starts_with("data:") {
        let cut = (0..=SHOWN)
            .rev()
            .find(|&i| uri.is_char_boundary(i))
            .unwrap_or(0);
        format!("{}...", &uri[..cut])
    } else {
        uri.to_string()
    }
}

fn load_buffers<'a>(
    doc: &gltf::Document,
    base: Option<&Path>,
    blob: Option<&'a [u8]>,
) -> Result<Vec<Cow<'a, [u8]>>, SceneError> {
    let mut buffers = Vec::new();
    for buffer in doc.buffers() {
        let index = buffer.index();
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
fn read_uri(uri: &str, base: Option<&Path>) -> Result<Vec<u8>, String> {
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

/// Reads one component of `data_type` from exactly its bytes as f32, applying the glTF
/// normalisation rules for normalized integer accessors.
fn component_f32(b: &[u8], data_type: DataType, normalized: bool) -> f32 {
    match data_type {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::U8 if normalized => b[0] as f32 / 255.0,
        DataType::U8 => b[0] as f32,
        DataType::I8 if normalized => (b[0] as i8 as f32 / 127.0).max(-1.0),
        DataType::I8 => b[0] as i8 as f32,
        DataType::U16 if normalized => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f32,
        DataType::I16 if normalized => {
            (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0)
        }
        DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f32,
        DataType::U32 if normalized => {
            u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32 / u32::MAX as f32
        }
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

fn component_u32(b: &[u8], data_type: DataType) -> u32 {
    match data_type {
        DataType::U8 | DataType::I8 => b[0] as u32,
        DataType::U16 | DataType::I16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        DataType::U32 | DataType::F32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

fn dimensions_name(d: Dimensions) -> &'static str {
    match d {
        Dimensions::Scalar => "SCALAR",
        Dimensions::Vec2 => "VEC2",
        Dimensions::Vec3 => "VEC3",
        Dimensions::Vec4 => "VEC4",
        Dimensions::Mat2 => "MAT2",
        Dimensions::Mat3 => "MAT3",
        Dimensions::Mat4 => "MAT4",
    }
}

/// The triangles (as vertex-index triples) of a primitive's index list in `mode`, following
/// the glTF 2.0 spec's "Topology types". None for modes that have no triangles.
fn assemble(mode: Mode, indices: &[u32]) -> Option<Vec<[u32; 3]>> {
    let n = indices.len();
    let v = |i: usize| indices[i];
    match mode {
        Mode::Triangles => Some(
            indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        ),
        // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
        Mode::TriangleStrip => Some(
            (0..n.saturating_sub(2))
                .map(|i| [v(i), v(i + 1 + i % 2), v(i + 2 - i % 2)])
                .collect(),
        ),
        // p_i = {v_{i+1}, v_{i+2}, v_0}
        Mode::TriangleFan => Some(
            (0..n.saturating_sub(2))
                .map(|i| [v(i + 1), v(i + 2), v(0)])
                .collect(),
        ),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => None,
    }
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// The rigid part of a camera node's world transform: -Z (forward) is kept, +Y is made
/// orthogonal to it, X = Y x Z. Scale and shear are removed; a mirroring transform loses its
/// mirror (the camera stays right-handed). None when the axes are degenerate or non-finite.
fn rigid(world: Mat4) -> Option<Mat4> {
    let z = world.z_axis.truncate().normalize_or_zero();
    let y0 = world.y_axis.truncate();
    let y = (y0 - z * y0.dot(z)).normalize_or_zero();
    let t = world.w_axis.truncate();
    if z == Vec3::ZERO || y == Vec3::ZERO || !t.is_finite() {
        return None;
    }
    let x = y.cross(z);
    Some(Mat4::from_cols(
        x.extend(0.0),
        y.extend(0.0),
        z.extend(0.0),
        t.extend(1.0),
    ))
}

/// Replaces negative and non-finite components by 0; true when something was replaced.
fn sanitize(values: &mut [f32]) -> bool {
    let mut changed = false;
    for v in values {
        if !(v.is_finite() && *v >= 0.0) {
            *v = 0.0;
            changed = true;
        }
    }
    changed
}

struct Loader<'a> {
    doc: &'a gltf::Document,
    buffers: &'a [Cow<'a, [u8]>],
    base: Option<&'a Path>,
    triangles: Vec<Triangle>,
    materials: Vec<Material>,
    textures: Vec<Texture>,
    /// glTF image index -> index into `textures` (an image used twice is decoded once).
    image_textures: HashMap<usize, u32>,
    punctual_lights: Vec<PunctualLight>,
    warnings: Vec<String>,
    /// Index of the appended `Material::default()`, once a primitive without material needs it.
    default_material: Option<u32>,
    degenerate: usize,
    skipped_primitives: usize,
    mesh_instances: usize,
}

impl Loader<'_> {
    /// The bytes of buffer view `index`, range-checked against its buffer.
    fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8], String> {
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

    /// Reads every component of `accessor` through `convert` (which gets exactly one
    /// component's bytes), row-major: element i's components at `[i * n .. (i + 1) * n]`.
    /// Strides, byte ranges and sparse indices are checked; the error is the reason only.
    fn read_accessor<T: Copy + Default>(
        &self,
        accessor: &gltf::Accessor,
        convert: impl Fn(&[u8]) -> T,
    ) -> Result<Vec<T>, String> {
        let comps = accessor.dimensions().multiplicity();
        let comp_size = accessor.data_type().size();
        let elem = comps * comp_size;
        let count = accessor.count();
        let total = count
            .checked_mul(comps)
            .ok_or_else(|| format!("accessor {}: count {count} is too large", accessor.index()))?;
        let here = |what: String| format!("accessor {}: {what}", accessor.index());
        let mut out = match accessor.view() {
            Some(view) => {
                let bytes = self.view_bytes(&view).map_err(here)?;
                let stride = view.stride().unwrap_or(elem);
                if stride < elem {
                    return Err(here(format!(
                        "byteStride {stride} is smaller than one element ({elem} bytes)"
                    )));
                }
                let offset = accessor.offset();
                if count > 0 {
                    let need = stride
                        .checked_mul(count - 1)
                        .and_then(|n| n.checked_add(elem))
                        .and_then(|n| n.checked_add(offset));
                    if need.is_none_or(|need| need > bytes.len()) {
                        return Err(here(format!(
                            "{count} elements of {elem} bytes from byte {offset} with stride \
                             {stride} do not fit in buffer view {} ({} bytes)",
                            view.index(),
                            bytes.len()
                        )));
                    }
                }
                let mut out = Vec::with_capacity(total);
                for i in 0..count {
                    let at = offset + i * stride;
                    for c in 0..comps {
                        let start = at + c * comp_size;
                        let b = bytes
                            .get(start..start + comp_size)
                            .ok_or_else(|| here("element outside its buffer view".into()))?;
                        out.push(convert(b));
                    }
                }
                out
            }
            None => {
                if total > MAX_IMPLICIT_COMPONENTS {
                    return Err(here(format!(
                        "claims {count} elements with no bufferView to hold them"
                    )));
                }
                vec![T::default(); total]
            }
        };
        if let Some(sparse) = accessor.sparse() {
            let n = sparse.count();
            let indices = sparse.indices();
            let index_type = match indices.index_type() {
                gltf::accessor::sparse::IndexType::U8 => DataType::U8,
                gltf::accessor::sparse::IndexType::U16 => DataType::U16,
                gltf::accessor::sparse::IndexType::U32 => DataType::U32,
            };
            let index_size = index_type.size();
            let index_bytes = self.view_bytes(&indices.view()).map_err(here)?;
            let values = sparse.values();
            let value_bytes = self.view_bytes(&values.view()).map_err(here)?;
            let fits = |bytes: &[u8], offset: usize, size: usize| {
                n.checked_mul(size)
                    .and_then(|len| len.checked_add(offset))
                    .is_some_and(|end| end <= bytes.len())
            };
            if !fits(index_bytes, indices.offset(), index_size)
                || !fits(value_bytes, values.offset(), elem)
            {
                return Err(here(format!(
                    "its {n} sparse indices or values do not fit in their buffer views"
                )));
            }
            for k in 0..n {
                let at = indices.offset() + k * index_size;
                let target = component_u32(&index_bytes[at..at + index_size], index_type) as usize;
                if target >= count {
                    return Err(here(format!(
                        "sparse index {target} is outside its {count} elements"
                    )));
                }
                for c in 0..comps {
                    let at = values.offset() + k * elem + c * comp_size;
                    out[target * comps + c] = convert(&value_bytes[at..at + comp_size]);
                }
            }
        }
        Ok(out)
    }

    /// Reads a float attribute with `dims` components (integer types are converted, with the
    /// normalized flag honoured, which also covers KHR_mesh_quantization-style data).
    fn read_floats(&self, accessor: &gltf::Accessor, dims: Dimensions) -> Result<Vec<f32>, String> {
        if accessor.dimensions() != dims {
            return Err(format!(
                "accessor {} is {} but {} is required",
                accessor.index(),
                dimensions_name(accessor.dimensions()),
                dimensions_name(dims)
            ));
        }
        let (data_type, normalized) = (accessor.data_type(), accessor.normalized());
        self.read_accessor(accessor, |b| component_f32(b, data_type, normalized))
    }

    fn read_indices(&self, accessor: &gltf::Accessor) -> Result<Vec<u32>, String> {
        let data_type = accessor.data_type();
        if accessor.dimensions() != Dimensions::Scalar
            || !matches!(data_type, DataType::U8 | DataType::U16 | DataType::U32)
        {
            return Err(format!(
                "accessor {} is {} {:?}; indices must be SCALAR unsigned bytes, shorts or ints",
                accessor.index(),
                dimensions_name(accessor.dimensions()),
                data_type
            ));
        }
        self.read_accessor(accessor, |b| component_u32(b, data_type))
    }

    /// Decodes glTF image `index` (once) and returns its index in `Scene::textures`.
    fn texture_for_image(&mut self, index: usize) -> Result<u32, SceneError> {
        if let Some(&texture) = self.image_textures.get(&index) {
            return Ok(texture);
        }
        let image = self.doc.as_json().images.get(index);
        let name = image
            .and_then(|i| i.name.as_deref())
            .map(|n| format!(" \"{n}\""))
            .unwrap_or_default();
        let fail = |reason: String| SceneError::Image {
            index,
            name: name.clone(),
            reason,
        };
        let image = image.ok_or_else(|| fail("no such image".into()))?;
        let bytes: Cow<[u8]> = match (&image.buffer_view, &image.uri) {
            (Some(view), _) => {
                let view = self
                    .doc
                    .views()
                    .nth(view.value())
                    .ok_or_else(|| fail("its bufferView does not exist".into()))?;
                Cow::Borrowed(self.view_bytes(&view).map_err(fail)?)
            }
            (None, Some(uri)) => Cow::Owned(
                read_uri(uri, self.base)
                    .map_err(|reason| fail(format!("uri \"{}\": {reason}", display_uri(uri))))?,
            ),
            (None, None) => return Err(fail("it has neither a uri nor a bufferView".into())),
        };
        let mime = image.mime_type.as_ref().map(|m| m.0.as_str()).or_else(|| {
            image
                .uri
                .as_deref()
                .and_then(|u| u.strip_prefix("data:"))
                .and_then(|u| u.split([';', ',']).next())
        });
        let format = match mime {
            Some("image/png") => image::ImageFormat::Png,
            Some("image/jpeg") => image::ImageFormat::Jpeg,
            _ => image::guess_format(&bytes).map_err(|e| fail(e.to_string()))?,
        };
        let decoded = image::load_from_memory_with_format(&bytes, format)
            .map_err(|e| fail(e.to_string()))?
            .to_rgba8();
        let (width, height) = decoded.dimensions();
        let texels = decoded.pixels().map(|p| p.0).collect();
        let texture = self.textures.len() as u32;
        self.textures.push(Texture {
            width,
            height,
            texels,
        });
        self.image_textures.insert(index, texture);
        Ok(texture)
    }

    /// A material's texture reference: decodes the image and warns when it uses a texture
    /// coordinate set other than TEXCOORD_0, which is the only one restir reads.
    fn texture_ref(
        &mut self,
        info: Option<gltf::texture::Info>,
        material: &str,
        slot: &str,
    ) -> Result<Option<u32>, SceneError> {
        let Some(info) = info else { return Ok(None) };
        if info.tex_coord() != 0 {
            self.warnings.push(format!(
                "{material}: {slot} uses TEXCOORD_{}, but restir reads TEXCOORD_0 only",
                info.tex_coord()
            ));
        }
        self.texture_for_image(info.texture().source().index())
            .map(Some)
    }

    fn load_materials(&mut self) -> Result<(), SceneError> {
        let mut ignored: BTreeMap<&str, usize> = BTreeMap::new();
        for m in self.doc.materials() {
            let index = m.index().unwrap_or(self.materials.len());
            let label = match m.name() {
                Some(name) => format!("material {index} \"{name}\""),
                None => format!("material {index}"),
            };
            let pbr = m.pbr_metallic_roughness();
            let mut base = pbr.base_color_factor();
            let mut emission = m.emissive_factor();
            let mut scalars = [
                pbr.metallic_factor(),
                pbr.roughness_factor(),
                m.emissive_strength().unwrap_or(1.0),
                m.specular().map_or(1.0, |s| s.specular_factor()),
            ];
            if sanitize(&mut base) | sanitize(&mut emission) | sanitize(&mut scalars) {
                self.warnings.push(format!(
                    "{label}: negative or non-finite factors were replaced by 0"
                ));
            }
            let [metallic, roughness, strength, specular] = scalars;
            let base_color_texture =
                self.texture_ref(pbr.base_color_texture(), &label, "baseColorTexture")?;
            let emissive_texture =
                self.texture_ref(m.emissive_texture(), &label, "emissiveTexture")?;
            for (present, what) in [
                (m.normal_texture().is_some(), "normal textures"),
                (m.occlusion_texture().is_some(), "occlusion textures"),
                (
                    pbr.metallic_roughness_texture().is_some(),
                    "metallic-roughness textures",
                ),
                (
                    m.alpha_mode() != gltf::material::AlphaMode::Opaque,
                    "alpha modes MASK/BLEND (rendered opaque)",
                ),
            ] {
                if present {
                    *ignored.entry(what).or_default() += 1;
                }
            }
            self.materials.push(Material {
                name: m.name().map(str::to_owned),
                base_color: Vec4::from(base),
                base_color_texture,
                metallic: metallic.min(1.0),
                roughness: roughness.min(1.0),
                emission: Vec3::from(emission) * strength,
                emissive_texture,
                specular_factor: specular,
                double_sided: m.double_sided(),
            });
        }
        for (what, count) in ignored {
            self.warnings.push(format!(
                "{count} materials use {what}, which restir ignores"
            ));
        }
        Ok(())
    }

    fn default_material(&mut self) -> u32 {
        *self.default_material.get_or_insert_with(|| {
            self.materials.push(Material::default());
            self.materials.len() as u32 - 1
        })
    }

    /// Walks the scene depth-first (children in order, the order "first camera" refers to),
    /// emitting triangles and lights; returns the first perspective camera.
    fn walk_scene(&mut self) -> Result<Option<Camera>, SceneError> {
        let doc = self.doc;
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(scene) => scene.nodes().collect(),
            None => {
                let mut is_child = vec![false; doc.nodes().len()];
                for node in doc.nodes() {
                    for child in node.children() {
                        is_child[child.index()] = true;
                    }
                }
                self.warnings
                    .push("the file has no scene: rendering every root node".to_string());
                doc.nodes().filter(|n| !is_child[n.index()]).collect()
            }
        };
        let mut visited = vec![false; doc.nodes().len()];
        let mut stack: Vec<(gltf::Node, Mat4)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, Mat4::IDENTITY))
            .collect();
        let mut camera = None;
        let mut skinned = 0usize;
        let mut morphed = 0usize;
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                return Err(SceneError::NodeGraph { node: node.index() });
            }
            let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            if camera.is_none() {
                camera = self.camera(&node, world);
            }
            if let Some(light) = node.light() {
                self.light(&node, &light, world);
            }
            if let Some(mesh) = node.mesh() {
                skinned += node.skin().is_some() as usize;
                morphed += mesh.primitives().any(|p| p.morph_targets().len() > 0) as usize;
                self.mesh_instance(&mesh, world)?;
            }
            let children: Vec<gltf::Node> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world)));
        }
        if skinned > 0 {
            self.warnings.push(format!(
                "{skinned} skinned mesh instances are rendered unskinned (bind pose)"
            ));
        }
        if morphed > 0 {
            self.warnings.push(format!(
                "{morphed} mesh instances have morph targets, which are ignored"
            ));
        }
        Ok(camera)
    }

    fn camera(&mut self, node: &gltf::Node, world: Mat4) -> Option<Camera> {
        let index = node.camera()?.index();
        let json = self.doc.as_json().cameras.get(index)?;
        let skip = |why: &str| {
            format!(
                "camera {index} on node {}: {why}; it is skipped",
                node.index()
            )
        };
        let yfov = match (&json.type_, &json.perspective) {
            (Checked::Valid(json::camera::Type::Perspective), Some(p)) => p.yfov,
            (Checked::Valid(json::camera::Type::Orthographic), _) => {
                self.warnings.push(skip(
                    "orthographic cameras are not supported (pinhole only)",
                ));
                return None;
            }
            _ => {
                self.warnings
                    .push(skip("its perspective parameters are missing"));
                return None;
            }
        };
        if !(yfov.is_finite() && yfov > 0.0 && yfov < std::f32::consts::PI) {
            self.warnings
                .push(skip(&format!("yfov {yfov} is not in (0, pi)")));
            return None;
        }
        let Some(world_from_camera) = rigid(world) else {
            self.warnings
                .push(skip("its node transform is degenerate or non-finite"));
            return None;
        };
        Some(Camera {
            world_from_camera,
            yfov,
        })
    }

    fn light(&mut self, node: &gltf::Node, light: &gltf::khr_lights_punctual::Light, world: Mat4) {
        let label = format!("light {} on node {}", light.index(), node.index());
        let mut color = light.color();
        let mut intensity = [light.intensity()];
        if sanitize(&mut color) | sanitize(&mut intensity) {
            self.warnings.push(format!(
                "{label}: negative or non-finite color/intensity replaced by 0"
            ));
        }
        let position = world.transform_point3(Vec3::ZERO);
        let mut direction = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        if !position.is_finite() || direction == Vec3::ZERO {
            self.warnings.push(format!(
                "{label}: its node transform is degenerate or non-finite; the light is skipped"
            ));
            return;
        }
        let kind = match light.kind() {
            gltf::khr_lights_punctual::Kind::Point => {
                direction = Vec3::NEG_Z;
                PunctualKind::Point
            }
            gltf::khr_lights_punctual::Kind::Directional => PunctualKind::Directional,
            gltf::khr_lights_punctual::Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                // KHR_lights_punctual: 0 <= inner < outer <= pi/2.
                let outer = outer_cone_angle.clamp(0.0, std::f32::consts::FRAC_PI_2);
                let inner = inner_cone_angle.clamp(0.0, outer);
                if outer != outer_cone_angle || inner != inner_cone_angle || inner >= outer {
                    self.warnings.push(format!(
                        "{label}: cone angles inner {inner_cone_angle}, outer \
                         {outer_cone_angle} are outside 0 <= inner < outer <= pi/2; clamped"
                    ));
                }
                PunctualKind::Spot {
                    cos_inner: inner.cos(),
                    cos_outer: outer.cos(),
                }
            }
        };
        self.punctual_lights.push(PunctualLight {
            kind,
            position,
            direction,
            intensity: Vec3::from(color) * intensity[0],
        });
    }

    fn mesh_instance(&mut self, mesh: &gltf::Mesh, world: Mat4) -> Result<(), SceneError> {
        self.mesh_instances += 1;
        let label = mesh_label(mesh.index(), mesh.name());
        let det = world.determinant();
        // Mirrored node: swap two vertices so that the front face stays counter-clockwise.
        let flip = det < 0.0;
        let linear = Mat3::from_mat4(world);
        let normal_matrix = if det.is_finite() && det != 0.0 {
            linear.inverse().transpose()
        } else {
            Mat3::ZERO // every triangle is degenerate then; normals fall back anyway
        };
        for primitive in mesh.primitives() {
            let p = primitive.index();
            let err = |attribute: &str, reason: String| SceneError::Accessor {
                mesh: label.clone(),
                primitive: p,
                attribute: attribute.to_string(),
                reason,
            };
            let mode = primitive.mode();
            if matches!(
                mode,
                Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
            ) {
                self.skipped_primitives += 1;
                self.warnings.push(format!(
                    "{label}, primitive {p}: mode {} has no triangles; skipped",
                    mode_name(mode)
                ));
                continue;
            }
            let positions_accessor = primitive
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| err("POSITION", "the attribute is missing".into()))?;
            let positions = self
                .read_floats(&positions_accessor, Dimensions::Vec3)
                .map_err(|r| err("POSITION", r))?;
            let vertex_count = positions.len() / 3;
            let optional = |semantic: gltf::Semantic, name: &str, dims| {
                primitive
                    .get(&semantic)
                    .map(|accessor| {
                        let values = self
                            .read_floats(&accessor, dims)
                            .map_err(|r| err(name, r))?;
                        let n = dims.multiplicity();
                        if values.len() / n != vertex_count {
                            return Err(err(
                                name,
                                format!(
                                    "accessor {} has {} elements but POSITION has {vertex_count}",
                                    accessor.index(),
                                    values.len() / n
                                ),
                            ));
                        }
                        Ok(values)
                    })
                    .transpose()
            };
            let normals = optional(gltf::Semantic::Normals, "NORMAL", Dimensions::Vec3)?;
            let uvs = optional(gltf::Semantic::TexCoords(0), "TEXCOORD_0", Dimensions::Vec2)?;
            let indices = match primitive.indices() {
                Some(accessor) => {
                    let indices = self
                        .read_indices(&accessor)
                        .map_err(|r| err("indices", r))?;
                    if let Some((position, &value)) = indices
                        .iter()
                        .enumerate()
                        .find(|(_, &i)| i as usize >= vertex_count)
                    {
                        return Err(SceneError::IndexOutOfRange {
                            mesh: label.clone(),
                            primitive: p,
                            position,
                            value,
                            vertex_count,
                        });
                    }
                    indices
                }
                None => (0..vertex_count as u32).collect(),
            };
            if mode == Mode::Triangles && indices.len() % 3 != 0 {
                self.warnings.push(format!(
                    "{label}, primitive {p}: {} indices is not a multiple of 3; the last {} are \
                     ignored",
                    indices.len(),
                    indices.len() % 3
                ));
            }
            let material = match primitive.material().index() {
                Some(m) => m as u32,
                None => self.default_material(),
            };
            let Some(triples) = assemble(mode, &indices) else {
                continue;
            };
            let position = |i: u32| {
                let i = i as usize * 3;
                world.transform_point3(Vec3::from_slice(&positions[i..i + 3]))
            };
            let normal = |i: u32| {
                normals.as_ref().map(|n| {
                    let i = i as usize * 3;
                    (normal_matrix * Vec3::from_slice(&n[i..i + 3])).normalize_or_zero()
                })
            };
            let uv = |i: u32| {
                uvs.as_ref().map_or(Vec2::ZERO, |uv| {
                    let i = i as usize * 2;
                    Vec2::from_slice(&uv[i..i + 2])
                })
            };
            self.triangles.reserve(triples.len());
            for mut t in triples {
                if flip {
                    t.swap(1, 2);
                }
                let mut triangle = Triangle {
                    positions: t.map(position),
                    normals: [Vec3::ZERO; 3],
                    uvs: t.map(uv),
                    material,
                };
                let geometric = triangle.geometric_normal();
                if geometric == Vec3::ZERO {
                    self.degenerate += 1;
                    continue;
                }
                triangle.normals = t.map(|i| match normal(i) {
                    Some(n) if n != Vec3::ZERO => n,
                    _ => geometric,
                });
                self.triangles.push(triangle);
            }
        }
        Ok(())
    }
}
