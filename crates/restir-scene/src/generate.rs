//! A small glTF 2.0 writer and the scenes bundled in `assets/`, so the assets are
//! reproducible from code (`restir generate-assets` calls [`write_bundled_assets`]; a test
//! checks that the committed files equal what this module produces).
//!
//! The writer keeps files small: f32 positions, u16 indices where they fit (else u32), no
//! normals for flat geometry (the loader uses the geometric normal), one bufferView per kind
//! of data, identical index lists shared, numbers printed in their shortest f32 form.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use restir_math::Pcg32;
use serde_json::{json, Map, Value};

use crate::lights::luminance;

/// A material as the builder writes it (glTF metallic-roughness + the two extensions restir
/// reads).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDesc {
    pub name: Option<String>,
    /// baseColorFactor (linear RGBA).
    pub base_color: Vec4,
    /// Index returned by [`GltfBuilder::texture_png`].
    pub base_color_texture: Option<u32>,
    pub metallic: f32,
    pub roughness: f32,
    /// emissiveFactor; glTF wants each component in [0, 1], the strength carries the rest.
    pub emissive_factor: Vec3,
    /// KHR_materials_emissive_strength (written only when not 1).
    pub emissive_strength: f32,
    pub emissive_texture: Option<u32>,
    /// KHR_materials_specular specularFactor (written only when `Some`).
    pub specular_factor: Option<f32>,
    pub double_sided: bool,
}

impl Default for MaterialDesc {
    /// The glTF default material.
    fn default() -> Self {
        Self {
            name: None,
            base_color: Vec4::ONE,
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            emissive_factor: Vec3::ZERO,
            emissive_strength: 1.0,
            emissive_texture: None,
            specular_factor: None,
            double_sided: false,
        }
    }
}

impl MaterialDesc {
    /// A pure Lambertian reflector of albedo `rgb`: metallic 0, specularFactor 0 (which
    /// DESIGN.md defines as pure Lambert), one-sided.
    pub fn diffuse(name: &str, rgb: Vec3) -> Self {
        Self {
            name: Some(name.into()),
            base_color: rgb.extend(1.0),
            metallic: 0.0,
            specular_factor: Some(0.0),
            ..Self::default()
        }
    }

    /// A one-sided emitter of radiance `radiance` (any magnitude: split into an emissiveFactor
    /// with maximum component 1 and an emissive strength), reflecting as Lambert `albedo`.
    pub fn emitter(name: &str, radiance: Vec3, albedo: Vec3) -> Self {
        let strength = radiance.max_element();
        let (factor, strength) = if strength > 0.0 {
            (radiance / strength, strength)
        } else {
            (Vec3::ZERO, 1.0)
        };
        Self {
            emissive_factor: factor,
            emissive_strength: strength,
            ..Self::diffuse(name, albedo)
        }
    }
}

/// glTF primitive topology.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrimitiveMode {
    Points = 0,
    Lines = 1,
    Triangles = 4,
    TriangleStrip = 5,
    TriangleFan = 6,
}

/// One primitive for [`GltfBuilder::mesh_with`].
#[derive(Clone, Copy, Debug)]
pub struct PrimitiveDesc<'a> {
    pub positions: &'a [Vec3],
    pub normals: Option<&'a [Vec3]>,
    pub uvs: Option<&'a [Vec2]>,
    /// None: non-indexed.
    pub indices: Option<&'a [u32]>,
    /// None: no material (the glTF default material).
    pub material: Option<u32>,
    pub mode: PrimitiveMode,
}

impl<'a> PrimitiveDesc<'a> {
    pub fn triangles(positions: &'a [Vec3], indices: &'a [u32], material: u32) -> Self {
        Self {
            positions,
            normals: None,
            uvs: None,
            indices: Some(indices),
            material: Some(material),
            mode: PrimitiveMode::Triangles,
        }
    }
}

/// The bufferViews the builder writes, one per kind of data, in this order in the buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Section {
    Vec3F32,
    Vec2F32,
    IndicesU16,
    IndicesU32,
    Images,
}
const SECTIONS: [Section; 5] = [
    Section::Vec3F32,
    Section::Vec2F32,
    Section::IndicesU16,
    Section::IndicesU32,
    Section::Images,
];

struct AccessorRecord {
    section: Section,
    offset: usize,
    /// The accessor's JSON without bufferView/byteOffset (filled in at serialisation).
    json: Map<String, Value>,
}

#[derive(Default)]
struct NodeRecord {
    name: Option<String>,
    mesh: Option<u32>,
    camera: Option<u32>,
    light: Option<u32>,
    matrix: Mat4,
    children: Vec<u32>,
}

