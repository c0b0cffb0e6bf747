// path_extend: the closest hit of every path queued for bounce b (bounce_uniforms.pass_index),
// stored in the path for path_shade. Tracing apart from shading keeps this pass's lanes on
// one task, the traversal, as in a wavefront path tracer (Laine et al. 2013; pbrt-v4).
//
// Reads: paths_in[0 .. path_counts[2b]]. Writes: their hit (triangle, t, barycentrics).
// Dispatch: one invocation per tile pixel (the most paths a queue holds); those past the
// queue's count return at once.
#import types
#import bindings_scene
#import bindings_frame
#import bindings_path
#import bvh
#import path

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) local: u32,
) {
    let slot = queue_slot(wg, groups, local);
    let b = bounce_uniforms.pass_index;
    if slot >= atomicLoad(&path_counts[2u * b]) {
        return;
    }
    var state = paths_in[slot];
    let hit = trace_closest(Ray(state.origin, state.direction, 0.0, F32_MAX));
    state.hit_triangle = hit.triangle;
    state.hit_t = hit.t;
    state.hit_u = hit.barycentrics.x;
    state.hit_v = hit.barycentrics.y;
    paths_in[slot] = state;
}
