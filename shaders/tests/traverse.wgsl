// Test kernel: closest-hit and any-hit queries for a list of rays, compared with obvhs' CPU
// traversal in tests/gpu/bvh_traversal.rs.
#import types
#import bindings_scene
#import bindings_frame
#import bvh

struct TestRay {
    origin: vec4<f32>,      // w = tmax
    direction: vec4<f32>,
}

struct TestHit {
    triangle: u32,
    t: f32,
    occluded: u32,
    _pad: u32,
}

@group(3) @binding(0) var<storage, read> test_input: array<TestRay>;
@group(3) @binding(1) var<storage, read_write> test_output: array<TestHit>;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&test_input) {
        return;
    }
    let r = test_input[i];
    let ray = Ray(r.origin.xyz, r.direction.xyz, 0.0, r.origin.w);
    let hit = trace_closest(ray);
    let occluded = trace_occluded(ray);
    test_output[i] = TestHit(hit.triangle, hit.t, select(0u, 1u, occluded), 0u);
}