/// Builds a glTF 2.0 document with one buffer; every node without a parent is a root of the
/// single scene (in creation order).
#[derive(Default)]
pub struct GltfBuilder {
    sections: HashMap<Section, Vec<u8>>,
    accessors: Vec<AccessorRecord>,
    shared_indices: HashMap<Vec<u32>, u32>,
    /// (offset in the Images section, length) of each PNG.
    images: Vec<(usize, usize)>,
    materials: Vec<Value>,
    meshes: Vec<Value>,
    nodes: Vec<NodeRecord>,
    lights: Vec<Value>,
    cameras: Vec<Value>,
    has_parent: Vec<bool>,
    /// The unit-cube mesh of each material, shared by every [`GltfBuilder::cuboid`].
    cube_meshes: HashMap<u32, u32>,
    uses_emissive_strength: bool,
    uses_specular: bool,
}

/// A JSON number from an f32 in its shortest round-tripping decimal form (serde_json would
/// print the f64 widening: 0.1f32 as 0.10000000149011612). Non-finite -> null.
fn num(x: f32) -> Value {
    format!("{x}")
        .parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
        .map_or(Value::Null, Value::Number)
}

fn nums(xs: &[f32]) -> Value {
    Value::Array(xs.iter().map(|&x| num(x)).collect())
}

impl GltfBuilder {
    pub fn new() -> Self {
        Self::default()
    }

    fn push_data(&mut self, section: Section, bytes: &[u8]) -> usize {
        let data = self.sections.entry(section).or_default();
        let offset = data.len();
        data.extend_from_slice(bytes);
        while !data.len().is_multiple_of(4) {
            data.push(0);
        }
        offset
    }

    fn accessor(&mut self, section: Section, bytes: &[u8], json: Value) -> u32 {
        let offset = self.push_data(section, bytes);
        let Value::Object(json) = json else {
            unreachable!("accessor JSON is an object")
        };
        self.accessors.push(AccessorRecord {
            section,
            offset,
            json,
        });
        self.accessors.len() as u32 - 1
    }

