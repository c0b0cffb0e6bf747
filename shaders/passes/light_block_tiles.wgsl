// light_block_tiles: each iteration, a tile of BLOCK_TILE_ENTRIES light samples for every
// BLOCK_SIDE x BLOCK_SIDE block of the image that the frame's buffers touch, drawn from the
// light BVH at the block's representative surface mixed with the power pmf
// (shaders/lib/block_tiles.wgsl says why this stays unbiased). initial_ris then takes every
// light candidate of a pixel from its block's tile.
//
// Reads: the scene. Writes: light_tiles (a header and the samples per block).
// Dispatch: one workgroup (WORKGROUP_X x WORKGROUP_Y = BLOCK_SIDE x BLOCK_SIDE invocations) per
// block of the grid (Dispatch::PerBlock).
#import types
#import math
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import bvh
#import camera
#import lights
#import block_tiles

const STREAM_BLOCK_TILES: u32 = 6u;

var<workgroup> representative: BlockContext;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    let block = block_grid_origin() + wg.xy;
    let blocks_x = (frame.image.z + BLOCK_SIDE - 1u) / BLOCK_SIDE;
    let key = block.y * blocks_x + block.x;
    let tile = (wg.y * block_grid_width() + wg.x) * (BLOCK_TILE_ENTRIES + 1u);
    if local == 0u {
        // The representative: a camera ray through a uniformly random point of the block
        // (clipped to the image).
        var rng = rng_for_pixel(key, frame.iteration, frame.seed, STREAM_BLOCK_TILES);
        let corner = vec2<f32>(block * BLOCK_SIDE);
        let extent = min(vec2<f32>(f32(BLOCK_SIDE)), vec2<f32>(frame.image.zw) - corner);
        let film = corner + extent * vec2<f32>(rng_next_f32(&rng), rng_next_f32(&rng));
        let ray = camera_ray(film);
        let hit = trace_closest(ray);
        var b = BlockContext(false, vec3<f32>(0.0));
        if hit.triangle != NO_HIT {
            b = BlockContext(true, ray.origin + hit.t * ray.direction);
        }
        representative = b;
        var h: LightTileSample;
        h.light = select(0u, 1u, b.valid);
        h.position = vec4<f32>(b.position, 0.0);
        light_tiles[tile] = h;
    }
    workgroupBarrier();
    let b = representative;
    if frame.light_count == 0u {
        return;
    }
    for (var i = local; i < BLOCK_TILE_ENTRIES; i += WORKGROUP_X * WORKGROUP_Y) {
        var rng = rng_for_pixel(key * BLOCK_TILE_ENTRIES + i, frame.iteration, frame.seed, STREAM_BLOCK_TILES + 1u);
        let choice = block_tile_sample(b, &rng);
        let u = rng_next_f32(&rng);
        let v = rng_next_f32(&rng);
        var t: LightTileSample;
        t.light = choice.light;
        t.u = u;
        t.v = v;
        t.pdf = 0.0;
        if choice.pmf > 0.0 {
            let lp = light_point(choice.light, u, v);
            t.pdf = light_source_pdf(choice.pmf, lp);
            t.position = vec4<f32>(lp.position, tile_point_kind(lp));
            t.normal = vec4<f32>(lp.normal, lp.area_pdf);
            t.emission = vec4<f32>(lp.emission, 0.0);
        }
        light_tiles[tile + 1u + i] = t;
    }
}
