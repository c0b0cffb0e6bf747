// Test kernels: the sampling building blocks run over inputs the CPU crate (restir-math) runs
// too, so tests/gpu/kernels.rs can demand the same bits. Words in `test_input`/`test_output` are
// u32; floats travel as their bit patterns.
#import types
#import rng
#import bindings_scene
#import bindings_frame
#import lights
#import reservoir
#import brdf

@group(3) @binding(0) var<storage, read> test_input: array<u32>;
@group(3) @binding(1) var<storage, read_write> test_output: array<u32>;

const RNG_DRAWS: u32 = 8u;

// Thread i: Rng::for_pixel(i, input[0], input[1], input[2]), 8 draws of next_u32, then
// 8 of next_f32 (bit patterns).
@compute @workgroup_size(64, 1, 1)
fn rng_sequence(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let threads = test_input[3];
    if i >= threads {
        return;
    }
    var rng = rng_for_pixel(i, test_input[0], test_input[1], test_input[2]);
    for (var d = 0u; d < RNG_DRAWS; d++) {
        test_output[i * 2u * RNG_DRAWS + d] = rng_next_u32(&rng);
    }
    for (var d = 0u; d < RNG_DRAWS; d++) {
        test_output[i * 2u * RNG_DRAWS + RNG_DRAWS + d] = bitcast<u32>(rng_next_f32(&rng));
    }
}

// Thread i: the scene's alias table sampled with uniforms (input[2i], input[2i+1]).
@compute @workgroup_size(64, 1, 1)
fn alias_sample(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if 2u * i + 1u >= arrayLength(&test_input) {
        return;
    }
    let u1 = bitcast<f32>(test_input[2u * i]);
    let u2 = bitcast<f32>(test_input[2u * i + 1u]);
    test_output[i] = sample_light_index(u1, u2);
}

// Thread i: input[0] = n candidates per reservoir, input[1] = thread count; thread i's words
// start at base = 2 + i (4n + 1): 2n (weight, selection uniform) pairs, then one merge uniform.
// Candidates 0..n stream through reservoir_update into reservoir a, n..2n into b, candidate c
// as "light" c; then a merges b with reservoir_merge (weight = b's w_sum, M = b's M, the merge
// uniform) and is finalised with reservoir_finalize_ris, p_hat(y) = 1 + y.
// Output per thread: (selected light or NO_LIGHT, w_sum, m, big_w).
@compute @workgroup_size(64, 1, 1)
fn reservoir_stream(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = test_input[0];
    let threads = test_input[1];
    if i >= threads {
        return;
    }
    var a = reservoir_empty();
    var b = reservoir_empty();
    let base = 2u + i * (4u * n + 1u);
    for (var c = 0u; c < n; c++) {
        let w = bitcast<f32>(test_input[base + 2u * c]);
        let xi = bitcast<f32>(test_input[base + 2u * c + 1u]);
        reservoir_update(&a, c, 0.0, 0.0, w, xi);
    }
    for (var c = 0u; c < n; c++) {
        let w = bitcast<f32>(test_input[base + 2u * (n + c)]);
        let xi = bitcast<f32>(test_input[base + 2u * (n + c) + 1u]);
        reservoir_update(&b, n + c, 0.0, 0.0, w, xi);
    }
    let merge_xi = bitcast<f32>(test_input[base + 4u * n]);
    reservoir_merge(&a, b, b.w_sum, b.m, merge_xi);
    reservoir_finalize_ris(&a, 1.0 + f32(a.light));
    test_output[4u * i] = a.light;
    test_output[4u * i + 1u] = bitcast<u32>(a.w_sum);
    test_output[4u * i + 2u] = bitcast<u32>(a.m);
    test_output[4u * i + 3u] = bitcast<u32>(a.big_w);
}

// Thread i: the BRDF of brdf.wgsl on BSDF_WORDS input words from i * BSDF_WORDS: base colour
// (3), metallic, roughness, specular, normal (3), wo (3), wi (3), u1, u2, -. Output 8 words:
// f(wo, wi) (3), pdf(wi), the direction sampled with (u1, u2) (3), its pdf.
const BSDF_WORDS: u32 = 20u;

fn input_f32(k: u32) -> f32 {
    return bitcast<f32>(test_input[k]);
}

fn input_vec3(k: u32) -> vec3<f32> {
    return vec3<f32>(input_f32(k), input_f32(k + 1u), input_f32(k + 2u));
}

@compute @workgroup_size(64, 1, 1)
fn bsdf_eval_sample(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let b = i * BSDF_WORDS;
    if b + BSDF_WORDS > arrayLength(&test_input) {
        return;
    }
    let m = MetalRough(input_vec3(b), input_f32(b + 3u), input_f32(b + 4u), input_f32(b + 5u));
    let n = input_vec3(b + 6u);
    let wo = input_vec3(b + 9u);
    let wi = input_vec3(b + 12u);
    let f = brdf_eval(m, n, wo, wi);
    let sampled = bsdf_sample(m, n, wo, input_f32(b + 15u), input_f32(b + 16u));
    let out = array<f32, 8>(f.x, f.y, f.z, bsdf_pdf(m, n, wo, wi), sampled.x, sampled.y, sampled.z,
        bsdf_pdf(m, n, wo, sampled));
    for (var k = 0u; k < 8u; k++) {
        test_output[i * 8u + k] = bitcast<u32>(out[k]);
    }
}
