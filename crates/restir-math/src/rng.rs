//! The PCG random number generator shared by the CPU reference and the WGSL passes.
//!
//! WGSL has no 64-bit integers, so this is the 32-bit-state member of the PCG family
//! (LCG step + RXS-M-XS output permutation, "pcg" in Jarzynski & Olano, *Hash Functions for
//! GPU Rendering*, JCGT 2020). `shaders/lib/rng.wgsl` is the same code line for line; the
//! GPU-vs-CPU kernel test checks that both produce the same sequence bit for bit.

/// LCG multiplier of the 32-bit PCG.
const PCG_MULTIPLIER: u32 = 747_796_405;
/// LCG increment of the 32-bit PCG.
const PCG_INCREMENT: u32 = 2_891_336_453;

/// The PCG output permutation (RXS-M-XS) applied to one LCG state.
#[inline]
fn permute(state: u32) -> u32 {
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// One LCG step followed by the output permutation: a good 32-bit integer hash.
#[inline]
pub fn pcg_hash(v: u32) -> u32 {
    permute(v.wrapping_mul(PCG_MULTIPLIER).wrapping_add(PCG_INCREMENT))
}

/// A 32-bit-state PCG generator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    pub state: u32,
}

impl Pcg32 {
    /// A generator whose first state is the hash of `seed`.
    pub fn new(seed: u32) -> Self {
        Self {
            state: pcg_hash(seed),
        }
    }

    /// The generator a pass uses for one pixel: independent streams for every
    /// (pixel, iteration, user seed, pass stream) by nested hashing.
    /// Mirrors `rng_for_pixel` in `shaders/lib/rng.wgsl`.
    pub fn for_pixel(pixel: u32, iteration: u32, seed: u32, stream: u32) -> Self {
        let key = pixel ^ pcg_hash(iteration ^ pcg_hash(seed ^ pcg_hash(stream)));
        Self::new(key)
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(PCG_MULTIPLIER).wrapping_add(PCG_INCREMENT);
        permute(old)
    }

    /// A uniform float in [0, 1): the top 24 bits, so every value is exact in f32.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// A uniform double in [0, 1) built from two draws (CPU-only experiments).
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        let hi = (self.next_u32() >> 5) as u64; // 27 bits
        let lo = (self.next_u32() >> 6) as u64; // 26 bits
        ((hi << 26) | lo) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_in_unit_interval_and_uniform() {
        let mut rng = Pcg32::new(7);
        let n = 200_000;
        let mut bins = [0u32; 10];
        for _ in 0..n {
            let u = rng.next_f32();
            assert!((0.0..1.0).contains(&u));
            bins[(u * 10.0) as usize] += 1;
        }
        // Chi-square with 9 degrees of freedom: 27.9 is the 0.1% quantile.
        let expected = n as f64 / 10.0;
        let chi2: f64 = bins
            .iter()
            .map(|&b| (b as f64 - expected).powi(2) / expected)
            .sum();
        assert!(chi2 < 27.9, "chi2 = {chi2}");
    }

    #[test]
    fn streams_differ() {
        let a = Pcg32::for_pixel(0, 0, 0, 0).next_u32();
        let b = Pcg32::for_pixel(1, 0, 0, 0).next_u32();
        let c = Pcg32::for_pixel(0, 1, 0, 0).next_u32();
        let d = Pcg32::for_pixel(0, 0, 0, 1).next_u32();
        assert!(a != b && a != c && a != d && b != c);
    }
}
