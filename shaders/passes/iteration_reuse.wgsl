// iteration_reuse: reuse across iterations, as in the founding document (section 4.3):
// iteration s > 0 combines the pixel's fresh canonical reservoir with the previous
// iteration's final reservoirs of this pixel and of frame.neighbors - 1 random pixels in a
// disk of frame.radius (shaders/lib/history.wgsl, which caps the history's confidence). Its
// target is evaluated on the previous iteration's surfaces (previous_surfaces), since that is
// where its sample was resampled.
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
#import history

const STREAM_ITERATION_REUSE: u32 = 3u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    if !surface_hit(index) {
        reservoirs_out[index] = reservoirs_canonical[index];
        return;
    }
    let h = reuse_history(p, vec2<i32>(p), STREAM_ITERATION_REUSE, false, true);
    reservoirs_out[index] = h.reuse.reservoir;
    if shades_inputs() {
        radiance[index] = vec4<f32>(radiance[index].xyz + h.reuse.estimate, 1.0);
    }
}
