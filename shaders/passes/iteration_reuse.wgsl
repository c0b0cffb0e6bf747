// iteration_reuse: reuse across iterations, as in the founding document (section 4.3):
// iteration s > 0 combines the pixel's fresh canonical reservoir with the previous
// iteration's final reservoirs of this pixel and of frame.neighbors - 1 random pixels in a
// disk of frame.radius. The history's confidence is capped at frame.m_cap x candidates in all
// (each of the k history reservoirs' M at 1/k of that), so that old samples cannot dominate:
// the neighbours' history reservoirs share most of their samples through the last
// iteration's spatial reuse, and counting each at the full cap would trust the history
// k times more than the cap says. Its target is evaluated on the previous iteration's
// surfaces (previous_surfaces), since that is where its sample was resampled.
//
// Reads: reservoirs_canonical (this iteration), reservoirs_neighbors (the history),
// surfaces, previous_surfaces. Writes: reservoirs_out[pixel]; under Shading::Inputs,
// adds its estimate to radiance[pixel].
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import resampling

const STREAM_ITERATION_REUSE: u32 = 3u;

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
    var inputs = reuse_inputs(index, canonical.m, true);
    let q = load_surface(index);
    var rng = rng_for_pixel(pixel_key(p), frame.iteration, frame.seed, STREAM_ITERATION_REUSE);
    let k = clamp(frame.neighbors, 1u, MAX_NEIGHBORS);
    let m_cap = frame.m_cap * f32(frame.candidates) / f32(k);
    for (var n = 0u; n < k; n++) {
        var np = vec2<i32>(p);
        if n > 0u {
            np = disk_neighbor(p, &rng, frame.radius);
        }
        if !inside_image(np) {
            continue;
        }
        let ni = pixel_index(vec2<u32>(np));
        let r = reservoirs_neighbors[ni];
        if admit_neighbor(params, q, load_previous_surface(ni), r) {
            add_input(&inputs, ni, min(r.m, m_cap));
        }
    }
    let result = resample(&inputs, params, &rng);
    reservoirs_out[index] = result.reservoir;
    if shades_inputs() {
        radiance[index] = vec4<f32>(radiance[index].xyz + result.estimate, 1.0);
    }
}
