// The 32-bit-state PCG generator (LCG step + RXS-M-XS permutation), line for line the same as
// crates/restir-math/src/rng.rs; the GPU-vs-CPU kernel test checks they agree bit for bit.

const PCG_MULTIPLIER: u32 = 747796405u;
const PCG_INCREMENT: u32 = 2891336453u;

fn pcg_permute(state: u32) -> u32 {
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn pcg_hash(v: u32) -> u32 {
    return pcg_permute(v * PCG_MULTIPLIER + PCG_INCREMENT);
}

struct Rng {
    state: u32,
}

fn rng_new(seed: u32) -> Rng {
    return Rng(pcg_hash(seed));
}

// Independent streams for every (pixel, iteration, user seed, pass stream).
fn rng_for_pixel(pixel: u32, iteration: u32, seed: u32, stream: u32) -> Rng {
    return rng_new(pixel ^ pcg_hash(iteration ^ pcg_hash(seed ^ pcg_hash(stream))));
}

fn rng_next_u32(rng: ptr<function, Rng>) -> u32 {
    let old = (*rng).state;
    (*rng).state = old * PCG_MULTIPLIER + PCG_INCREMENT;
    return pcg_permute(old);
}

// Uniform in [0, 1): the top 24 bits, exact in f32.
fn rng_next_f32(rng: ptr<function, Rng>) -> f32 {
    return f32(rng_next_u32(rng) >> 8u) * (1.0 / 16777216.0);
}
