//! Serialisation: the document JSON and its buffer as .gltf (embedded or external buffer)
//! or .glb.

use std::collections::HashMap;

use base64::Engine as _;
use glam::Mat4;
use serde_json::{json, Value};

use super::{nums, GltfBuilder, Section, SECTIONS};

impl GltfBuilder {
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
                Section::Vec4F32 => (34962, Some(16)),
                Section::IndicesU16 | Section::IndicesU32 => (34963, None),
                Section::Animation => (0, None),
                Section::Images => {
                    // Images get one bufferView each, below.
                    images_start = bin.len();
                    bin.extend_from_slice(data);
                    continue;
                }
            };
            view_of.insert(section, views.len());
            let mut view = json!({"buffer": 0, "byteOffset": bin.len(),
                                  "byteLength": data.len()});
            if target != 0 {
                view["target"] = json!(target);
            }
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
                if let Some((t, r, s)) = n.trs {
                    json["translation"] = nums(&t.to_array());
                    json["rotation"] = nums(&r.to_array());
                    json["scale"] = nums(&s.to_array());
                } else if n.matrix != Mat4::IDENTITY {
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
        // The generator name predates this module; the committed assets carry it.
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
        set("animations", self.animations.clone());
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
