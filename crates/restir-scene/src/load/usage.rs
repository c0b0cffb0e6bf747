//! What the scene restir renders uses of a file, and the validation of exactly that.
//!
//! The gltf crate validates a whole document at once, so one bad reference anywhere (say a
//! texture whose `source` image does not exist, in a file where no material uses that
//! texture) fails the whole file, where glTF viewers just load it. Here every object is
//! validated on its own (gltf-json's per-object `Validate`), and what happens to its errors
//! depends on whether the default scene uses it:
//! - an object the loader reads (reachable from the default scene's nodes, see [`Usage`]) or
//!   the root itself (`asset`, `scene`): its errors are a [`SceneError::Invalid`], as before;
//! - any other object: one warning naming it, and the loader never touches it.
//!
//! The loader only follows references between used objects, which have all been validated,
//! so the gltf crate's accessors cannot panic; this walk itself bounds-checks every index.

use gltf::json;
use gltf::json::validation::{Checked, Validate};
use gltf::json::Path;

use super::labels::{mesh_label, validation_message};
use crate::error::SceneError;

/// Which objects of the file the scene uses; the loader reads only these.
///
/// Used: the default scene (else the first scene; with no scene, every node that is no other
/// node's child); the nodes under it; their meshes, cameras and KHR_lights_punctual lights;
/// the meshes' materials and the POSITION, NORMAL, TEXCOORD_0, TEXCOORD_1 and index
/// accessors, and TANGENT where the primitive's material has a normal texture; the
/// base-colour, metallic-roughness, normal and emissive textures of those materials and their
/// images (a texture's KHR_texture_basisu image too); the animations that move a camera's
/// node or one of its ancestors (by translation, rotation or scale) and the input and output
/// accessors of those channels' samplers; the buffer views and buffers all of these read (for
/// an EXT_meshopt_compression view, the buffer of its compressed bytes, not its own fallback
/// buffer). Not used: other animations, skins, samplers' objects (restir always wraps with
/// REPEAT), other attributes, morph targets, occlusion textures.
#[derive(Debug)]
pub(super) struct Usage {
    /// The nodes the walk starts from, in order.
    pub roots: Vec<usize>,
    /// The file has no scene (the roots are every parentless node).
    pub no_scene: bool,
    scenes: Vec<bool>,
    nodes: Vec<bool>,
    meshes: Vec<bool>,
    accessors: Vec<bool>,
    buffer_views: Vec<bool>,
    buffers: Vec<bool>,
    materials: Vec<bool>,
    textures: Vec<bool>,
    images: Vec<bool>,
    cameras: Vec<bool>,
    lights: Vec<bool>,
    animations: Vec<bool>,
    /// Each node's parent in the scene walk (the first node found to list it as a child).
    parents: Vec<Option<usize>>,
    /// Materials that failed validation (necessarily unused ones).
    invalid_materials: Vec<bool>,
}

/// Sets `used[index]` when `index` is in range (an out-of-range index is reported by the
/// validation of the object holding it).
fn mark(used: &mut [bool], index: usize) {
    if let Some(u) = used.get_mut(index) {
        *u = true;
    }
}

fn lights(root: &json::Root) -> &[json::extensions::scene::khr_lights_punctual::Light] {
    root.extensions
        .as_ref()
        .and_then(|e| e.khr_lights_punctual.as_ref())
        .map_or(&[], |l| l.lights.as_slice())
}

/// Where a scene walk starts: the default scene (else the first scene) and its root nodes,
/// or with no scene every node that is no other node's child. An out-of-range `scene` gives
/// no roots (its validation fails the file).
struct Start {
    scene: Option<usize>,
    roots: Vec<usize>,
    no_scene: bool,
}

fn start(root: &json::Root) -> Start {
    let scene = match root.scene {
        Some(index) => Some(index.value()).filter(|&s| s < root.scenes.len()),
        None => (!root.scenes.is_empty()).then_some(0),
    };
    if let Some(s) = scene {
        let roots = root.scenes[s].nodes.iter().map(|n| n.value()).collect();
        return Start {
            scene,
            roots,
            no_scene: false,
        };
    }
    if root.scene.is_some() {
        return Start {
            scene: None,
            roots: Vec::new(),
            no_scene: false,
        };
    }
    let mut is_child = vec![false; root.nodes.len()];
    for node in &root.nodes {
        for child in node.children.iter().flatten() {
            mark(&mut is_child, child.value());
        }
    }
    Start {
        scene: None,
        roots: (0..root.nodes.len()).filter(|&n| !is_child[n]).collect(),
        no_scene: true,
    }
}

