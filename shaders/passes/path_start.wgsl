// path_start: the first bounce of the path tracer (--max-depth >= 2; docs/ESTIMATORS.md,
// "Paths"). At each pixel's first hit a BSDF sample (brdf.wgsl's mixture) gives the direction
// of the path's second segment and the throughput f cos / p_b. The path is queued for bounce 0
// with pdf 0: emission found along that segment is direct light at the first hit, which the
// method (nee, ris or restir) has estimated already, so it is not counted again.
//
// Reads: surfaces. Writes: paths_out (queue 0), path_counts[0].
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import math
#import rng
#import bindings_frame
#import bindings_path
#import brdf
#import path

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let s = load_surface(index);
    if s.hit == 0u {
        return;
    }
    var rng = path_rng(index, 0u);
    let sc = scatter(s, view_direction(s), rng_next_f32(&rng), rng_next_f32(&rng));
    if !any(sc.weight > vec3<f32>(0.0)) {
        return;
    }
    var state: PathState;
    state.origin = offset_ray_origin(s.position, s.geometric_normal);
    state.pixel = index;
    state.direction = sc.direction;
    state.pdf = 0.0;
    state.throughput = sc.weight;
    state.hit_triangle = NO_HIT;
    queue_path(0u, state);
}
