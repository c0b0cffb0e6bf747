//! What the builder is asked to write: materials and primitives.

use glam::{Vec2, Vec3, Vec4};

use crate::scene::AlphaMode;

/// A material as the builder writes it (glTF metallic-roughness + the two extensions restir
/// reads).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDesc {
    pub name: Option<String>,
    /// baseColorFactor (linear RGBA).
    pub base_color: Vec4,
    /// Index returned by [`GltfBuilder::texture_png`](super::GltfBuilder::texture_png).
    pub base_color_texture: Option<u32>,
    pub metallic: f32,
    pub roughness: f32,
    /// metallicRoughnessTexture (B = metalness, G = roughness).
    pub metallic_roughness_texture: Option<u32>,
    /// normalTexture.
    pub normal_texture: Option<u32>,
    /// normalTexture.scale (written only when not 1).
    pub normal_scale: f32,
    /// emissiveFactor; glTF wants each component in [0, 1], the strength carries the rest.
    pub emissive_factor: Vec3,
    /// KHR_materials_emissive_strength (written only when not 1).
    pub emissive_strength: f32,
    pub emissive_texture: Option<u32>,
    /// KHR_materials_specular specularFactor (written only when `Some`).
    pub specular_factor: Option<f32>,
    pub double_sided: bool,
    /// alphaMode (written only when not OPAQUE).
    pub alpha_mode: AlphaMode,
    /// alphaCutoff (written only when `Some`).
    pub alpha_cutoff: Option<f32>,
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
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            emissive_factor: Vec3::ZERO,
            emissive_strength: 1.0,
            emissive_texture: None,
            specular_factor: None,
            double_sided: false,
            alpha_mode: AlphaMode::Opaque,
            alpha_cutoff: None,
        }
    }
}

impl MaterialDesc {
    /// A pure Lambertian reflector of albedo `rgb`: metallic 0, specularFactor 0 (pure
    /// Lambert, docs/DESIGN.md, "Scene conventions"), one-sided.
    pub fn diffuse(name: &str, rgb: Vec3) -> Self {
        Self {
            name: Some(name.into()),
            base_color: rgb.extend(1.0),
            metallic: 0.0,
            specular_factor: Some(0.0),
            ..Self::default()
        }
    }

    /// A one-sided metallic-roughness material (not Lambert): base colour `rgb`, the given
    /// metallic and roughness factors, no KHR_materials_specular (specularFactor 1).
    pub fn metal_rough(name: &str, rgb: Vec3, metallic: f32, roughness: f32) -> Self {
        Self {
            name: Some(name.into()),
            base_color: rgb.extend(1.0),
            metallic,
            roughness,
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

/// One primitive for [`GltfBuilder::mesh_with`](super::GltfBuilder::mesh_with).
#[derive(Clone, Copy, Debug)]
pub struct PrimitiveDesc<'a> {
    pub positions: &'a [Vec3],
    pub normals: Option<&'a [Vec3]>,
    pub uvs: Option<&'a [Vec2]>,
    /// TEXCOORD_1.
    pub uvs1: Option<&'a [Vec2]>,
    /// TANGENT (xyz unit tangent, w = +-1 bitangent sign).
    pub tangents: Option<&'a [Vec4]>,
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
            uvs1: None,
            tangents: None,
            indices: Some(indices),
            material: Some(material),
            mode: PrimitiveMode::Triangles,
        }
    }
}
