// Light tiles per screen block drawn from the light BVH (`--light-sampler bvh` with light
// tiles, FLAG_LIGHT_TILES | FLAG_LIGHT_BVH): the BVH's candidates at the cost of tiles.
//
// Every BLOCK_SIDE x BLOCK_SIDE block of the full image (the blocks are those of the image,
// not of a render tile, so that a tiled render draws what the untiled one does) gets, each
// iteration, one *representative*: the surface that a camera ray through a random point of
// the block hits. Its tile holds BLOCK_TILE_ENTRIES light samples, each drawn from the
// mixture
//     p_block(l) = BLOCK_BVH_FRACTION * pmf_bvh(l | representative) + (1 - BLOCK_BVH_FRACTION) * pmf_power(l)
// (the power pmf alone where the representative ray hit nothing). The power half keeps every
// light of positive power possible for every pixel of the block, whatever the
// representative, so RIS over the tile's samples with the source pdf p_block stays unbiased
// for each pixel (Talbot et al. 2005: any source pdf that covers the target's support), and
// it bounds the weights where the block's surfaces differ from its representative.
// The BVH is asked without a receiver normal (any orientation): a block's pixels face many
// ways. A BSDF candidate's light-sampling pdf is p_block of the light it hits, for the same
// representative (block_tile_pmf), so the MIS weights of both kinds of candidates agree.
//
// A block's tile in `light_tiles`: a header record (block_tile_header: the representative's
// position, and light = 1 if it hit a surface) followed by its BLOCK_TILE_ENTRIES samples.
#import types
#import bindings_frame
#import bindings_reservoirs
#import light_sampler

// The fraction of the mixture drawn from the light BVH.
const BLOCK_BVH_FRACTION: f32 = 0.5;

// The block grid of the frame's buffers: the first image block they touch, and how many
// blocks across (crates/restir-gpu/src/block_tiles.rs, BlockGrid, is the same arithmetic).
fn block_grid_origin() -> vec2<u32> {
    return frame.image.xy / BLOCK_SIDE;
}

fn block_grid_width() -> u32 {
    return (frame.image.x + frame.width - 1u) / BLOCK_SIDE - frame.image.x / BLOCK_SIDE + 1u;
}

// The record index of the header of the block that tile pixel `p` lies in.
fn block_tile_of_pixel(p: vec2<u32>) -> u32 {
    let b = image_pixel(p) / BLOCK_SIDE - block_grid_origin();
    return (b.y * block_grid_width() + b.x) * (BLOCK_TILE_ENTRIES + 1u);
}

struct BlockContext {
    valid: bool,
    position: vec3<f32>,
}

fn block_tile_header(tile: u32) -> BlockContext {
    let h = light_tiles[tile];
    return BlockContext(h.light == 1u, h.position.xyz);
}

// p_block(light): the probability that a block tile's sample is `light`, for the block
// whose representative is `b`.
fn block_tile_pmf(b: BlockContext, light: u32) -> f32 {
    let power = lights[light].pmf;
    if !b.valid {
        return power;
    }
    let bvh = light_bvh_pmf(b.position, vec3<f32>(0.0), light);
    return BLOCK_BVH_FRACTION * bvh + (1.0 - BLOCK_BVH_FRACTION) * power;
}

// A light drawn from p_block for the block whose representative is `b`, and p_block of it
// (pmf 0: the BVH half found no light; no candidate then).
fn block_tile_sample(b: BlockContext, rng: ptr<function, Rng>) -> LightChoice {
    let from_bvh = rng_next_f32(rng) < BLOCK_BVH_FRACTION;
    if !b.valid || !from_bvh {
        let light = sample_light_index(rng_next_f32(rng), rng_next_f32(rng));
        return LightChoice(light, block_tile_pmf(b, light));
    }
    let choice = light_bvh_sample(b.position, vec3<f32>(0.0), rng);
    if choice.pmf <= 0.0 {
        return choice;
    }
    let power = lights[choice.light].pmf;
    return LightChoice(choice.light, BLOCK_BVH_FRACTION * choice.pmf + (1.0 - BLOCK_BVH_FRACTION) * power);
}