impl Usage {
    /// The objects the default scene uses (see the type's docs).
    pub fn of(root: &json::Root) -> Usage {
        let Start {
            scene,
            roots,
            no_scene,
        } = start(root);
        let mut u = Usage {
            scenes: vec![false; root.scenes.len()],
            nodes: vec![false; root.nodes.len()],
            meshes: vec![false; root.meshes.len()],
            accessors: vec![false; root.accessors.len()],
            buffer_views: vec![false; root.buffer_views.len()],
            buffers: vec![false; root.buffers.len()],
            materials: vec![false; root.materials.len()],
            textures: vec![false; root.textures.len()],
            images: vec![false; root.images.len()],
            cameras: vec![false; root.cameras.len()],
            lights: vec![false; lights(root).len()],
            animations: vec![false; root.animations.len()],
            parents: vec![None; root.nodes.len()],
            invalid_materials: vec![false; root.materials.len()],
            roots: Vec::new(),
            no_scene,
        };
        if let Some(s) = scene {
            u.scenes[s] = true;
        }
        // Nodes, depth first; `nodes` doubles as the visited set, so a cycle ends the walk
        // (the loader reports it).
        let mut stack: Vec<usize> = roots.clone();
        while let Some(n) = stack.pop() {
            let Some(node) = root.nodes.get(n) else {
                continue;
            };
            if std::mem::replace(&mut u.nodes[n], true) {
                continue;
            }
            if let Some(mesh) = node.mesh {
                mark(&mut u.meshes, mesh.value());
            }
            if let Some(camera) = node.camera {
                mark(&mut u.cameras, camera.value());
            }
            if let Some(light) = node
                .extensions
                .as_ref()
                .and_then(|e| e.khr_lights_punctual.as_ref())
            {
                mark(&mut u.lights, light.light.value());
            }
            for child in node.children.iter().flatten().map(|c| c.value()) {
                if let Some(parent) = u.parents.get_mut(child) {
                    parent.get_or_insert(n);
                }
                stack.push(child);
            }
        }
        u.mark_camera_animations(root);
        for (mesh, _) in root.meshes.iter().zip(&u.meshes).filter(|(_, &used)| used) {
            for primitive in &mesh.primitives {
                if let Some(material) = primitive.material {
                    mark(&mut u.materials, material.value());
                }
                // TANGENT only under a normal texture (the only use of tangents).
                let normal_mapped = primitive
                    .material
                    .and_then(|m| root.materials.get(m.value()))
                    .is_some_and(|m| m.normal_texture.is_some());
                let read = [
                    Some(json::mesh::Semantic::Positions),
                    Some(json::mesh::Semantic::Normals),
                    Some(json::mesh::Semantic::TexCoords(0)),
                    Some(json::mesh::Semantic::TexCoords(1)),
                    normal_mapped.then_some(json::mesh::Semantic::Tangents),
                ];
                for semantic in read.into_iter().flatten() {
                    if let Some(a) = primitive.attributes.get(&Checked::Valid(semantic)) {
                        mark(&mut u.accessors, a.value());
                    }
                }
                if let Some(indices) = primitive.indices {
                    mark(&mut u.accessors, indices.value());
                }
            }
        }
        for (material, _) in root.materials.iter().zip(&u.materials).filter(|(_, &x)| x) {
            let pbr = &material.pbr_metallic_roughness;
            for info in [
                &pbr.base_color_texture,
                &pbr.metallic_roughness_texture,
                &material.emissive_texture,
            ]
            .into_iter()
            .flatten()
            {
                mark(&mut u.textures, info.index.value());
            }
            if let Some(normal) = &material.normal_texture {
                mark(&mut u.textures, normal.index.value());
            }
        }
        for (texture, _) in root.textures.iter().zip(&u.textures).filter(|(_, &x)| x) {
            mark(&mut u.images, texture.source.value());
            if let Some(ktx2) = super::basisu::basisu_source(texture) {
                mark(&mut u.images, ktx2);
            }
        }
        for (accessor, _) in root.accessors.iter().zip(&u.accessors).filter(|(_, &x)| x) {
            let sparse = accessor.sparse.as_ref();
            for view in [
                accessor.buffer_view,
                sparse.map(|s| s.indices.buffer_view),
                sparse.map(|s| s.values.buffer_view),
            ]
            .into_iter()
            .flatten()
            {
                mark(&mut u.buffer_views, view.value());
            }
        }
        for (image, _) in root.images.iter().zip(&u.images).filter(|(_, &x)| x) {
            if let Some(view) = image.buffer_view {
                mark(&mut u.buffer_views, view.value());
            }
        }
        for (view, _) in root
            .buffer_views
            .iter()
            .zip(&u.buffer_views)
            .filter(|(_, &x)| x)
        {
            // A meshopt-compressed view reads its compressed bytes, never its own (fallback)
            // buffer.
            let buffer = super::meshopt::source_buffer(view).unwrap_or(view.buffer.value());
            mark(&mut u.buffers, buffer);
        }
        u.roots = roots;
        u
    }