    fn vec3_accessor(&mut self, values: &[Vec3], with_bounds: bool) -> u32 {
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|v| v.to_array())
            .flat_map(f32::to_le_bytes)
            .collect();
        let mut json = json!({"componentType": 5126, "count": values.len(), "type": "VEC3"});
        if with_bounds {
            // glTF requires min/max on POSITION.
            let min = values.iter().fold(Vec3::INFINITY, |a, &b| a.min(b));
            let max = values.iter().fold(Vec3::NEG_INFINITY, |a, &b| a.max(b));
            json["min"] = nums(&min.to_array());
            json["max"] = nums(&max.to_array());
        }
        self.accessor(Section::Vec3F32, &bytes, json)
    }

    fn vec2_accessor(&mut self, values: &[Vec2]) -> u32 {
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|v| v.to_array())
            .flat_map(f32::to_le_bytes)
            .collect();
        let json = json!({"componentType": 5126, "count": values.len(), "type": "VEC2"});
        self.accessor(Section::Vec2F32, &bytes, json)
    }

    /// u16 when every index fits below 65535 (the spec reserves the maximum value), else
    /// u32. Identical index lists share one accessor.
    fn index_accessor(&mut self, indices: &[u32]) -> u32 {
        if let Some(&a) = self.shared_indices.get(indices) {
            return a;
        }
        let small = indices.iter().all(|&i| i < u16::MAX as u32);
        let (section, component, bytes): (_, u32, Vec<u8>) = if small {
            let b = indices
                .iter()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect();
            (Section::IndicesU16, 5123, b)
        } else {
            let b = indices.iter().flat_map(|&i| i.to_le_bytes()).collect();
            (Section::IndicesU32, 5125, b)
        };
        let json = json!({"componentType": component, "count": indices.len(), "type": "SCALAR"});
        let a = self.accessor(section, &bytes, json);
        self.shared_indices.insert(indices.to_vec(), a);
        a
    }

    /// Embeds a PNG image and returns the texture index materials refer to.
    pub fn texture_png(&mut self, png: &[u8]) -> u32 {
        let offset = self.push_data(Section::Images, png);
        self.images.push((offset, png.len()));
        self.images.len() as u32 - 1
    }

    pub fn material(&mut self, m: &MaterialDesc) -> u32 {
        let mut pbr = json!({
            "baseColorFactor": nums(&m.base_color.to_array()),
            "metallicFactor": num(m.metallic),
            "roughnessFactor": num(m.roughness),
        });
        if let Some(t) = m.base_color_texture {
            pbr["baseColorTexture"] = json!({ "index": t });
        }
        let mut json = json!({ "pbrMetallicRoughness": pbr });
        if let Some(name) = &m.name {
            json["name"] = json!(name);
        }
        if m.emissive_factor != Vec3::ZERO {
            json["emissiveFactor"] = nums(&m.emissive_factor.to_array());
        }
        if let Some(t) = m.emissive_texture {
            json["emissiveTexture"] = json!({ "index": t });
        }
        if m.double_sided {
            json["doubleSided"] = json!(true);
        }
        let mut extensions = Map::new();
        if m.emissive_strength != 1.0 {
            self.uses_emissive_strength = true;
            extensions.insert(
                "KHR_materials_emissive_strength".into(),
                json!({ "emissiveStrength": num(m.emissive_strength) }),
            );
        }
        if let Some(s) = m.specular_factor {
            self.uses_specular = true;
            extensions.insert(
                "KHR_materials_specular".into(),
                json!({ "specularFactor": num(s) }),
            );
        }
        if !extensions.is_empty() {
            json["extensions"] = Value::Object(extensions);
        }
        self.materials.push(json);
        self.materials.len() as u32 - 1
    }

    /// A mesh with one indexed triangle primitive (no normals: flat shading).
    pub fn mesh(
        &mut self,
        positions: &[Vec3],
        normals: Option<&[Vec3]>,
        indices: &[u32],
        material: u32,
    ) -> u32 {
        let primitive = PrimitiveDesc {
            normals,
            ..PrimitiveDesc::triangles(positions, indices, material)
        };
        self.mesh_with(None, &[primitive])
    }

    /// A mesh with any number of primitives.
    pub fn mesh_with(&mut self, name: Option<&str>, primitives: &[PrimitiveDesc]) -> u32 {
        let mut list = Vec::new();
        for p in primitives {
            let mut attributes = Map::new();
            attributes.insert(
                "POSITION".into(),
                json!(self.vec3_accessor(p.positions, true)),
            );
            if let Some(n) = p.normals {
                attributes.insert("NORMAL".into(), json!(self.vec3_accessor(n, false)));
            }
            if let Some(uv) = p.uvs {
                attributes.insert("TEXCOORD_0".into(), json!(self.vec2_accessor(uv)));
            }
            let mut prim = json!({ "attributes": attributes });
            if let Some(indices) = p.indices {
                prim["indices"] = json!(self.index_accessor(indices));
            }
            if let Some(m) = p.material {
                prim["material"] = json!(m);
            }
            if p.mode != PrimitiveMode::Triangles {
                prim["mode"] = json!(p.mode as u32);
            }
            list.push(prim);
        }
        let mut mesh = json!({ "primitives": list });
        if let Some(name) = name {
            mesh["name"] = json!(name);
        }
        self.meshes.push(mesh);
        self.meshes.len() as u32 - 1
    }

    fn push_node(&mut self, node: NodeRecord) -> u32 {
        self.nodes.push(node);
        self.has_parent.push(false);
        self.nodes.len() as u32 - 1
    }

    /// A node instancing `mesh` (or an empty node) with a local transform.
    pub fn node(&mut self, name: Option<&str>, mesh: Option<u32>, transform: Mat4) -> u32 {
        self.push_node(NodeRecord {
            name: name.map(str::to_owned),
            mesh,
            matrix: transform,
            ..Default::default()
        })
    }

    /// Makes `child` a child of `parent` (it stops being a scene root).
    ///
    /// # Panics
    /// If either node does not exist or `child` already has a parent (a bug in the caller,
    /// not bad input).
    pub fn add_child(&mut self, parent: u32, child: u32) {
        assert!(
            !self.has_parent[child as usize],
            "node {child} already has a parent"
        );
        self.has_parent[child as usize] = true;
        self.nodes[parent as usize].children.push(child);
    }

    /// A planar quad `corners` (counter-clockwise seen from its front) as two triangles, in
    /// its own mesh and node. Returns the node.
    pub fn quad(&mut self, name: &str, corners: [Vec3; 4], material: u32) -> u32 {
        let mesh = self.mesh(&corners, None, &QUAD_INDICES, material);
        self.node(Some(name), Some(mesh), Mat4::IDENTITY)
    }

    /// An axis-aligned unit cube [-0.5, 0.5]^3 with outward faces (8 shared vertices, flat
    /// shading), placed by `transform`; cuboids of one material share one mesh. Returns the
    /// node.
    pub fn cuboid(&mut self, name: &str, transform: Mat4, material: u32) -> u32 {
        let mesh = match self.cube_meshes.get(&material) {
            Some(&mesh) => mesh,
            None => {
                let mesh = self.mesh(&CUBE_POSITIONS, None, &CUBE_INDICES, material);
                self.cube_meshes.insert(material, mesh);
                mesh
            }
        };
        self.node(Some(name), Some(mesh), transform)
    }

    fn light(&mut self, light: Value, transform: Mat4) -> u32 {
        self.lights.push(light);
        let light = self.lights.len() as u32 - 1;
        self.push_node(NodeRecord {
            light: Some(light),
            matrix: transform,
            ..Default::default()
        })
    }

    /// A KHR_lights_punctual point light at the transform's origin. Returns the node.
    pub fn point_light(&mut self, color: Vec3, intensity: f32, transform: Mat4) -> u32 {
        let json = json!({"type": "point", "color": nums(&color.to_array()),
                          "intensity": num(intensity)});
        self.light(json, transform)
    }

    /// A spot light shining along the transform's -Z. Returns the node.
    pub fn spot_light(
        &mut self,
        color: Vec3,
        intensity: f32,
        inner_cone_angle: f32,
        outer_cone_angle: f32,
        transform: Mat4,
    ) -> u32 {
        let json = json!({"type": "spot", "color": nums(&color.to_array()),
                          "intensity": num(intensity),
                          "spot": {"innerConeAngle": num(inner_cone_angle),
                                   "outerConeAngle": num(outer_cone_angle)}});
        self.light(json, transform)
    }

    /// A directional light shining along the transform's -Z. Returns the node.
    pub fn directional_light(&mut self, color: Vec3, intensity: f32, transform: Mat4) -> u32 {
        let json = json!({"type": "directional", "color": nums(&color.to_array()),
                          "intensity": num(intensity)});
        self.light(json, transform)
    }

    /// A perspective camera (vertical field of view `yfov` radians) looking along the
    /// transform's -Z. Returns the node.
    pub fn camera(&mut self, yfov: f32, transform: Mat4) -> u32 {
        self.cameras.push(json!({"type": "perspective",
                                 "perspective": {"yfov": num(yfov), "znear": 0.01}}));
        let camera = self.cameras.len() as u32 - 1;
        self.push_node(NodeRecord {
            camera: Some(camera),
            matrix: transform,
            ..Default::default()
        })
    }

    /// The binary buffer (sections concatenated, 4-byte aligned) and the document JSON that
    /// refers to it through `buffer` (its `uri`, or none for a GLB).
    fn document(&self, buffer_uri: Option<String>) -> (Value, Vec<u8>) {
        let mut bin = Vec::new();
        let mut views = Vec::new();
        let mut view_of = HashMap::new();
        let mut images_start = 0;
        for section in SECTIONS {
            let Some(data) = self.sections.get(&section).filter(|d| !d.is_empty()) else {
                continue;
            };
            // glTF wants byteStride on a vertex bufferView that several accessors share
            // (and none on index views).
            let (target, stride) = match section {
                Section::Vec3F32 => (34962, Some(12)),
                Section::Vec2F32 => (34962, Some(8)),
                Section::IndicesU16 | Section::IndicesU32 => (34963, None),
                Section::Images => {
                    // Images get one bufferView each, below.
                    images_start = bin.len();
                    bin.extend_from_slice(data);
                    continue;
                }
            };
            view_of.insert(section, views.len());
            let mut view = json!({"buffer": 0, "byteOffset": bin.len(),
                                  "byteLength": data.len(), "target": target});
            if let Some(stride) = stride {
                view["byteStride"] = json!(stride);
            }
            views.push(view);
            bin.extend_from_slice(data);
        }
        let accessors: Vec<Value> = self
            .accessors
            .iter()
            .map(|a| {
                let mut json = a.json.clone();
                json.insert("bufferView".into(), json!(view_of[&a.section]));
                if a.offset != 0 {
                    json.insert("byteOffset".into(), json!(a.offset));
                }
                Value::Object(json)
            })
            .collect();
        // An image is a bufferView of its own (the spec forbids byteStride and wants the
        // exact length): add one per image, slicing the Images section.
        let mut images = Vec::new();
        for &(offset, len) in &self.images {
            let start = images_start + offset;
            images.push(json!({"bufferView": views.len(), "mimeType": "image/png"}));
            views.push(json!({"buffer": 0, "byteOffset": start, "byteLength": len}));
        }
        let nodes: Vec<Value> = self
            .nodes
            .iter()
            .map(|n| {
                let mut json = json!({});
                if let Some(name) = &n.name {
                    json["name"] = json!(name);
                }
                if let Some(m) = n.mesh {
                    json["mesh"] = json!(m);
                }
                if let Some(c) = n.camera {
                    json["camera"] = json!(c);
                }
                if let Some(l) = n.light {
                    json["extensions"] = json!({"KHR_lights_punctual": {"light": l}});
                }
                if n.matrix != Mat4::IDENTITY {
                    json["matrix"] = nums(&n.matrix.to_cols_array());
                }
                if !n.children.is_empty() {
                    json["children"] = json!(n.children);
                }
                json
            })
            .collect();
        let roots: Vec<usize> = (0..self.nodes.len())
            .filter(|&i| !self.has_parent[i])
            .collect();
        let mut buffer = json!({ "byteLength": bin.len() });
        if let Some(uri) = buffer_uri {
            buffer["uri"] = json!(uri);
        }
        let mut root = json!({
            "asset": {"version": "2.0", "generator": "restir-scene generate.rs"},
            "scene": 0,
            "scenes": [{"nodes": roots}],
            "nodes": nodes,
        });
        let mut set = |key: &str, list: Vec<Value>| {
            if !list.is_empty() {
                root[key] = Value::Array(list);
            }
        };
        set("meshes", self.meshes.clone());
        set("materials", self.materials.clone());
        set("accessors", accessors);
        set("bufferViews", views);
        set(
            "buffers",
            if bin.is_empty() { vec![] } else { vec![buffer] },
        );
        let textures = (0..images.len()).map(|i| json!({ "source": i })).collect();
        set("images", images);
        set("textures", textures);
        set("cameras", self.cameras.clone());
        let mut used = Vec::new();
        if !self.lights.is_empty() {
            used.push("KHR_lights_punctual");
            root["extensions"] = json!({"KHR_lights_punctual": {"lights": self.lights}});
        }
        if self.uses_emissive_strength {
            used.push("KHR_materials_emissive_strength");
        }
        if self.uses_specular {
            used.push("KHR_materials_specular");
        }
        if !used.is_empty() {
            root["extensionsUsed"] = json!(used);
        }
        (root, bin)
    }

    /// A self-contained .gltf: the buffer is a base64 data: URI.
    pub fn to_gltf_embedded(&self) -> String {
        let (probe, bin) = self.document(None);
        if bin.is_empty() {
            return to_json_text(&probe);
        }
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        );
        to_json_text(&self.document(Some(uri)).0)
    }

    /// A .gltf referring to the external buffer file `bin_name` (percent-encoded into the
    /// uri, so any file name works), and that file's bytes.
    pub fn to_gltf_with_bin(&self, bin_name: &str) -> (String, Vec<u8>) {
        let (json, bin) = self.document(Some(percent_encode(bin_name)));
        (to_json_text(&json), bin)
    }

    /// A binary glTF: header, JSON chunk (space-padded), BIN chunk (zero-padded).
    pub fn to_glb(&self) -> Vec<u8> {
        let (json, mut bin) = self.document(None);
        let mut json = serde_json::to_vec(&json).expect("a JSON value always serialises");
        while json.len() % 4 != 0 {
            json.push(b' ');
        }
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
        let total = 12 + 8 + json.len() + bin_chunk;
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        if !bin.is_empty() {
            out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&bin);
        }
        out
    }
}

