// Test kernels of the light BVH (shaders/lib/light_bvh.wgsl): its samples and its pmf at
// fixed shading points, for tests/gpu/light_bvh_gpu.rs to check against each other and against
// the host's tree (restir_scene::light_bvh). Words in `test_input`/`test_output` are u32;
// floats travel as their bit patterns.
//
// Input: [0] = shading points P, [1] = samples per thread S, [2] = threads per point T,
// [3] = seed, then each point's position and normal (6 floats) from word 4.
#import types
#import rng
#import bindings_scene
#import light_bvh

@group(3) @binding(0) var<storage, read> test_input: array<u32>;
@group(3) @binding(1) var<storage, read_write> test_output: array<u32>;

fn point_position(k: u32) -> vec3<f32> {
    let b = 4u + 6u * k;
    return vec3<f32>(bitcast<f32>(test_input[b]), bitcast<f32>(test_input[b + 1u]),
        bitcast<f32>(test_input[b + 2u]));
}

fn point_normal(k: u32) -> vec3<f32> {
    let b = 4u + 6u * k + 3u;
    return vec3<f32>(bitcast<f32>(test_input[b]), bitcast<f32>(test_input[b + 1u]),
        bitcast<f32>(test_input[b + 2u]));
}

// Thread i (point i / T): S samples of light_bvh_sample, 3 words each: the light (NO_LIGHT
// when none was found), the pmf the sample reports, and light_bvh_pmf of that light.
@compute @workgroup_size(64, 1, 1)
fn light_bvh_samples(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let points = test_input[0];
    let samples = test_input[1];
    let per_point = test_input[2];
    if i >= points * per_point {
        return;
    }
    let k = i / per_point;
    let p = point_position(k);
    let n = point_normal(k);
    var rng = rng_for_pixel(i, 0u, test_input[3], 0u);
    for (var s = 0u; s < samples; s++) {
        let c = light_bvh_sample(p, n, &rng);
        let o = 3u * (i * samples + s);
        test_output[o] = select(NO_LIGHT, c.light, c.pmf > 0.0);
        test_output[o + 1u] = bitcast<u32>(c.pmf);
        test_output[o + 2u] = bitcast<u32>(select(0.0, light_bvh_pmf(p, n, c.light), c.pmf > 0.0));
    }
}

// Thread i: light_bvh_pmf of light i % L at point i / L (L lights).
@compute @workgroup_size(64, 1, 1)
fn light_bvh_pmfs(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let count = arrayLength(&lights);
    if i >= test_input[0] * count {
        return;
    }
    let k = i / count;
    test_output[i] = bitcast<u32>(light_bvh_pmf(point_position(k), point_normal(k), i % count));
}
