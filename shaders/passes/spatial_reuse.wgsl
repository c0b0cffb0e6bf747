// spatial_reuse: one pass of spatial reuse. Each pixel combines its own (canonical) reservoir
// with those of frame.neighbors random pixels in a disk of frame.radius pixels, by
// generalised RIS with the bias-correction mode SPEC_BIAS_MODE (see lib/resampling.wgsl;
// Bitterli et al. 2020 section 4, Lin et al. 2022; the founding document 2.3.1 and 2.4).
// N passes ping-pong between two reservoir buffers.
//
// Reads: reservoirs_canonical (this pixel), reservoirs_neighbors (the same buffer), surfaces.
// Writes: reservoirs_out[pixel]; under Shading::Inputs, adds its estimate to radiance[pixel].
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import resampling

const STREAM_SPATIAL_REUSE: u32 = 16u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let canonical = reservoirs_canonical[index];
    if !surface_hit(index) {
        reservoirs_out[index] = canonical;
        return;
    }
    let params = reuse_params();
    var inputs = reuse_inputs(index, canonical.m, false);
    let q = load_surface(index);
    var rng = rng_for_pixel(pixel_key(p), frame.iteration, frame.seed, STREAM_SPATIAL_REUSE + pass_uniforms.pass_index);
    let k = min(frame.neighbors, MAX_NEIGHBORS);
    for (var n = 0u; n < k; n++) {
        let np = disk_neighbor(p, &rng, frame.radius);
        if !inside_image(np) {
            continue;
        }
        let ni = pixel_index(vec2<u32>(np));
        let r = reservoirs_neighbors[ni];
        if admit_neighbor(params, q, load_surface(ni), r) {
            add_input(&inputs, ni, r.m);
        }
    }
    let result = resample(&inputs, params, &rng);
    reservoirs_out[index] = result.reservoir;
    if shades_inputs() {
        radiance[index] = vec4<f32>(radiance[index].xyz + result.estimate, 1.0);
    }
}
