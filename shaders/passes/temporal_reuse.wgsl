// temporal_reuse: reuse across frames (docs/ESTIMATORS.md, "Reuse across frames"). The first
// iteration of a frame combines the pixel's fresh canonical reservoir with the previous
// frame's final reservoirs around the pixel where the previous camera saw this pixel's
// surface point (its back-projection), as iteration_reuse does around the pixel itself
// (shaders/lib/history.wgsl: the confidence cap, the previous frame's surfaces in the MIS
// weights). A history surface that is not similar to this one (depth from this camera
// within 10%, normals within 25 degrees) is rejected: at a disocclusion the previous pixel
// saw the surface that hid this one, and the pixel falls back to its canonical and spatial
// candidates. Without a history (frame.temporal == 0: the first frame) the canonical
// reservoir passes through.
//
// Reads: reservoirs_canonical (this iteration), reservoirs_neighbors (the previous frame's
// final reservoirs), surfaces, previous_surfaces (the previous frame's last G-buffer).
// Writes: reservoirs_out[pixel]; temporal_out[pixel] = (motion x, motion y, history
// reservoirs admitted, 1 where the pixel has a surface); under Shading::Inputs, adds its
// estimate to radiance[pixel]. The motion is the previous film position of the surface point
// minus its film position now, in pixels (x right, y down).
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import camera
#import resampling
#import history

const STREAM_TEMPORAL_REUSE: u32 = 5u;

@group(2) @binding(5) var<storage, read_write> temporal_out: array<vec4<f32>>;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    if !surface_hit(index) || frame.temporal == 0u {
        reservoirs_out[index] = reservoirs_canonical[index];
        temporal_out[index] = vec4<f32>(0.0, 0.0, 0.0, select(0.0, 1.0, surface_hit(index)));
        return;
    }
    let x = load_surface(index).position;
    var before = previous_film(x);
    if (SPEC_FLAGS & FLAG_PLANT_STATIC_REPROJECTION) != 0u {
        before = current_film(x);
    }
    let now = current_film(x);
    // A point behind the previous camera has no history pixel: the centre and its disk then
    // lie far outside the image.
    var center = vec2<i32>(-1000000);
    if before.in_front && all(abs(before.film) < vec2<f32>(1e6)) {
        center = vec2<i32>(floor(before.film)) - vec2<i32>(frame.image.xy);
    }
    let similar_only = (SPEC_FLAGS & FLAG_PLANT_NO_TEMPORAL_REJECTION) == 0u;
    let on_previous = (SPEC_FLAGS & FLAG_PLANT_TEMPORAL_CURRENT_SURFACES) == 0u;
    let h = reuse_history(p, center, STREAM_TEMPORAL_REUSE, similar_only, on_previous);
    reservoirs_out[index] = h.reuse.reservoir;
    if shades_inputs() {
        radiance[index] = vec4<f32>(radiance[index].xyz + h.reuse.estimate, 1.0);
    }
    temporal_out[index] = vec4<f32>(before.film - now.film, f32(h.admitted), 1.0);
}
