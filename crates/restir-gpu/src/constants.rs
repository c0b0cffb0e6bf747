//! Every constant that Rust and WGSL share, defined once here and prepended to each composed
//! shader as a generated prelude ([`prelude`]), the way RTXDI shares one parameters header
//! between C++ and HLSL. No WGSL file defines one of these names itself (naga rejects a second
//! definition), so a shader cannot disagree with the host about a code, a limit or a size.

pub use restir_bvh::BvhLayout;
use restir_math::gris::BiasMode;

/// Workgroup shape of the per-pixel passes (`@workgroup_size(WORKGROUP_X, WORKGROUP_Y, 1)`).
/// Measured on lavapipe (`restir bench-rays --workgroups --width 512 --height 512`, CWBVH,
/// Mrays/s primary / shadow / incoherent): 8 x 8 3.35 / 1.52 / 2.21, 64 x 1 3.40 / 1.52 /
/// 2.19, 32 x 1 3.41 / 1.52 / 2.15: within noise, so 8 x 8 stays (it is also the block that
/// shares a light tile).
pub const WORKGROUP: [u32; 3] = [8, 8, 1];

/// Largest number of neighbours a reuse pass takes.
pub const MAX_NEIGHBORS: u32 = 16;
/// Inputs of one resampling step: the canonical reservoir and the neighbours'.
pub const MAX_INPUTS: u32 = MAX_NEIGHBORS + 1;
/// Entries of the BVH traversal stacks (restir-bvh checks the tree's depth against them).
pub const BVH_STACK_SIZE: u32 = restir_bvh::GPU_STACK_SIZE as u32;
pub const CWBVH_STACK_SIZE: u32 = restir_bvh::GPU_CWBVH_STACK_SIZE as u32;

/// Presampled light tiles (Wyman and Panteleev 2021): tiles per iteration, samples per tile.
pub const LIGHT_TILE_COUNT: u32 = 128;
pub const LIGHT_TILE_SIZE: u32 = 512;
/// Light tiles per screen block from the light BVH (crate::block_tiles): the block's side in
/// pixels (the per-pixel passes' workgroup, so that light_block_tiles runs a workgroup per
/// block) and the samples of each block's tile.
pub const BLOCK_SIDE: u32 = WORKGROUP[0];
/// 32 samples (and a header) per 64 pixels keep the tiles within the per-pixel buffers' size
/// (33 records of 64 bytes per 64 pixels), so block tiles never cut a render into more tiles.
pub const BLOCK_TILE_ENTRIES: u32 = 32;
const _: () = assert!(WORKGROUP[0] == WORKGROUP[1] && WORKGROUP[2] == 1);

/// `Reservoir.light` of an empty reservoir.
pub const NO_LIGHT: u32 = u32::MAX;
/// A material without that texture.
pub const NO_TEXTURE: u32 = u32::MAX;
/// `Hit.triangle` of a ray that hit nothing.
pub const NO_HIT: u32 = u32::MAX;

/// `Material.flags`.
pub const MATERIAL_DOUBLE_SIDED: u32 = 1;
/// Material flag: alpha mode MASK (or BLEND, rendered as MASK): cut out where the base
/// colour's alpha is below the cutoff.
pub const MATERIAL_ALPHA_MASK: u32 = 2;
/// Scene feature bits of [`Specialization::scene`]: some material is alpha-masked.
pub const SCENE_ALPHA_TEST: u32 = 1;
/// Some material has a texture.
pub const SCENE_TEXTURES: u32 = 2;
/// Some material is not pure Lambert (metallic or specularFactor above 0): the GGX lobe.
pub const SCENE_GLOSSY: u32 = 4;
/// Some light is a point or spot light.
pub const SCENE_PUNCTUAL: u32 = 8;
/// Some light is a directional light.
pub const SCENE_DIRECTIONAL: u32 = 16;
/// The scene has an environment light.
pub const SCENE_ENVIRONMENT: u32 = 32;
/// Every scene feature bit. Compiled with all of them, the shaders run every feature's code
/// behind its run-time test; a bit left out promises that test false everywhere.
pub const SCENE_ALL: u32 = SCENE_ALPHA_TEST
    | SCENE_TEXTURES
    | SCENE_GLOSSY
    | SCENE_PUNCTUAL
    | SCENE_DIRECTIONAL
    | SCENE_ENVIRONMENT;
