//! `#[repr(C)]` Pod twins of the WGSL structs in `shaders/lib/types.wgsl`.
//!
//! Sizes are asserted at compile time; member offsets are checked against naga's reflection of
//! the composed WGSL in this module's tests, so a layout never lives in a comment.

use bytemuck::{Pod, Zeroable};

pub use restir_bvh::{GpuBvhNode as BvhNode, GpuCwbvhNode as CwbvhNode};

macro_rules! assert_size {
    ($t:ty, $n:expr) => {
        const _: () = assert!(std::mem::size_of::<$t>() == $n);
    };
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Triangle {
    pub p0: [f32; 3],
    /// Material index (bit pattern of `p0.w` in WGSL).
    pub material: u32,
    pub p1: [f32; 4],
    pub p2: [f32; 4],
}
assert_size!(Triangle, 48);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TriangleAttributes {
    pub n0: [f32; 4],
    pub n1: [f32; 4],
    pub n2: [f32; 4],
    pub uv01: [f32; 4],
    pub uv2: [f32; 4],
}
assert_size!(TriangleAttributes, 80);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureSlot {
    /// u' = row0.xyz . (u, v, 1); w: bits of the texture index, NO_TEXTURE for none.
    pub row0: [f32; 4],
    /// v' = row1.xyz . (u, v, 1); w: bits of the UV set (0 or 1).
    pub row1: [f32; 4],
}
assert_size!(TextureSlot, 32);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Material {
    pub base_color: [f32; 4],
    /// Linear radiance; w = normalTexture.scale.
    pub emission: [f32; 4],
    /// (metallicFactor, roughnessFactor, specularFactor, alphaCutoff).
    pub pbr: [f32; 4],
    pub base_color_texture: TextureSlot,
    pub emissive_texture: TextureSlot,
    pub metallic_roughness_texture: TextureSlot,
    pub normal_texture: TextureSlot,
    pub flags: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}
assert_size!(Material, 192);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureInfo {
    pub offset: u32,
    pub width: u32,
    pub height: u32,
    /// Mip levels, stored one after the other from `offset`, each half the last (rounded
    /// down, at least 1).
    pub levels: u32,
}
assert_size!(TextureInfo, 16);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Light {
    pub kind: u32,
    pub triangle: u32,
    pub pmf: f32,
    /// A triangle's emissive texture, `NO_TEXTURE` otherwise.
    pub emissive_texture: u32,
    /// xyz position, w = cos(inner cone); a triangle's p0, w = Le.r.
    pub position: [f32; 4],
    /// xyz direction of travel, w = cos(outer cone); a triangle's p1, w = Le.g.
    pub direction: [f32; 4],
    /// Intensity or irradiance; a triangle's p2, w = Le.b.
    pub intensity: [f32; 4],
}
assert_size!(Light, 64);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct AliasEntry {
    pub prob: f32,
    pub alias_index: u32,
}
assert_size!(AliasEntry, 8);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FrameUniforms {
    /// xyz, w = tan(yfov / 2).
    pub camera_position: [f32; 4],
    /// xyz, w = width / height.
    pub camera_right: [f32; 4],
    pub camera_up: [f32; 4],
    pub camera_forward: [f32; 4],
    pub width: u32,
    pub height: u32,
    pub iteration: u32,
    pub seed: u32,
    pub light_count: u32,
    pub candidates: u32,
    pub neighbors: u32,
    pub bsdf_candidates: u32,
    pub radius: f32,
    pub m_cap: f32,
    /// Path vertices that scatter (1: direct light only).
    pub max_depth: u32,
    pub scene_scale: f32,
    /// The full image the frame holds a tile of: the tile's top-left pixel (x, y) in it, and
    /// its width and height.
    pub image: [u32; 4],
    /// The light-table index of the environment light, `NO_LIGHT` for none.
    pub environment_light: u32,
    /// The first path vertex at which Russian roulette may end a path.
    pub rr_start: u32,
    /// 1 where the frame reuses the previous frame's reservoirs (temporal_reuse runs).
    pub temporal: u32,
    pub _pad3: u32,
    /// The previous frame's camera, as `camera_*` (temporal_reuse back-projects into it).
    pub previous_camera_position: [f32; 4],
    pub previous_camera_right: [f32; 4],
    pub previous_camera_up: [f32; 4],
    pub previous_camera_forward: [f32; 4],
}
assert_size!(FrameUniforms, 208);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
/// A G-buffer entry (`PackedSurface` in WGSL; the passes unpack it into a `Surface`).
pub struct PackedSurface {
    pub position_x: f32,
    pub position_y: f32,
    pub position_z: f32,
    /// `NO_HIT` where the camera ray escaped.
    pub material: u32,
    /// Octahedral, `pack2x16snorm`.
    pub normal: u32,
    pub geometric_normal: u32,
    /// `pack2x16unorm(albedo.r, albedo.g)`.
    pub albedo_rg: u32,
    /// `pack2x16unorm(albedo.b, roughness)`.
    pub albedo_b_roughness: u32,
    /// `pack2x16unorm(metallic, specularFactor)`.
    pub metal_spec: u32,
}
assert_size!(PackedSurface, 36);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Accumulator {
    pub mean: [f32; 4],
    pub m2: [f32; 4],
    pub albedo_depth: [f32; 4],
    pub normal: [f32; 4],
}
assert_size!(Accumulator, 64);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Status {
    pub stack_overflows: u32,
    pub closest_rays: u32,
    pub shadow_rays: u32,
    pub _pad: u32,
}
assert_size!(Status, 16);

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Reservoir {
    pub light: u32,
    pub u: f32,
    pub v: f32,
    pub w_sum: f32,
    pub m: f32,
    pub big_w: f32,
    pub p_hat: f32,
    pub _pad1: u32,
}
assert_size!(Reservoir, 32);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LightTileSample {
    pub light: u32,
    pub u: f32,
    pub v: f32,
    pub pdf: f32,
    pub position: [f32; 4],
    pub normal: [f32; 4],
    pub emission: [f32; 4],
}
assert_size!(LightTileSample, 64);

/// An interior node of the light BVH (crate::light_bvh): its lights' bounds and its two
/// children (`LIGHT_BVH_LEAF` | light index, or a node index).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LightBvhNode {
    pub lo: [f32; 3],
    pub phi: f32,
    pub hi: [f32; 3],
    pub cos_theta_o: f32,
    pub w: [f32; 3],
    pub cos_theta_e: f32,
    pub children: [u32; 2],
    pub _pad: [u32; 2],
}
assert_size!(LightBvhNode, 64);

