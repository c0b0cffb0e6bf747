//! Everything that can be wrong with a user's glTF file, each message saying what is wrong
//! and what to do about it.

use std::path::PathBuf;

/// Why a glTF file could not be turned into a [`Scene`](crate::Scene).
///
/// The loader never panics on a bad file: every index and byte range is checked before use
/// and ends up as one of these.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("glTF file {path} not found: check the path (a .gltf or .glb file)")]
    NotFound { path: PathBuf },

    #[error("cannot read {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("the glTF input is empty (0 bytes): pass a .gltf (JSON) or .glb file")]
    Empty,

    #[error(
        "malformed GLB container: {0}. The file is truncated or not a binary glTF 2.0; \
         re-export it"
    )]
    Glb(String),

    #[error(
        "malformed glTF JSON: {0}. Check that the file is glTF 2.0 JSON (or a .glb starting \
         with the bytes \"glTF\")"
    )]
    Json(String),

    #[error(
        "the file requires the glTF extension(s) {names}, which restir does not support, so \
         it cannot be drawn as meant. restir reads {supported}; re-export the file without \
         the extension (or drop it from extensionsRequired if the data still renders \
         acceptably without it)"
    )]
    UnsupportedExtensions { names: String, supported: String },

    #[error(
        "the file requires KHR_draco_mesh_compression (Draco-compressed meshes), which restir \
         does not decode. Convert it to meshopt compression or plain buffers, e.g. \
         `gltfpack -i in.glb -o out.glb -noq` (Debian package gltfpack) or \
         `gltf-transform copy in.glb out.glb` (npm i -g @gltf-transform/cli); restir reads \
         {supported}"
    )]
    Draco { supported: String },

    #[error(
        "buffer view {view} (EXT_meshopt_compression): {reason}. The file is truncated or \
         corrupt; re-export it"
    )]
    Meshopt { view: usize, reason: String },

    #[error("invalid glTF: {0}. Run the file through the Khronos glTF validator to see details")]
    Invalid(String),

    #[error(
        "buffer {index} (uri \"{uri}\") cannot be loaded: {reason}. External files are \
         resolved relative to the .gltf file's folder"
    )]
    Buffer {
        index: usize,
        uri: String,
        reason: String,
    },

    #[error(
        "buffer {index} has no uri, so it must be the GLB binary chunk, but the file has no \
         binary chunk: the .glb is truncated or the buffer lost its uri"
    )]
    MissingBinChunk { index: usize },

    #[error(
        "buffer {index} ({source_name}) holds {actual} bytes but byteLength says {expected}: \
         the data is truncated or byteLength is wrong"
    )]
    BufferTooShort {
        index: usize,
        source_name: String,
        expected: usize,
        actual: usize,
    },

    #[error("{mesh}, primitive {primitive}, {attribute}: {reason}")]
    Accessor {
        mesh: String,
        primitive: usize,
        attribute: String,
        reason: String,
    },

    #[error(
        "{mesh}, primitive {primitive}: index {value} (at position {position} of the index \
         accessor) points outside the primitive's {vertex_count} vertices: the index buffer \
         is corrupt or belongs to another primitive"
    )]
    IndexOutOfRange {
        mesh: String,
        primitive: usize,
        position: usize,
        value: u32,
        vertex_count: usize,
    },

    #[error(
        "image {index}{name} cannot be decoded: {reason}. restir reads PNG, JPEG and KTX2 \
         (RGBA8, uncompressed or Zstd) textures"
    )]
    Image {
        index: usize,
        /// ` "name"` or empty.
        name: String,
        reason: String,
    },

    #[error(
        "node {node} is reached twice while walking the scene: glTF node hierarchies must be \
         disjoint trees (no cycles, no node with two parents)"
    )]
    NodeGraph { node: usize },

    #[error(
        "animation {animation}, {what}: {reason}. The animation moves the camera; re-export \
         it, or remove it from the file to render the camera where the file puts it"
    )]
    Animation {
        animation: usize,
        /// Which part: `channel 2 (node 5 rotation)`, say.
        what: String,
        reason: String,
    },

    #[error(
        "the scene has no triangles to render ({detail}). Add a mesh with TRIANGLES \
         primitives to the default scene"
    )]
    NoTriangles { detail: String },
}