/// The scene bits a test kernel is always compiled with: kernels take materials and lights
/// from their inputs, not from the scene.
pub const SCENE_KERNEL_INPUTS: u32 =
    SCENE_GLOSSY | SCENE_PUNCTUAL | SCENE_DIRECTIONAL | SCENE_ENVIRONMENT;

/// `Light.kind`.
pub const LIGHT_TRIANGLE: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;
pub const LIGHT_DIRECTIONAL: u32 = 3;
/// The environment map (at most one, the last entry of the light table).
pub const LIGHT_ENVIRONMENT: u32 = 4;

/// The most scattering vertices of a path (`--max-depth`).
pub const MAX_PATH_DEPTH: u32 = 64;
/// The first path vertex at which Russian roulette may end a path, unless set.
pub const DEFAULT_RR_START: u32 = 3;

/// `FrameUniforms.flags`. Test only: m_i = M_i / sum M whatever the mode.
pub const FLAG_PLANT_UNIFORM_WEIGHTS: u32 = 1;
/// Test only: p_hat_j in the MIS weights without visibility.
pub const FLAG_PLANT_NO_WEIGHT_VISIBILITY: u32 = 2;
/// Camera rays through the pixel centres (no box filter).
pub const FLAG_PIXEL_CENTERS: u32 = 4;
/// The reuse passes write sum_i m_i W_i f V to `radiance` and `shade` adds it
/// (`Shading::Inputs`).
pub const FLAG_SHADE_INPUTS: u32 = 8;
/// `Visibility::Shade`: no visibility in any target or weight; `shade` traces V.
pub const FLAG_UNSHADOWED: u32 = 16;
/// Test only: with visibility in the shading, the inputs' estimate takes the canonical
/// sample as visible (as it would be after a visibility pass).
pub const FLAG_PLANT_CANONICAL_VISIBLE: u32 = 32;
/// `RestirSettings::bsdf_candidates` > 0: initial RIS weighs every candidate by the MIS of
/// light and BSDF sampling.
pub const FLAG_BSDF_CANDIDATES: u32 = 64;
/// `RestirSettings::light_tiles`: initial RIS takes its light candidates from a tile.
pub const FLAG_LIGHT_TILES: u32 = 128;
/// Test only: Russian roulette that ends paths without dividing the survivors' throughput by
/// their survival probability (a planted bias).
pub const FLAG_PLANT_RR_BIAS: u32 = 256;
/// `NeeStrategy::Light`: next-event estimation takes its light sample alone, weight 1 (a BSDF
/// ray that hits an emitter adds nothing).
pub const FLAG_NEE_LIGHT_ONLY: u32 = 512;
/// `NeeStrategy::Bsdf`: next-event estimation takes its BSDF sample alone, weight 1 (no light
/// sample, no shadow ray; punctual and directional lights, which no ray can hit, go unseen).
pub const FLAG_NEE_BSDF_ONLY: u32 = 1024;
/// Test only: shadow rays from the offset origin along wi that end at (1 - 1e-4) of the
/// distance to the unmoved light point (the bug before both ends were offset): short rays
/// far from the origin end behind the light and report it as an occluder.
pub const FLAG_PLANT_SHORT_SHADOW_RAYS: u32 = 2048;
/// `LightSampler::Bvh`: lights are sampled from the light BVH for the shading point
/// (shaders/lib/light_bvh.wgsl) instead of the power alias table.
pub const FLAG_LIGHT_BVH: u32 = 4096;
/// Test only: temporal_reuse admits the history without the depth and normal test.
pub const FLAG_PLANT_NO_TEMPORAL_REJECTION: u32 = 8192;
/// Test only: temporal_reuse back-projects with this frame's camera.
pub const FLAG_PLANT_STATIC_REPROJECTION: u32 = 16384;
/// Test only: the history's MIS weights on this frame's surfaces at the back-projected pixels.
pub const FLAG_PLANT_TEMPORAL_CURRENT_SURFACES: u32 = 32768;
/// Test only: with block light tiles, the BSDF candidates' light pdf from the pixel's own
/// light BVH pmf instead of the block's mixture.
pub const FLAG_PLANT_BLOCK_TILES_PIXEL_PMF: u32 = 65536;
/// A light BVH child reference with this bit set is a light (the rest its index), else an
/// interior node's index.
pub const LIGHT_BVH_LEAF: u32 = 1 << 31;
/// The light BVH's root reference when the tree is empty.
pub const LIGHT_BVH_NONE: u32 = u32::MAX;

