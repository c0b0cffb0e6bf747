// The ray-throughput kernel of `restir bench-rays` and `cargo bench --bench traversal`: one
// query per ray of a list laid out as an image (row-major, frame.width wide), so that a
// workgroup takes a block of neighbouring rays as a per-pixel pass does. A ray with a
// negative tmax is a pixel without one (its primary ray missed): it is skipped, as the
// renderer's passes skip such pixels.
//
// TRACE_WORKGROUP_X/Y are prepended by restir_gpu::raytrace (the workgroup shape is one of
// the things the benchmark measures).
#import types
#import bindings_scene
#import bindings_frame
#import bvh

struct TraceRay {
    origin: vec4<f32>,      // w = tmin
    direction: vec4<f32>,   // w = tmax (< 0: no ray)
}

@group(3) @binding(0) var<storage, read> trace_input: array<TraceRay>;
// Closest hit: the triangle (NO_HIT for a miss); occlusion: 1 when blocked.
@group(3) @binding(1) var<storage, read_write> trace_output: array<u32>;

fn ray_at(gid: vec3<u32>) -> u32 {
    return gid.y * frame.width + gid.x;
}

@compute @workgroup_size(TRACE_WORKGROUP_X, TRACE_WORKGROUP_Y, 1)
fn closest(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = ray_at(gid);
    if gid.x >= frame.width || i >= arrayLength(&trace_input) {
        return;
    }
    let r = trace_input[i];
    if r.direction.w < 0.0 {
        trace_output[i] = NO_HIT;
        return;
    }
    trace_output[i] = trace_closest(Ray(r.origin.xyz, r.direction.xyz, r.origin.w, r.direction.w)).triangle;
}

@compute @workgroup_size(TRACE_WORKGROUP_X, TRACE_WORKGROUP_Y, 1)
fn occluded(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = ray_at(gid);
    if gid.x >= frame.width || i >= arrayLength(&trace_input) {
        return;
    }
    let r = trace_input[i];
    if r.direction.w < 0.0 {
        trace_output[i] = 0u;
        return;
    }
    let blocked = trace_occluded(Ray(r.origin.xyz, r.direction.xyz, r.origin.w, r.direction.w));
    trace_output[i] = select(0u, 1u, blocked);
}
