// path_shadow: the shadow rays that path_shade queued at bounce b (bounce_uniforms.pass_index);
// an unoccluded one adds its contribution to its pixel.
//
// Reads: shadow_rays[0 .. path_counts[2b + 1]]. Writes: radiance[pixel] (adds).
// Dispatch: one invocation per tile pixel; those past the queue's count return at once.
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
    if slot >= atomicLoad(&path_counts[2u * b + 1u]) {
        return;
    }
    let sr = shadow_rays[slot];
    if !trace_occluded(Ray(sr.origin, sr.direction, 0.0, sr.distance)) {
        radiance[sr.pixel] += vec4<f32>(sr.contribution, 0.0);
    }
}