/// RFC 3986 percent-encoding of everything but unreserved characters and '/'.
fn percent_encode(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Compact JSON with a trailing newline (files are one line: small and diff-stable).
fn to_json_text(json: &Value) -> String {
    let mut text = serde_json::to_string(json).expect("a JSON value always serialises");
    text.push('\n');
    text
}

/// Two counter-clockwise triangles over corners 0-1-2-3.
pub const QUAD_INDICES: [u32; 6] = [0, 1, 2, 0, 2, 3];

const CUBE_POSITIONS: [Vec3; 8] = [
    Vec3::new(-0.5, -0.5, -0.5),
    Vec3::new(0.5, -0.5, -0.5),
    Vec3::new(0.5, 0.5, -0.5),
    Vec3::new(-0.5, 0.5, -0.5),
    Vec3::new(-0.5, -0.5, 0.5),
    Vec3::new(0.5, -0.5, 0.5),
    Vec3::new(0.5, 0.5, 0.5),
    Vec3::new(-0.5, 0.5, 0.5),
];

/// Outward-facing (counter-clockwise seen from outside) faces of [`CUBE_POSITIONS`].
const CUBE_INDICES: [u32; 36] = [
    4, 5, 6, 4, 6, 7, // +z
    1, 0, 3, 1, 3, 2, // -z
    5, 1, 2, 5, 2, 6, // +x
    0, 4, 7, 0, 7, 3, // -x
    7, 6, 2, 7, 2, 3, // +y
    0, 1, 5, 0, 5, 4, // -y
];

/// Which emitter set [`cornell_box`] hangs under the ceiling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CornellLights {
    /// The classic 13 x 10.5 cm light.
    One,
    /// A 2 x 2 grid of coloured 8 cm quads.
    Four,
    /// 13 coloured 6 cm quads on the even cells of a 5 x 5 checkerboard (8 cm cells).
    Thirteen,
}

