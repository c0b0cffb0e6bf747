// Test kernel: the MIS weights of lib/mis.wgsl over random inputs, against
// restir_math::gris::mis_weight (tests/gpu/kernels.rs). Case c reads MIS_CASE_WORDS words from
// test_input at c * MIS_CASE_WORDS: bias code, input count, i, then M[MAX_INPUTS] and
// p_hat[MAX_INPUTS] as f32 bit patterns; it writes the weight's bits to test_output[c].
#import types
#import mis

@group(3) @binding(0) var<storage, read> test_input: array<u32>;
@group(3) @binding(1) var<storage, read_write> test_output: array<u32>;

const MIS_CASE_WORDS: u32 = 3u + 2u * MAX_INPUTS;

@compute @workgroup_size(64, 1, 1)
fn mis_weights(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = gid.x;
    if c >= arrayLength(&test_output) {
        return;
    }
    let base = c * MIS_CASE_WORDS;
    let mode = test_input[base];
    var w: WeightInputs;
    w.count = test_input[base + 1u];
    let i = test_input[base + 2u];
    for (var j = 0u; j < MAX_INPUTS; j++) {
        w.m[j] = bitcast<f32>(test_input[base + 3u + j]);
        w.p[j] = bitcast<f32>(test_input[base + 3u + MAX_INPUTS + j]);
    }
    test_output[c] = bitcast<u32>(weight_of(mode, mode == BIAS_NONE, &w, i));
}