    /// Marks the animations with a translation, rotation or scale channel on a node that is,
    /// or is an ancestor of, a used node with a camera, and the accessors of those channels'
    /// samplers.
    fn mark_camera_animations(&mut self, root: &json::Root) {
        let mut chain = vec![false; root.nodes.len()];
        for (n, node) in root.nodes.iter().enumerate() {
            if !(self.nodes[n] && node.camera.is_some()) {
                continue;
            }
            let mut at = Some(n);
            while let Some(i) = at {
                if std::mem::replace(&mut chain[i], true) {
                    break;
                }
                at = self.parents[i];
            }
        }
        for (a, animation) in root.animations.iter().enumerate() {
            for channel in &animation.channels {
                if !camera_channel(channel, &chain) {
                    continue;
                }
                self.animations[a] = true;
                if let Some(sampler) = animation.samplers.get(channel.sampler.value()) {
                    mark(&mut self.accessors, sampler.input.value());
                    mark(&mut self.accessors, sampler.output.value());
                }
            }
        }
    }

    /// The parent of `node` in the scene walk (None for a root or a node outside the scene).
    pub fn parent(&self, node: usize) -> Option<usize> {
        self.parents.get(node).copied().flatten()
    }

    pub fn animation(&self, index: usize) -> bool {
        self.animations.get(index).copied().unwrap_or(false)
    }

    pub fn buffer(&self, index: usize) -> bool {
        self.buffers.get(index).copied().unwrap_or(false)
    }

    pub fn buffer_view(&self, index: usize) -> bool {
        self.buffer_views.get(index).copied().unwrap_or(false)
    }

    pub fn material(&self, index: usize) -> bool {
        self.materials.get(index).copied().unwrap_or(false)
    }

    /// False for a material that failed validation (the loader then reads nothing of it).
    pub fn material_is_valid(&self, index: usize) -> bool {
        !self.invalid_materials.get(index).copied().unwrap_or(false)
    }