/// `FrameUniforms.bias_mode` of a bias-correction mode.
pub fn bias_code(mode: BiasMode) -> u32 {
    match mode {
        BiasMode::None => 0,
        BiasMode::Naive => 1,
        BiasMode::Mis => 2,
        BiasMode::Hmis => 3,
        BiasMode::Pairwise => 4,
        BiasMode::PostMis => 5,
    }
}

/// What a pipeline is compiled for: the bias-correction mode and the FLAG_* bits, as the
/// prelude constants `SPEC_BIAS_MODE` and `SPEC_FLAGS`, and the scene's BVH layout, whose
/// traversal module the composer puts in place of `#import bvh_layout`. On a SIMD CPU
/// rasteriser (llvmpipe) a branch on a uniform still runs both sides under a mask; a branch on
/// a constant is removed at compile time, which made the reuse passes about 5x faster there.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Specialization {
    pub bias_mode: u32,
    pub flags: u32,
    pub bvh: BvhLayout,
    /// What the scene needs compiled in (`SPEC_SCENE`, SCENE_* bits): the alpha test of the
    /// traversals, texture lookups. Without a bit, the shaders carry no trace of the feature:
    /// on lavapipe even a branch never taken costs (measured: the texture lookups of
    /// primary_rays, never executed on the untextured stage, made the pass 1.5x slower).
    pub scene: u32,
}

impl Specialization {
    /// The prelude lines of this specialization.
    pub fn prelude(&self) -> String {
        format!(
            "const SPEC_BIAS_MODE: u32 = {}u;\nconst SPEC_FLAGS: u32 = {}u;\n\
             const SPEC_SCENE: u32 = {}u;\n",
            self.bias_mode, self.flags, self.scene
        )
    }
}

/// A WGSL constant of the prelude: name and value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    U32(u32),
}

