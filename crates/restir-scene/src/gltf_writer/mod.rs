//! A small glTF 2.0 writer, for the bundled scenes of [`crate::generate`] and for tests.
//!
//! It keeps files small: f32 positions, u16 indices where they fit (else u32), no
//! normals for flat geometry (the loader uses the geometric normal), one bufferView per kind
//! of data, identical index lists shared, numbers printed in their shortest f32 form.

mod animation;
mod desc;
mod nodes;
mod output;

use std::collections::HashMap;

use glam::{Mat4, Vec2, Vec3, Vec4};
use serde_json::{json, Map, Value};

pub use animation::{AnimatedProperty, ChannelDesc};
pub use desc::{MaterialDesc, PrimitiveDesc, PrimitiveMode};

use crate::scene::AlphaMode;

/// The bufferViews the builder writes, one per kind of data, in this order in the buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Section {
    Vec3F32,
    Vec2F32,
    Vec4F32,
    IndicesU16,
    IndicesU32,
    Images,
    /// Animation samplers' keyframe times and values (no byteStride, no target).
    Animation,
}
const SECTIONS: [Section; 7] = [
    Section::Vec3F32,
    Section::Vec2F32,
    Section::Vec4F32,
    Section::IndicesU16,
    Section::IndicesU32,
    Section::Images,
    Section::Animation,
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
    /// Translation, rotation, scale: written instead of `matrix` when set (an animated node
    /// must have them).
    trs: Option<(Vec3, glam::Quat, Vec3)>,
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
    animations: Vec<Value>,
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

    fn vec4_accessor(&mut self, values: &[Vec4]) -> u32 {
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|v| v.to_array())
            .flat_map(f32::to_le_bytes)
            .collect();
        let json = json!({"componentType": 5126, "count": values.len(), "type": "VEC4"});
        self.accessor(Section::Vec4F32, &bytes, json)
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
        if let Some(t) = m.metallic_roughness_texture {
            pbr["metallicRoughnessTexture"] = json!({ "index": t });
        }
        let mut json = json!({ "pbrMetallicRoughness": pbr });
        if let Some(t) = m.normal_texture {
            json["normalTexture"] = json!({ "index": t });
            if m.normal_scale != 1.0 {
                json["normalTexture"]["scale"] = num(m.normal_scale);
            }
        }
        match m.alpha_mode {
            AlphaMode::Opaque => {}
            AlphaMode::Mask => json["alphaMode"] = json!("MASK"),
            AlphaMode::Blend => json["alphaMode"] = json!("BLEND"),
        }
        if let Some(cutoff) = m.alpha_cutoff {
            json["alphaCutoff"] = num(cutoff);
        }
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
            if let Some(uv) = p.uvs1 {
                attributes.insert("TEXCOORD_1".into(), json!(self.vec2_accessor(uv)));
            }
            if let Some(t) = p.tangents {
                attributes.insert("TANGENT".into(), json!(self.vec4_accessor(t)));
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

    /// One mesh per material of `materials`, all drawing the same vertex and index data
    /// (written once: the meshes share their accessors) with the attributes, indices and mode
    /// of `primitive` (its `material` is ignored). Returns the meshes, in `materials` order.
    pub fn mesh_variants(
        &mut self,
        name: &str,
        primitive: &PrimitiveDesc,
        materials: &[u32],
    ) -> Vec<u32> {
        let Some(&first) = materials.first() else {
            return Vec::new();
        };
        let first_mesh = self.mesh_with(
            Some(name),
            &[PrimitiveDesc {
                material: Some(first),
                ..*primitive
            }],
        );
        let template = self.meshes[first_mesh as usize].clone();
        let mut meshes = vec![first_mesh];
        for &m in &materials[1..] {
            let mut mesh = template.clone();
            mesh["primitives"][0]["material"] = json!(m);
            self.meshes.push(mesh);
            meshes.push(self.meshes.len() as u32 - 1);
        }
        meshes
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