    /// Validates the root and every object: the errors of the root and of used objects fail
    /// the load (one [`SceneError::Invalid`] listing them); each unused object with errors
    /// gives one warning naming it (the first [`LISTED_UNUSED`], then a count). Meshes are first checked for accessor indices out of
    /// range, which the crate's POSITION check would index without checking.
    pub fn validate(&mut self, root: &json::Root) -> Result<Vec<String>, SceneError> {
        let mut v = Validation {
            root,
            errors: Vec::new(),
            warnings: Vec::new(),
        };
        v.one(&root.asset, Path::new().field("asset"), true);
        v.one(&root.scene, Path::new().field("scene"), true);
        v.all(&root.accessors, "accessors", &self.accessors);
        v.all(&root.animations, "animations", &self.animations);
        v.all(&root.buffers, "buffers", &self.buffers);
        v.all(&root.buffer_views, "bufferViews", &self.buffer_views);
        v.all(&root.cameras, "cameras", &self.cameras);
        v.all(&root.images, "images", &self.images);
        let material_errors = v.all(&root.materials, "materials", &self.materials);
        for m in material_errors {
            self.invalid_materials[m] = true;
        }
        for (m, mesh) in root.meshes.iter().enumerate() {
            let used = self.meshes[m];
            match accessor_range(root, m, mesh) {
                Err(e) if used => return Err(e),
                Err(e) => v
                    .warnings
                    .push(unused_warning(&format!("meshes[{m}]"), &e.to_string())),
                Ok(()) => {
                    v.one(mesh, Path::new().field("meshes").index(m), used);
                }
            }
        }
        v.all(&root.nodes, "nodes", &self.nodes);
        v.all(&root.samplers, "samplers", &[]);
        v.all(&root.scenes, "scenes", &self.scenes);
        v.all(&root.skins, "skins", &[]);
        v.all(&root.textures, "textures", &self.textures);
        v.all(
            lights(root),
            "extensions.KHR_lights_punctual.lights",
            &self.lights,
        );
        if v.errors.is_empty() {
            let mut warnings = v.warnings;
            if warnings.len() > LISTED_UNUSED {
                let more = warnings.len() - LISTED_UNUSED;
                warnings.truncate(LISTED_UNUSED);
                warnings.push(format!(
                    "{more} more objects the scene does not use are invalid; they are ignored"
                ));
            }
            Ok(warnings)
        } else {
            Err(validation_message(gltf::Error::Validation(v.errors)))
        }
    }
}

/// Whether `channel` moves a node of `chain` (true at the nodes that are, or are ancestors
/// of, a camera's node) by translation, rotation or scale.
pub(super) fn camera_channel(channel: &json::animation::Channel, chain: &[bool]) -> bool {
    use json::animation::Property;
    let moves = matches!(
        channel.target.path,
        Checked::Valid(Property::Translation | Property::Rotation | Property::Scale)
    );
    moves
        && chain
            .get(channel.target.node.value())
            .copied()
            .unwrap_or(false)
}

/// At most this many unused invalid objects are warned about one by one; the rest are
/// counted in one more warning.
const LISTED_UNUSED: usize = 8;

/// The warning for an object the scene does not use, `what` being what is wrong with it.
fn unused_warning(object: &str, what: &str) -> String {
    format!(
        "{object} is not used by the scene restir renders and is invalid ({what}); it is ignored"
    )
}

struct Validation<'a> {
    root: &'a json::Root,
    errors: Vec<(Path, json::validation::Error)>,
    warnings: Vec<String>,
}

impl Validation<'_> {
    /// Validates one object; true when it had errors.
    fn one<T: Validate>(&mut self, item: &T, path: Path, used: bool) -> bool {
        let mut errors = Vec::new();
        item.validate(self.root, || path.clone(), &mut |p, e| {
            errors.push((p(), e))
        });
        if errors.is_empty() {
            return false;
        }
        if used {
            self.errors.append(&mut errors);
        } else {
            const SHOWN: usize = 3;
            let mut what: Vec<String> = errors
                .iter()
                .take(SHOWN)
                .map(|(p, e)| format!("{p}: {e}"))
                .collect();
            if errors.len() > SHOWN {
                what.push(format!("and {} more", errors.len() - SHOWN));
            }
            self.warnings
                .push(unused_warning(path.as_str(), &what.join("; ")));
        }
        true
    }

    /// Validates `items` (the array `name` of the root; `used[i]` says whether item i is
    /// used, missing entries mean unused); returns the indices of those with errors.
    fn all<T: Validate>(&mut self, items: &[T], name: &str, used: &[bool]) -> Vec<usize> {
        let mut invalid = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let path = Path::new().field(name).index(i);
            if self.one(item, path, used.get(i).copied().unwrap_or(false)) {
                invalid.push(i);
            }
        }
        invalid
    }
}

/// Every attribute of `mesh` names an existing accessor: the gltf crate's validation of a
/// primitive indexes `root.accessors[POSITION]` without checking, so this must hold before a
/// mesh is validated.
fn accessor_range(root: &json::Root, m: usize, mesh: &json::Mesh) -> Result<(), SceneError> {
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
    Ok(())
}