/// Every shared constant, as the prelude declares it.
pub fn shared() -> Vec<(String, Value)> {
    let mut out: Vec<(String, Value)> = [
        ("WORKGROUP_X", WORKGROUP[0]),
        ("WORKGROUP_Y", WORKGROUP[1]),
        ("WORKGROUP_Z", WORKGROUP[2]),
        ("MAX_NEIGHBORS", MAX_NEIGHBORS),
        ("MAX_INPUTS", MAX_INPUTS),
        ("BVH_STACK_SIZE", BVH_STACK_SIZE),
        ("CWBVH_STACK_SIZE", CWBVH_STACK_SIZE),
        ("NO_LIGHT", NO_LIGHT),
        ("NO_TEXTURE", NO_TEXTURE),
        ("NO_HIT", NO_HIT),
        ("MATERIAL_DOUBLE_SIDED", MATERIAL_DOUBLE_SIDED),
        ("MATERIAL_ALPHA_MASK", MATERIAL_ALPHA_MASK),
        ("SCENE_ALPHA_TEST", SCENE_ALPHA_TEST),
        ("SCENE_TEXTURES", SCENE_TEXTURES),
        ("SCENE_GLOSSY", SCENE_GLOSSY),
        ("SCENE_PUNCTUAL", SCENE_PUNCTUAL),
        ("SCENE_DIRECTIONAL", SCENE_DIRECTIONAL),
        ("SCENE_ENVIRONMENT", SCENE_ENVIRONMENT),
        ("LIGHT_TRIANGLE", LIGHT_TRIANGLE),
        ("LIGHT_POINT", LIGHT_POINT),
        ("LIGHT_SPOT", LIGHT_SPOT),
        ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
        ("LIGHT_ENVIRONMENT", LIGHT_ENVIRONMENT),
        ("MAX_PATH_DEPTH", MAX_PATH_DEPTH),
        ("FLAG_PLANT_UNIFORM_WEIGHTS", FLAG_PLANT_UNIFORM_WEIGHTS),
        (
            "FLAG_PLANT_NO_WEIGHT_VISIBILITY",
            FLAG_PLANT_NO_WEIGHT_VISIBILITY,
        ),
        ("FLAG_PIXEL_CENTERS", FLAG_PIXEL_CENTERS),
        ("FLAG_SHADE_INPUTS", FLAG_SHADE_INPUTS),
        ("FLAG_UNSHADOWED", FLAG_UNSHADOWED),
        ("FLAG_PLANT_CANONICAL_VISIBLE", FLAG_PLANT_CANONICAL_VISIBLE),
        ("FLAG_BSDF_CANDIDATES", FLAG_BSDF_CANDIDATES),
        ("FLAG_LIGHT_TILES", FLAG_LIGHT_TILES),
        ("FLAG_PLANT_RR_BIAS", FLAG_PLANT_RR_BIAS),
        ("FLAG_NEE_LIGHT_ONLY", FLAG_NEE_LIGHT_ONLY),
        ("FLAG_NEE_BSDF_ONLY", FLAG_NEE_BSDF_ONLY),
        ("FLAG_PLANT_SHORT_SHADOW_RAYS", FLAG_PLANT_SHORT_SHADOW_RAYS),
        ("FLAG_LIGHT_BVH", FLAG_LIGHT_BVH),
        (
            "FLAG_PLANT_NO_TEMPORAL_REJECTION",
            FLAG_PLANT_NO_TEMPORAL_REJECTION,
        ),
        (
            "FLAG_PLANT_STATIC_REPROJECTION",
            FLAG_PLANT_STATIC_REPROJECTION,
        ),
        (
            "FLAG_PLANT_TEMPORAL_CURRENT_SURFACES",
            FLAG_PLANT_TEMPORAL_CURRENT_SURFACES,
        ),
        (
            "FLAG_PLANT_BLOCK_TILES_PIXEL_PMF",
            FLAG_PLANT_BLOCK_TILES_PIXEL_PMF,
        ),
        ("LIGHT_BVH_LEAF", LIGHT_BVH_LEAF),
        ("LIGHT_BVH_NONE", LIGHT_BVH_NONE),
        ("LIGHT_TILE_COUNT", LIGHT_TILE_COUNT),
        ("LIGHT_TILE_SIZE", LIGHT_TILE_SIZE),
        ("BLOCK_SIDE", BLOCK_SIDE),
        ("BLOCK_TILE_ENTRIES", BLOCK_TILE_ENTRIES),
    ]
    .into_iter()
    .map(|(n, v)| (n.to_string(), Value::U32(v)))
    .collect();
    for mode in BiasMode::ALL {
        out.push((
            format!(
                "BIAS_{}",
                mode.name().to_ascii_uppercase().replace('-', "_")
            ),
            Value::U32(bias_code(mode)),
        ));
    }
    out
}

/// The WGSL text of the prelude: one `const` per shared constant.
pub fn prelude() -> String {
    let mut text =
        String::from("// Generated by restir_gpu::constants: the constants shared with Rust.\n");
    for (name, value) in shared() {
        match value {
            Value::U32(v) => text.push_str(&format!("const {name}: u32 = {v}u;\n")),
        }
    }
    text
}
