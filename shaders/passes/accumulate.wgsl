// accumulate: the running mean (and Welford's sum of squared deviations) of the iterations'
// estimates, plus running means of the albedo, normal and depth AOVs.
//
// Reads: radiance[pixel], surfaces[pixel]. Writes: accumulators[pixel].
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
// Iteration n (0-based): mean += (x - mean) / (n + 1); m2 += (x - mean_old) (x - mean_new).
#import types
#import bindings_frame

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let x = radiance[index];
    let s = load_surface(index);
    let n = f32(frame.iteration);
    var acc: Accumulator;
    if frame.iteration != 0u {
        acc = accumulators[index];
    }
    let inv = 1.0 / (n + 1.0);
    let delta = x - acc.mean;
    acc.mean += delta * inv;
    acc.m2 += delta * (x - acc.mean);
    let depth = select(0.0, s.depth, s.hit != 0u);
    acc.albedo_depth += (vec4<f32>(s.albedo, depth) - acc.albedo_depth) * inv;
    acc.normal += (vec4<f32>(s.normal, 0.0) - acc.normal) * inv;
    accumulators[index] = acc;
}
