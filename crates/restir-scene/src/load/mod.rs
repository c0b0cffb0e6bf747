//! glTF 2.0 (.gltf with data: URIs or external files, and .glb) -> [`Scene`].
//!
//! What is read, following docs/DESIGN.md, "Scene conventions":
//! - every TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN primitive of every mesh instance in the
//!   default scene (else the first scene), with the node's world transform baked in (normals
//!   by the inverse transpose). A node with a negative determinant swaps two vertices of each
//!   triangle, so the front face is counter-clockwise in the output whatever the node did.
//! - NORMAL (the geometric normal where absent, zero or non-finite), TEXCOORD_0 and
//!   TEXCOORD_1 (zero where absent), tangents under normal textures (TANGENT, else
//!   MikkTSpace), metallic-roughness materials with KHR_materials_emissive_strength and
//!   KHR_materials_specular, alpha modes, base-colour, metallic-roughness, normal and
//!   emissive textures decoded to RGBA8 with KHR_texture_transform, KHR_lights_punctual
//!   lights, the first perspective camera and the first animation that moves it
//!   (animations.rs).
//! - compressed files: KHR_mesh_quantization (any component type, normalized or not, read as
//!   f32), EXT_meshopt_compression (meshopt.rs: views decoded before any accessor is read)
//!   and KHR_texture_basisu (basisu.rs: KTX2 images, RGBA8, uncompressed or Zstd).
//!
//! The gltf crate parses the JSON; this module checks what the default scene uses (usage.rs:
//! an invalid object the scene does not use is a warning, not an error, as in glTF viewers),
//! loads the buffers and reads the accessors itself. Why not `gltf::import` and
//! `gltf::mesh::Reader`: on a malformed file they can panic (an index-out-of-range in the
//! POSITION validation hook, a `usize` underflow in the GLB header, debug assertions on
//! accessor component types, an `unwrap` on a percent-encoded URI, on an image without a
//! source) and their I/O errors do not name the file. Here every byte range, index and count
//! is checked before use and becomes a [`SceneError`] that names the mesh, primitive, buffer
//! or image.

mod accessors;
mod animations;
mod basisu;
mod container;
mod labels;
mod materials;
mod meshopt;
mod nodes;
mod primitives;
mod tangents;
mod usage;

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

use gltf::json;

use container::{check_extensions, load_buffers, parse_glb};
pub(crate) use nodes::rigid;
use usage::Usage;

use crate::error::SceneError;
use crate::scene::{Camera, Material, PunctualLight, Scene, Texture, Triangle};

/// The glTF extensions restir reads. Any other one in `extensionsUsed` produces a warning
/// (its data is ignored); one in `extensionsRequired` fails the load
/// ([`SceneError::UnsupportedExtensions`]).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "EXT_meshopt_compression",
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
    "KHR_mesh_quantization",
    "KHR_texture_basisu",
    "KHR_texture_transform",
];

/// Wall seconds of the loader's stages, in the order they run (`restir render --stats-json`
/// reports them as `load_parts`). Stages are disjoint intervals, so their sum is at most the
/// time the whole load took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadTimes {
    /// Reading the .gltf/.glb file (0 for [`load_slice_timed`]).
    pub read: f64,
    /// The GLB container, the JSON, and the checks of what the scene uses.
    pub parse: f64,
    /// Loading the buffers (data: URIs decoded, external files read).
    pub buffers: f64,
    /// Materials and the decoding of their images.
    pub images: f64,
    /// Walking the nodes: accessors read, triangles assembled, lights and camera.
    pub triangles: f64,
}

impl LoadTimes {
    /// The sum of the stages.
    pub fn total(&self) -> f64 {
        self.read + self.parse + self.buffers + self.images + self.triangles
    }
}

/// Loads a .gltf or .glb file (decided by content: a GLB starts with the bytes `glTF`).
/// External buffers and images are resolved relative to the file's folder.
pub fn load_path(path: &Path) -> Result<Scene, SceneError> {
    load_path_timed(path).map(|(scene, _)| scene)
}

/// [`load_path`], with the time each stage took.
pub fn load_path_timed(path: &Path) -> Result<(Scene, LoadTimes), SceneError> {
    let start = Instant::now();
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
    let read = start.elapsed().as_secs_f64();
    let base = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
        _ => PathBuf::from("."),
    };
    let (scene, times) = load_slice_timed(&bytes, Some(&base))?;
    Ok((scene, LoadTimes { read, ..times }))
}

