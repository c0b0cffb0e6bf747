// light_tiles: presampled light tiles (Wyman and Panteleev 2021, "Rearchitecting
// spatiotemporal resampling for production"). Once per iteration, LIGHT_TILE_COUNT tiles of
// LIGHT_TILE_SIZE light samples each are drawn from the power-proportional source pdf, with
// their light points; initial_ris then takes every light candidate of an 8 x 8 block of
// pixels from one tile, so that candidates need no scene lookup and a block reads one
// contiguous, cache-resident array. Each tile sample is distributed as p_l, so RIS over
// them stays unbiased (its estimate is linear in the candidates, dependent or not).
//
// Reads: the scene. Writes: light_tiles. Dispatch: LIGHT_TILE_COUNT x LIGHT_TILE_SIZE
// invocations in workgroups of WORKGROUP_X x WORKGROUP_Y.
#import types
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import lights

const STREAM_LIGHT_TILES: u32 = 4u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    let i = wg.x * WORKGROUP_X * WORKGROUP_Y + local;
    if i >= LIGHT_TILE_COUNT * LIGHT_TILE_SIZE || frame.light_count == 0u {
        return;
    }
    var rng = rng_for_pixel(i, frame.iteration, frame.seed, STREAM_LIGHT_TILES);
    let light = sample_light_index(rng_next_f32(&rng), rng_next_f32(&rng));
    let u = rng_next_f32(&rng);
    let v = rng_next_f32(&rng);
    let lp = light_point(light, u, v);
    var t: LightTileSample;
    t.light = light;
    t.u = u;
    t.v = v;
    t.pdf = light_source_pdf(lights[light].pmf, lp);
    t.position = vec4<f32>(lp.position, tile_point_kind(lp));
    t.normal = vec4<f32>(lp.normal, lp.area_pdf);
    t.emission = vec4<f32>(lp.emission, 0.0);
    light_tiles[i] = t;
}
