// Group 0: the scene, read-only, uploaded once.
#import types

@group(0) @binding(0) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(1) var<storage, read> triangle_attributes: array<TriangleAttributes>;
@group(0) @binding(2) var<storage, read> bvh_nodes: array<BvhNode>;
@group(0) @binding(3) var<storage, read> materials: array<Material>;
@group(0) @binding(4) var<storage, read> lights: array<Light>;
@group(0) @binding(5) var<storage, read> alias_table: array<AliasEntry>;
@group(0) @binding(6) var<storage, read> texels: array<u32>;
@group(0) @binding(7) var<storage, read> texture_infos: array<TextureInfo>;
// The scene's BVH is one of the two layouts: only the traversal of that layout binds its nodes.
@group(0) @binding(8) var<storage, read> cwbvh_nodes: array<CwbvhNode>;
// Per triangle, three vertex tangents (xyz, w the bitangent sign), zero without a normal
// texture; one zero entry when no material has a normal texture.
@group(0) @binding(9) var<storage, read> triangle_tangents: array<vec4<f32>>;
// Per triangle, TEXCOORD_1 as two entries (u0, v0, u1, v1), (u2, v2, -, -); one zero entry
// when no texture reads TEXCOORD_1.
@group(0) @binding(10) var<storage, read> triangle_uv1: array<vec4<f32>>;
// The environment light (environment.wgsl): per texel RGB radiance and w its probability; the
// marginal CDF over rows, then each row's conditional CDF. One zero entry each without one.
@group(0) @binding(11) var<storage, read> environment_texels: array<vec4<f32>>;
@group(0) @binding(12) var<storage, read> environment_cdf: array<f32>;
// The light BVH (light_bvh.wgsl), one zero entry each unless lights are sampled from it:
// interior nodes, the root first.
@group(0) @binding(13) var<storage, read> light_bvh_nodes: array<LightBvhNode>;
// [0] = (root reference, number of infinite lights n_inf); [1 .. 1 + n_inf] the infinite
// lights' indices (x); [1 + n_inf + i] light i's bit trail (x the low 32 bits, y the high).
@group(0) @binding(14) var<storage, read> light_bvh_lights: array<vec2<u32>>;
