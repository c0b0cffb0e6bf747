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