/// A path of the wavefront path tracer between its passes (`PathState` in WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PathState {
    pub origin: [f32; 3],
    pub pixel: u32,
    pub direction: [f32; 3],
    pub pdf: f32,
    pub throughput: [f32; 3],
    pub hit_t: f32,
    pub hit_triangle: u32,
    pub hit_u: f32,
    pub hit_v: f32,
    pub _pad: u32,
}
assert_size!(PathState, 64);

/// A shadow ray of the path tracer and what it carries if unoccluded (`ShadowRay` in WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShadowRay {
    pub origin: [f32; 3],
    pub pixel: u32,
    pub direction: [f32; 3],
    pub distance: f32,
    pub contribution: [f32; 3],
    pub _pad: u32,
}
assert_size!(ShadowRay, 48);

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PassUniforms {
    pub pass_index: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}
assert_size!(PassUniforms, 16);

#[cfg(test)]
mod tests {
    use std::mem::offset_of;

    use super::*;
    use crate::shaders;

    /// Member offsets of WGSL struct `name` in the composed `types` module.
    fn wgsl_offsets(module: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
        let (_, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL struct {name}"));
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => (
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap(), m.offset))
                    .collect(),
                *span,
            ),
            _ => panic!("{name} is not a struct"),
        }
    }

    macro_rules! check_layout {
        ($module:expr, $wgsl:literal, $rust:ty, [$($member:literal => $field:ident),* $(,)?]) => {{
            let (offsets, span) = wgsl_offsets($module, $wgsl);
            assert_eq!(span as usize, std::mem::size_of::<$rust>(), "size of {}", $wgsl);
            let expected: Vec<(String, u32)> = vec![$(($member.to_string(), offset_of!($rust, $field) as u32)),*];
            assert_eq!(offsets, expected, "member offsets of {}", $wgsl);
        }};
    }

    #[test]
    fn rust_structs_match_wgsl_layout() {
        let wgsl = shaders::compose_source("types", "#import types\n").unwrap();
        let (module, _) = shaders::validate("types", &wgsl).unwrap();
        let m = &module;
        check_layout!(m, "Triangle", Triangle, ["p0" => p0, "p1" => p1, "p2" => p2]);
        check_layout!(m, "TriangleAttributes", TriangleAttributes,
            ["n0" => n0, "n1" => n1, "n2" => n2, "uv01" => uv01, "uv2" => uv2]);
        check_layout!(m, "BvhNode", BvhNode,
            ["aabb_min" => aabb_min, "first" => first, "aabb_max" => aabb_max, "count" => count]);
        check_layout!(m, "CwbvhNode", CwbvhNode, [
            "origin" => origin, "exponents_imask" => exponents_imask, "child_base" => child_base,
            "primitive_base" => primitive_base, "child_meta" => child_meta,
            "x" => x, "y" => y, "z" => z]);
        check_layout!(m, "Material", Material, [
            "base_color" => base_color, "emission" => emission, "pbr" => pbr,
            "base_color_texture" => base_color_texture, "emissive_texture" => emissive_texture,
            "metallic_roughness_texture" => metallic_roughness_texture,
            "normal_texture" => normal_texture, "flags" => flags, "_pad0" => _pad0,
            "_pad1" => _pad1, "_pad2" => _pad2]);
        check_layout!(m, "TextureSlot", TextureSlot, ["row0" => row0, "row1" => row1]);
        check_layout!(m, "TextureInfo", TextureInfo,
            ["offset" => offset, "width" => width, "height" => height, "levels" => levels]);
        check_layout!(m, "Light", Light, [
            "kind" => kind, "triangle" => triangle, "pmf" => pmf,
            "emissive_texture" => emissive_texture,
            "position" => position, "direction" => direction, "intensity" => intensity]);
        check_layout!(m, "AliasEntry", AliasEntry, ["prob" => prob, "alias_index" => alias_index]);
        check_layout!(m, "FrameUniforms", FrameUniforms, [
            "camera_position" => camera_position, "camera_right" => camera_right,
            "camera_up" => camera_up, "camera_forward" => camera_forward,
            "width" => width, "height" => height, "iteration" => iteration, "seed" => seed,
            "light_count" => light_count, "candidates" => candidates, "neighbors" => neighbors,
            "bsdf_candidates" => bsdf_candidates, "radius" => radius, "m_cap" => m_cap,
            "max_depth" => max_depth, "scene_scale" => scene_scale, "image" => image,
            "environment_light" => environment_light, "rr_start" => rr_start,
            "temporal" => temporal, "_pad3" => _pad3,
            "previous_camera_position" => previous_camera_position,
            "previous_camera_right" => previous_camera_right,
            "previous_camera_up" => previous_camera_up,
            "previous_camera_forward" => previous_camera_forward]);
        check_layout!(m, "PackedSurface", PackedSurface, [
            "position_x" => position_x, "position_y" => position_y, "position_z" => position_z,
            "material" => material, "normal" => normal, "geometric_normal" => geometric_normal,
            "albedo_rg" => albedo_rg, "albedo_b_roughness" => albedo_b_roughness,
            "metal_spec" => metal_spec]);
        check_layout!(m, "Accumulator", Accumulator,
            ["mean" => mean, "m2" => m2, "albedo_depth" => albedo_depth, "normal" => normal]);
        check_layout!(m, "Status", Status, [
            "stack_overflows" => stack_overflows, "closest_rays" => closest_rays,
            "shadow_rays" => shadow_rays, "_pad" => _pad]);
        check_layout!(m, "Reservoir", Reservoir, [
            "light" => light, "u" => u, "v" => v, "w_sum" => w_sum, "m" => m, "big_w" => big_w,
            "p_hat" => p_hat, "_pad1" => _pad1]);
        check_layout!(m, "LightTileSample", LightTileSample, [
            "light" => light, "u" => u, "v" => v, "pdf" => pdf, "position" => position,
            "normal" => normal, "emission" => emission]);
        check_layout!(m, "LightBvhNode", LightBvhNode, [
            "lo" => lo, "phi" => phi, "hi" => hi, "cos_theta_o" => cos_theta_o, "w" => w,
            "cos_theta_e" => cos_theta_e, "children" => children, "_pad" => _pad]);
        check_layout!(m, "PathState", PathState, [
            "origin" => origin, "pixel" => pixel, "direction" => direction, "pdf" => pdf,
            "throughput" => throughput, "hit_t" => hit_t, "hit_triangle" => hit_triangle,
            "hit_u" => hit_u, "hit_v" => hit_v, "_pad" => _pad]);
        check_layout!(m, "ShadowRay", ShadowRay, [
            "origin" => origin, "pixel" => pixel, "direction" => direction,
            "distance" => distance, "contribution" => contribution, "_pad" => _pad]);
        check_layout!(m, "PassUniforms", PassUniforms,
            ["pass_index" => pass_index, "_pad0" => _pad0, "_pad1" => _pad1, "_pad2" => _pad2]);
    }
}
