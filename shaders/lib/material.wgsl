// A material's textures at a point of a triangle: the texture slot's UV set (TEXCOORD_0 or
// TEXCOORD_1) and KHR_texture_transform, the level of detail of a ray cone, and the alpha test
// of the traversals (alpha mode MASK; BLEND is rendered as MASK at 0.5).
#import types
#import math
#import bindings_scene
#import texture

// Whether the pipeline is compiled for a scene with textures (SPEC_SCENE): a texture lookup
// behind a branch never taken still costs on lavapipe, so untextured scenes compile none.
fn scene_has_textures() -> bool {
    return (SPEC_SCENE & SCENE_TEXTURES) != 0u;
}

// Whether the traversals test alpha (the scene has alpha-masked materials).
fn scene_has_alpha_test() -> bool {
    return (SPEC_SCENE & SCENE_ALPHA_TEST) != 0u;
}

fn slot_texture(slot: TextureSlot) -> u32 {
    return bitcast<u32>(slot.row0.w);
}

// The raw UVs of set `uv_set` at the three vertices of triangle `index`.
fn triangle_uvs(index: u32, uv_set: u32) -> array<vec2<f32>, 3> {
    if uv_set == 1u {
        let a = triangle_uv1[2u * index];
        let b = triangle_uv1[2u * index + 1u];
        return array<vec2<f32>, 3>(a.xy, a.zw, b.xy);
    }
    let a = triangle_attributes[index];
    return array<vec2<f32>, 3>(a.uv01.xy, a.uv01.zw, a.uv2.xy);
}

fn slot_transform(slot: TextureSlot, uv: vec2<f32>) -> vec2<f32> {
    let p = vec3<f32>(uv, 1.0);
    return vec2<f32>(dot(slot.row0.xyz, p), dot(slot.row1.xyz, p));
}

// The slot's texture coordinates at barycentrics b of triangle `index`.
fn slot_uv(slot: TextureSlot, index: u32, b: vec3<f32>) -> vec2<f32> {
    let uvs = triangle_uvs(index, bitcast<u32>(slot.row1.w));
    return slot_transform(slot, b.x * uvs[0] + b.y * uvs[1] + b.z * uvs[2]);
}

// Half the log2 of the texel area per unit of world area of a triangle (raw UVs `uvs`) in the slot's
// coordinates (level 0 of its texture): the triangle's part of a ray cone's level of detail
// (Akenine-Moeller et al. 2021, "Improved Shader and Texture Level of Detail Using Ray Cones").
fn slot_lod_bias(slot: TextureSlot, uvs: array<vec2<f32>, 3>, world_area2: f32) -> f32 {
    let e1 = uvs[1] - uvs[0];
    let e2 = uvs[2] - uvs[0];
    // The transform scales areas by its determinant.
    let det = slot.row0.x * slot.row1.y - slot.row0.y * slot.row1.x;
    let info = texture_infos[slot_texture(slot)];
    let texel_area2 = abs((e1.x * e2.y - e1.y * e2.x) * det) * f32(info.width * info.height);
    return 0.5 * log2(max(texel_area2, 1e-30) / max(world_area2, 1e-30));
}

// The slot's texture at barycentrics b of triangle `index`; `cone_lod` is the ray cone's
// log2(width / |cos|) at the hit (-inf or less for the full-size level).
fn sample_slot(slot: TextureSlot, index: u32, b: vec3<f32>, world_area2: f32, cone_lod: f32, srgb: bool) -> vec4<f32> {
    // The triangle's UVs, read once for the footprint and the lookup.
    let uvs = triangle_uvs(index, bitcast<u32>(slot.row1.w));
    let lod = cone_lod + slot_lod_bias(slot, uvs, world_area2);
    let uv = slot_transform(slot, b.x * uvs[0] + b.y * uvs[1] + b.z * uvs[2]);
    return sample_texture_lod(slot_texture(slot), uv, lod, srgb);
}

// The alpha test: false when the hit (barycentrics of p1 and p2) of triangle `index` falls in
// a cut-out of its alpha-masked material (the base colour's alpha, factor times texture at
// full resolution, below the cutoff).
fn alpha_opaque(index: u32, bary: vec2<f32>) -> bool {
    if triangles[index].p1.w == 0.0 {
        return true;
    }
    let m = bitcast<u32>(triangles[index].p0.w);
    var alpha = materials[m].base_color.w;
    let slot = materials[m].base_color_texture;
    if slot_texture(slot) != NO_TEXTURE {
        let b = vec3<f32>(1.0 - bary.x - bary.y, bary.x, bary.y);
        alpha *= sample_texture_lod(slot_texture(slot), slot_uv(slot, index, b), 0.0, false).a;
    }
    return alpha >= materials[m].pbr.w;
}