/// Cornell box side (the classic 555-unit box, in metres: 0.555 m).
pub const CORNELL_SIZE: f32 = 0.555;
/// Luminance of the classic single light's radiance; the 4- and 13-light boxes emit the same
/// total luminance power (their lights are dimmer per unit area), so all three are exposed
/// alike. With it the walls' direct radiance is about 0.2-0.8 (tested).
pub const CORNELL_LIGHT_LUMINANCE: f32 = 48.0;

/// Classic Cornell reflectances (as in the widely used Mitsuba/Bitterli versions of the box).
const CORNELL_WHITE: Vec3 = Vec3::new(0.725, 0.71, 0.68);
const CORNELL_RED: Vec3 = Vec3::new(0.63, 0.065, 0.05);
const CORNELL_GREEN: Vec3 = Vec3::new(0.14, 0.45, 0.091);
/// The classic light's warm white (normalised to maximum 1).
const CORNELL_LIGHT_COLOR: Vec3 = Vec3::new(1.0, 0.8, 0.55);

/// The Cornell box, in metres: x in [-0.2775, 0.2775] (red wall at -x, on the left; green at
/// +x), y in [0, 0.555] (floor to ceiling), z in [-0.2775, 0.2775] (back wall at -z, open at
/// +z). The classic data's blocks (165 mm short cube, 165 x 330 x 165 mm tall block, turned
/// -16.6 and +17 degrees about +y) at their classic places, mapped by x' = (278 - x) / 1000,
/// z' = (279.6 - z) / 1000 (a half turn about y, so the handedness is kept). Walls and blocks
/// are one-sided pure-Lambert reflectors facing the inside; the emitters are one-sided quads
/// 1 mm under the ceiling facing down. Camera: the classic one, 0.8 m in front of the opening
/// at mid-height, looking along -z, yfov 39.3 degrees.
pub fn cornell_box(lights: CornellLights) -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let h = 0.5 * CORNELL_SIZE;
    let top = CORNELL_SIZE;
    let white = b.material(&MaterialDesc::diffuse("white", CORNELL_WHITE));
    let red = b.material(&MaterialDesc::diffuse("red", CORNELL_RED));
    let green = b.material(&MaterialDesc::diffuse("green", CORNELL_GREEN));
    let v = Vec3::new;
    // Each quad counter-clockwise as seen from inside the box.
    b.quad(
        "floor",
        [v(-h, 0.0, h), v(h, 0.0, h), v(h, 0.0, -h), v(-h, 0.0, -h)],
        white,
    );
    b.quad(
        "ceiling",
        [v(-h, top, -h), v(h, top, -h), v(h, top, h), v(-h, top, h)],
        white,
    );
    b.quad(
        "back_wall",
        [v(-h, 0.0, -h), v(h, 0.0, -h), v(h, top, -h), v(-h, top, -h)],
        white,
    );
    b.quad(
        "left_wall_red",
        [v(-h, 0.0, h), v(-h, 0.0, -h), v(-h, top, -h), v(-h, top, h)],
        red,
    );
    b.quad(
        "right_wall_green",
        [v(h, 0.0, -h), v(h, 0.0, h), v(h, top, h), v(h, top, -h)],
        green,
    );
    let block = |size: Vec3, centre: Vec3, degrees: f32| {
        Mat4::from_scale_rotation_translation(
            size,
            Quat::from_rotation_y(degrees.to_radians()),
            centre,
        )
    };
    b.cuboid(
        "short_block",
        block(v(0.165, 0.165, 0.165), v(0.0925, 0.0825, 0.1106), -16.6),
        white,
    );
    b.cuboid(
        "tall_block",
        block(v(0.165, 0.33, 0.165), v(-0.0905, 0.165, -0.0717), 17.0),
        white,
    );

    // Emitters: (centre x, centre z, side x, side z, colour).
    let y = top - 0.001;
    let mut emitters: Vec<(f32, f32, f32, f32, Vec3)> = Vec::new();
    match lights {
        CornellLights::One => emitters.push((0.0, 0.0, 0.13, 0.105, CORNELL_LIGHT_COLOR)),
        CornellLights::Four => {
            let colours = [
                v(1.0, 0.75, 0.45),
                v(0.5, 0.7, 1.0),
                v(1.0, 0.5, 0.75),
                v(0.6, 1.0, 0.6),
            ];
            for (k, colour) in colours.into_iter().enumerate() {
                let (i, j) = ((k % 2) as f32, (k / 2) as f32);
                emitters.push((-0.1 + 0.2 * i, -0.1 + 0.2 * j, 0.08, 0.08, colour));
            }
        }
        CornellLights::Thirteen => {
            let mut k = 0;
            for j in 0..5 {
                for i in 0..5 {
                    if (i + j) % 2 != 0 {
                        continue;
                    }
                    let colour = hue(k as f32 / 13.0, 0.6);
                    let (x, z) = (-0.16 + 0.08 * i as f32, -0.16 + 0.08 * j as f32);
                    emitters.push((x, z, 0.06, 0.06, colour));
                    k += 1;
                }
            }
        }
    }
    // Same total luminance power as the classic light: sum A_i Y(L_i) = A_0 * 48.
    let classic_power = 0.13 * 0.105 * CORNELL_LIGHT_LUMINANCE;
    let total_area: f32 = emitters.iter().map(|e| e.2 * e.3).sum();
    let per_area = classic_power / total_area;
    let lights_n = emitters.len();
    for (k, (x, z, sx, sz, colour)) in emitters.into_iter().enumerate() {
        let radiance = colour * (per_area / luminance(colour));
        let name = if lights_n == 1 {
            "light".to_string()
        } else {
            format!("light_{k}")
        };
        let m = b.material(&MaterialDesc::emitter(&name, radiance, v(0.78, 0.78, 0.78)));
        let (hx, hz) = (0.5 * sx, 0.5 * sz);
        // Counter-clockwise seen from below: the front faces down (-y).
        b.quad(
            &name,
            [
                v(x - hx, y, z - hz),
                v(x + hx, y, z - hz),
                v(x + hx, y, z + hz),
                v(x - hx, y, z + hz),
            ],
            m,
        );
    }
    b.camera(
        39.3f32.to_radians(),
        Mat4::from_translation(v(0.0, 0.2775, h + 0.8)),
    );
    b
}

