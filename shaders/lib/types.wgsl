// Storage and uniform structs shared by the passes. Each has a `#[repr(C)]` Pod twin in
// crates/restir-gpu/src/layout.rs; a CPU test reflects this file with naga and checks every
// member offset against `offset_of!`, so the two cannot drift apart. Shared constants
// (NO_LIGHT, LIGHT_*, BIAS_*, FLAG_*, limits) come from the generated prelude.

// One world-space triangle, front face counter-clockwise. p0.w holds the material index;
// p1.w is 1 when the material is alpha-masked (the traversal's alpha test), else 0.
struct Triangle {
    p0: vec4<f32>,
    p1: vec4<f32>,
    p2: vec4<f32>,
}

// Shading attributes of a triangle: vertex normals and TEXCOORD_0.
struct TriangleAttributes {
    n0: vec4<f32>,
    n1: vec4<f32>,
    n2: vec4<f32>,
    uv01: vec4<f32>,   // (u0, v0, u1, v1)
    uv2: vec4<f32>,    // (u2, v2, bits of the triangle's light index or NO_LIGHT, -)
}

// BVH2 node: inner when count == 0 (children at first and first + 1), else a leaf of `count`
// triangles starting at `first`.
struct BvhNode {
    aabb_min: vec3<f32>,
    first: u32,
    aabb_max: vec3<f32>,
    count: u32,
}

// CWBVH node (restir_bvh::GpuCwbvhNode, obvhs' CwBvhNode byte for byte). Byte k of a
// two-word pair is child k's; child boxes are (min lo, min hi, max lo, max hi) per axis.
struct CwbvhNode {
    origin: vec3<f32>,          // origin of the child-box grid
    exponents_imask: u32,       // bytes 0-2: cell size exponents; byte 3: inner-child mask
    child_base: u32,            // first child node
    primitive_base: u32,        // first triangle of the leaves
    child_meta: vec2<u32>,      // per child: 0 empty; inner 001 + slot+24; leaf unary count + offset
    x: vec4<u32>,
    y: vec4<u32>,
    z: vec4<u32>,
}

// A material's texture: which texture (NO_TEXTURE for none), which UV set, and the
// KHR_texture_transform as the rows of a 2x3 affine matrix.
struct TextureSlot {
    row0: vec4<f32>,            // u' = dot(row0.xyz, (u, v, 1)); w: bits of the texture index
    row1: vec4<f32>,            // v' = dot(row1.xyz, (u, v, 1)); w: bits of the UV set (0, 1)
}