/// Loads a glTF from memory (.gltf JSON or .glb bytes). `base_dir` resolves external
/// buffer/image files; with `None` only data: URIs and the GLB binary chunk are available
/// (the Cornell box embedded in the binary is loaded this way).
pub fn load_slice(bytes: &[u8], base_dir: Option<&Path>) -> Result<Scene, SceneError> {
    load_slice_timed(bytes, base_dir).map(|(scene, _)| scene)
}

/// [`load_slice`], with the time each stage took (`read` is 0).
pub fn load_slice_timed(
    bytes: &[u8],
    base_dir: Option<&Path>,
) -> Result<(Scene, LoadTimes), SceneError> {
    let mut times = LoadTimes::default();
    let mut stage = Instant::now();
    let mut lap = |slot: &mut f64| {
        *slot = stage.elapsed().as_secs_f64();
        stage = Instant::now();
    };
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
    basisu::adopt_sources(&mut root);
    let mut warnings = check_extensions(&root)?;
    // Only what the scene uses is validated strictly (usage.rs); the loader below follows
    // references between used objects only.
    let mut usage = Usage::of(&root);
    warnings.append(&mut usage.validate(&root)?);
    let document = gltf::Document::from_json_without_validation(root);
    lap(&mut times.parse);
    let buffers = load_buffers(&document, &usage, base_dir, blob)?;
    let decoded_views =
        meshopt::decode_views(document.as_json(), |v| usage.buffer_view(v), &buffers)?;
    lap(&mut times.buffers);
    let mut loader = Loader {
        doc: &document,
        usage: &usage,
        buffers: &buffers,
        decoded_views: &decoded_views,
        base: base_dir,
        triangles: Vec::new(),
        materials: Vec::new(),
        textures: Vec::new(),
        image_textures: HashMap::new(),
        ktx2_images: HashSet::new(),
        punctual_lights: Vec::new(),
        warnings: Vec::new(),
        default_material: None,
        degenerate: 0,
        no_tangent_frame: 0,
        skipped_primitives: 0,
        mesh_instances: 0,
        camera_node: None,
    };
    loader.load_materials()?;
    lap(&mut times.images);
    let camera = loader.walk_scene()?;
    let camera_animation = match &camera {
        Some(camera) => loader.camera_animation(camera)?,
        None => None,
    };
    warnings.append(&mut loader.warnings);
    if loader.degenerate > 0 {
        warnings.push(format!(
            "{} degenerate (zero-area or non-finite) triangles were dropped",
            loader.degenerate
        ));
    }
    if loader.no_tangent_frame > 0 {
        warnings.push(format!(
            "{} triangles under a normal texture have no tangent frame (missing or degenerate \
             UVs, or zero TANGENT values): their tangents are zero and the normal texture is \
             not applied there",
            loader.no_tangent_frame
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
        environment: None,
        triangles: loader.triangles,
        materials: loader.materials,
        textures: loader.textures,
        punctual_lights: loader.punctual_lights,
        camera: Camera::looking_at(crate::scene::Bounds::EMPTY),
        camera_is_default: true,
        camera_animation,
        warnings,
    };
    match camera {
        Some(camera) => {
            scene.camera = camera;
            scene.camera_is_default = false;
        }
        None => scene.camera = Camera::looking_at(scene.bounds()),
    }
    lap(&mut times.triangles);
    Ok((scene, times))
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
    /// What the scene uses: the only objects the loader reads.
    usage: &'a Usage,
    buffers: &'a [Cow<'a, [u8]>],
    /// The decoded bytes of EXT_meshopt_compression views (by view index), which replace the
    /// views' own bytes.
    decoded_views: &'a [Option<Vec<u8>>],
    base: Option<&'a Path>,
    triangles: Vec<Triangle>,
    materials: Vec<Material>,
    textures: Vec<Texture>,
    /// (glTF image index, decoded as sRGB) -> index into `textures` (an image used twice is
    /// decoded once; a KTX2 image used both as colour and as data, once for each).
    image_textures: HashMap<(usize, bool), u32>,
    /// The images that are KTX2 files.
    ktx2_images: HashSet<usize>,
    punctual_lights: Vec<PunctualLight>,
    warnings: Vec<String>,
    /// Index of the appended `Material::default()`, once a primitive without material needs it.
    default_material: Option<u32>,
    degenerate: usize,
    /// Triangles under a normal texture left without tangents (missing or degenerate UVs,
    /// zero TANGENT values).
    no_tangent_frame: usize,
    skipped_primitives: usize,
    mesh_instances: usize,
    /// The node of the camera `walk_scene` found.
    camera_node: Option<usize>,
}