/// A saturated-ish colour of hue `t` in [0, 1) (HSV with value 1, saturation `s`).
fn hue(t: f32, s: f32) -> Vec3 {
    let h = (t.fract() * 6.0).max(0.0);
    let c = s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    Vec3::new(r, g, b) + Vec3::splat(1.0 - s)
}

/// Number of emissive quads of [`many_lights_stage`].
pub const STAGE_LIGHTS: usize = 400;

/// A many-lights test scene: a 12 x 8 m floor and an 8 m high back wall (z = -4), boxes and
/// pillars on the floor, and [`STAGE_LIGHTS`] one-sided emissive quads (10-30 cm) of varied
/// hue and a power spread over 1.5 decades: 90% hang at 6-7.5 m facing down, 10% sit 1 cm
/// in front of the back wall at 6-7.5 m facing +z, all above the camera's view. All drawn deterministically from `Pcg32::new(2024)`.
/// Camera at (0, 2.2, 9) looking at (0, 1, 0), yfov 45 degrees. Radiances are set so the
/// floor's direct radiance is about 0.2-1 (tested).
pub fn many_lights_stage() -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let v = Vec3::new;
    let floor_m = b.material(&MaterialDesc::diffuse("floor", v(0.6, 0.6, 0.6)));
    let wall_m = b.material(&MaterialDesc::diffuse("wall", v(0.5, 0.55, 0.6)));
    let box_m = b.material(&MaterialDesc::diffuse("box", v(0.7, 0.45, 0.3)));
    let pillar_m = b.material(&MaterialDesc::diffuse("pillar", v(0.75, 0.75, 0.7)));
    // The emitters hang above the camera's frustum (6 to 7.5 m; the frustum's top edge stays
    // under 5.7 m over the whole stage), as in the founding document's many-lights scene: the
    // image shows what they light, not the emitters themselves, whose pixel-edge noise no light
    // sampler could reduce.
    let (hx, depth, wall_h) = (6.0, 4.0, 8.0);
    b.quad(
        "floor",
        [
            v(-hx, 0.0, depth),
            v(hx, 0.0, depth),
            v(hx, 0.0, -depth),
            v(-hx, 0.0, -depth),
        ],
        floor_m,
    );
    b.quad(
        "back_wall",
        [
            v(-hx, 0.0, -depth),
            v(hx, 0.0, -depth),
            v(hx, wall_h, -depth),
            v(-hx, wall_h, -depth),
        ],
        wall_m,
    );
    let mut rng = Pcg32::new(2024);
    let mut uniform = |lo: f32, hi: f32| lo + (hi - lo) * rng.next_f32();
    for k in 0..8 {
        let size = v(uniform(0.4, 1.2), uniform(0.3, 1.0), uniform(0.4, 1.2));
        let centre = v(uniform(-5.0, 5.0), 0.5 * size.y, uniform(-3.0, 3.0));
        let transform = Mat4::from_scale_rotation_translation(
            size,
            Quat::from_rotation_y(uniform(0.0, std::f32::consts::PI)),
            centre,
        );
        b.cuboid(&format!("box_{k}"), transform, box_m);
    }
    for k in 0..6 {
        let x = -5.0 + 2.0 * k as f32;
        let transform = Mat4::from_scale_rotation_translation(
            v(0.3, 3.0, 0.3),
            Quat::IDENTITY,
            v(x, 1.5, -3.0),
        );
        b.cuboid(&format!("pillar_{k}"), transform, pillar_m);
    }
    // All emitters in one mesh (one primitive each, sharing the quad index list).
    let mut quads: Vec<([Vec3; 4], u32)> = Vec::with_capacity(STAGE_LIGHTS);
    for k in 0..STAGE_LIGHTS {
        let (sx, sz) = (uniform(0.1, 0.3), uniform(0.1, 0.3));
        let colour = hue(uniform(0.0, 1.0), uniform(0.2, 0.9));
        // Log-uniform luminance in [1, 30] (power per area varies 30x, area 9x).
        let y_lum = 30f32.powf(uniform(0.0, 1.0));
        let radiance = colour * (y_lum * STAGE_RADIANCE_SCALE / luminance(colour));
        let m = b.material(&MaterialDesc::emitter(
            &format!("emitter_{k}"),
            radiance,
            v(0.5, 0.5, 0.5),
        ));
        let corners = if k % 10 != 9 {
            let (x, y, z) = (uniform(-5.5, 5.5), uniform(6.0, 7.5), uniform(-3.5, 3.5));
            let (a, c) = (0.5 * sx, 0.5 * sz);
            // Counter-clockwise seen from below: faces down.
            [
                v(x - a, y, z - c),
                v(x + a, y, z - c),
                v(x + a, y, z + c),
                v(x - a, y, z + c),
            ]
        } else {
            let (x, y, z) = (uniform(-5.5, 5.5), uniform(6.0, 7.5), -depth + 0.01);
            let (a, c) = (0.5 * sx, 0.5 * sz);
            // Counter-clockwise seen from +z: faces the stage.
            [
                v(x - a, y - c, z),
                v(x + a, y - c, z),
                v(x + a, y + c, z),
                v(x - a, y + c, z),
            ]
        };
        quads.push((corners, m));
    }
    let primitives: Vec<PrimitiveDesc> = quads
        .iter()
        .map(|(corners, m)| PrimitiveDesc::triangles(corners, &QUAD_INDICES, *m))
        .collect();
    let lights = b.mesh_with(Some("emitters"), &primitives);
    b.node(Some("emitters"), Some(lights), Mat4::IDENTITY);
    let eye = v(0.0, 2.2, 9.0);
    let camera = look_at(eye, v(0.0, 1.0, 0.0), Vec3::Y);
    b.camera(45f32.to_radians(), camera);
    b
}