struct Material {
    base_color: vec4<f32>,      // linear RGBA
    emission: vec4<f32>,        // linear radiance (emissiveFactor x strength), w: normal scale
    pbr: vec4<f32>,             // (metallicFactor, roughnessFactor, specularFactor, alphaCutoff)
    base_color_texture: TextureSlot,        // sRGB RGB, linear alpha
    emissive_texture: TextureSlot,          // sRGB
    metallic_roughness_texture: TextureSlot,// linear: G roughness, B metalness
    normal_texture: TextureSlot,            // linear tangent-space normal
    flags: u32,                 // MATERIAL_DOUBLE_SIDED | MATERIAL_ALPHA_MASK
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// An RGBA8 texture inside the `texels` array, with its mip levels after it.
struct TextureInfo {
    offset: u32,
    width: u32,
    height: u32,
    levels: u32,
}

// A light of the light table. An emissive triangle carries copies of its vertices and its
// material's emission, so that rebuilding a light sample reads this record alone (plus the
// texture of a textured emitter): on a CPU rasteriser every word a lane loads costs a scalar
// load, and the reuse passes rebuild a light point per input.
struct Light {
    kind: u32,
    triangle: u32,              // LIGHT_TRIANGLE: index into triangles
    pmf: f32,                   // probability the alias table picks this light
    emissive_texture: u32,      // LIGHT_TRIANGLE: its material's emissive texture or NO_TEXTURE
    position: vec4<f32>,        // point/spot position, w = cos(inner cone); triangle: p0, w = Le.r
    direction: vec4<f32>,       // spot/directional: direction of travel, w = cos(outer cone);
                                // triangle: p1, w = Le.g
    intensity: vec4<f32>,       // point/spot: radiant intensity; directional: irradiance;
                                // triangle: p2, w = Le.b
}

struct AliasEntry {
    prob: f32,
    alias_index: u32,
}

// Per-iteration constants. Written by the host before each iteration's submission.
struct FrameUniforms {
    camera_position: vec4<f32>,     // w = tan(yfov / 2)
    camera_right: vec4<f32>,        // w = width / height
    camera_up: vec4<f32>,
    camera_forward: vec4<f32>,
    width: u32,
    height: u32,
    iteration: u32,
    seed: u32,
    light_count: u32,
    candidates: u32,
    neighbors: u32,
    bsdf_candidates: u32,           // restir's BSDF-sampled candidates per pixel
    radius: f32,
    m_cap: f32,
    max_depth: u32,                 // path vertices that scatter (1: direct light only)
    scene_scale: f32,               // largest absolute coordinate, for ray offsets
    // The full image the frame's buffers hold a tile of: xy the tile's top-left pixel in it,
    // zw its width and height (width x height is the tile's own size).
    image: vec4<u32>,
    environment_light: u32,         // light-table index of the environment, NO_LIGHT for none
    rr_start: u32,                  // first path vertex Russian roulette may end a path at
    temporal: u32,                  // 1: temporal_reuse back-projects into the previous camera
    _pad3: u32,
    // The previous frame's camera, as camera_* above.
    previous_camera_position: vec4<f32>,
    previous_camera_right: vec4<f32>,
    previous_camera_up: vec4<f32>,
    previous_camera_forward: vec4<f32>,
}

// Each pipeline is compiled for one bias-correction mode SPEC_BIAS_MODE (a BIAS_* code) and
// one set SPEC_FLAGS of FLAG_* bits, constants of its generated prelude
// (restir_gpu::constants::Specialization): a branch on them costs nothing at run time, where a
// branch on a uniform would still cost on a SIMD CPU rasteriser that runs both sides masked.

// What the scene uses (SPEC_SCENE, restir_gpu::constants::SCENE_*): without a bit the code of
// that feature is compiled out, which on lavapipe saves even branches never taken.
fn scene_has_glossy() -> bool {
    return (SPEC_SCENE & SCENE_GLOSSY) != 0u;
}

fn scene_has_punctual() -> bool {
    return (SPEC_SCENE & SCENE_PUNCTUAL) != 0u;
}

fn scene_has_directional() -> bool {
    return (SPEC_SCENE & SCENE_DIRECTIONAL) != 0u;
}

fn scene_has_environment() -> bool {
    return (SPEC_SCENE & SCENE_ENVIRONMENT) != 0u;
}

// Whether this iteration's reuse passes write the selection-averaged estimate to radiance and
// shade adds it (Shading::Inputs).
fn shades_inputs() -> bool {
    return (SPEC_FLAGS & FLAG_SHADE_INPUTS) != 0u;
}

// The visible surface of a pixel for this iteration (the G-buffer).
// The primary hit of a pixel, as the passes use it (unpacked from a PackedSurface by
// load_surface; the radiance it emits towards the camera is in the radiance buffer).
struct Surface {
    position: vec3<f32>,
    hit: u32,                   // 0: the camera ray escaped
    normal: vec3<f32>,          // shading normal, on the side the camera sees
    depth: f32,                 // distance from the camera
    geometric_normal: vec3<f32>,// on the side the camera sees
    material: u32,
    albedo: vec3<f32>,          // base colour (black on the back of a one-sided surface)
    roughness: f32,             // perceptual roughness (the GGX alpha is its square)
    metal_spec: u32,            // pack2x16unorm(metallic, specularFactor); 0 on a black back face
}

// A Surface as the G-buffer stores it, 36 bytes: the position in full precision (shadow rays
// start there), the normals in 32-bit octahedral form (pack2x16snorm, about 3e-5 rad), the
// albedo and roughness as 16-bit unorm; the depth is the distance from the camera to the
// position, recomputed.
struct PackedSurface {
    position_x: f32,
    position_y: f32,
    position_z: f32,
    material: u32,              // NO_HIT: the camera ray escaped
    normal: u32,
    geometric_normal: u32,
    albedo_rg: u32,             // pack2x16unorm(albedo.r, albedo.g)
    albedo_b_roughness: u32,    // pack2x16unorm(albedo.b, roughness)
    metal_spec: u32,
}

// Running statistics of a pixel over iterations (Welford).
struct Accumulator {
    mean: vec4<f32>,
    m2: vec4<f32>,              // sum of squared deviations, per channel
    albedo_depth: vec4<f32>,    // running mean of the albedo AOV (rgb) and depth (w)
    normal: vec4<f32>,          // running mean of the normal AOV
}

// Error counters the host checks after each iteration.
// Error counters the host checks after each submission, and the rays traced (counted on the
// GPU, read and reset per submission).
struct Status {
    stack_overflows: atomic<u32>,
    closest_rays: atomic<u32>,
    shadow_rays: atomic<u32>,
    _pad: u32,
}

// A light sample: which light, and the two uniforms that place the point on it.
// Weighted-reservoir state as in restir-math's Reservoir (w_sum, M, W).
struct Reservoir {
    light: u32,                 // NO_LIGHT when empty
    u: f32,
    v: f32,
    w_sum: f32,
    m: f32,
    big_w: f32,
    // p_hat(light, u, v) unshadowed at the surface whose reservoir this is (the pixel that
    // selected the sample; for the history, that pixel's surface of the previous iteration),
    // kept so that the reuse passes need not evaluate it again; 0 when empty.
    p_hat: f32,
    _pad1: u32,
}

// A presampled light sample of a light tile: the sample (light, u, v), its source pdf, and
// its light point, so that a candidate drawn from a tile needs no lookup in the scene.
struct LightTileSample {
    light: u32,
    u: f32,
    v: f32,
    pdf: f32,
    position: vec4<f32>,        // w: 1 for a punctual light, 2 for a directional one, else 0
    normal: vec4<f32>,          // w: area pdf (1/area, 1 for punctual lights)
    emission: vec4<f32>,
}

// An interior node of the light BVH (light_bvh.wgsl): the bounds of the lights below it
// (positions in [lo, hi], total power phi, emission normals within the cone (w, cos_theta_o),
// each emitting within theta_e of its normal) and its children: LIGHT_BVH_LEAF | light index,
// or a node index.
struct LightBvhNode {
    lo: vec3<f32>,
    phi: f32,
    hi: vec3<f32>,
    cos_theta_o: f32,
    w: vec3<f32>,
    cos_theta_e: f32,
    children: vec2<u32>,
    _pad: vec2<u32>,
}

// A path of the wavefront path tracer (passes path_*), between its passes: the ray leaving
// its last vertex, the throughput up to there, and (path_extend) what the ray hit.
struct PathState {
    origin: vec3<f32>,
    pixel: u32,                 // index into the frame's per-pixel buffers
    direction: vec3<f32>,
    pdf: f32,                   // BSDF pdf of `direction` in solid angle; 0: emission found
                                // along it is not counted (the first bounce's direct light is
                                // the method's)
    throughput: vec3<f32>,
    hit_t: f32,
    hit_triangle: u32,          // NO_HIT: the ray escaped
    hit_u: f32,                 // barycentric weights of p1 and p2
    hit_v: f32,
    _pad: u32,
}

// A shadow ray of the path tracer, and what it adds to its pixel when unoccluded.
struct ShadowRay {
    origin: vec3<f32>,
    pixel: u32,
    direction: vec3<f32>,
    distance: f32,              // F32_MAX: towards a directional light or the environment
    contribution: vec3<f32>,
    _pad: u32,
}

// Per-pass constants of the reuse passes (one small uniform per prebuilt bind group).
struct PassUniforms {
    pass_index: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}