/// The camera-to-world transform of a camera at `eye` looking at `target` (-Z forward) with
/// +Y as close to `up` as possible.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let z = (eye - target).normalize();
    let x = up.cross(z).normalize();
    let y = z.cross(x);
    Mat4::from_cols(x.extend(0.0), y.extend(0.0), z.extend(0.0), eye.extend(1.0))
}

/// Scale of the stage emitters' radiance (luminance in [1, 30] x this).
const STAGE_RADIANCE_SCALE: f32 = 2.0;

/// The bundled assets: (file name, .gltf text with the buffer embedded).
pub fn bundled_assets() -> Vec<(&'static str, String)> {
    vec![
        (
            "cornell-box.gltf",
            cornell_box(CornellLights::One).to_gltf_embedded(),
        ),
        (
            "cornell-box-4.gltf",
            cornell_box(CornellLights::Four).to_gltf_embedded(),
        ),
        (
            "cornell-box-13.gltf",
            cornell_box(CornellLights::Thirteen).to_gltf_embedded(),
        ),
        ("many-lights.gltf", many_lights_stage().to_gltf_embedded()),
    ]
}

/// Writes [`bundled_assets`] into `dir` (created if needed), each atomically (a temporary
/// file in the same folder, then a rename), and returns the paths written.
pub fn write_bundled_assets(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    for (name, text) in bundled_assets() {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
        let result = (|| {
            let mut file = std::fs::File::create(&tmp)?;
            file.write_all(text.as_bytes())?;
            file.sync_all()?;
            std::fs::rename(&tmp, &path)
        })();
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
        written.push(path);
    }
    Ok(written)
}
