//! Weighted reservoir sampling (WRS) in f32: the CPU reference of `shaders/lib/reservoir.wgsl`.
//!
//! A reservoir streams candidates and keeps one of them, each with probability proportional
//! to its weight (Chao's one-element WRS; section 2.2 of the founding document). It is the
//! container of both RIS (candidates with `w = p_hat / p`, [`Reservoir::update`]) and
//! generalised RIS (whole reservoirs as inputs with resampling weights, [`Reservoir::merge`]).
//!
//! The arithmetic is f32 and written out operation by operation, because the WGSL mirrors it
//! and the GPU-vs-CPU tests compare the two bit for bit:
//!
//! ```text
//! update(x, w, u):        w_sum = w_sum + w;  m = m + 1.0;
//!                         take  = w > 0.0 && u * w_sum < w
//! merge(x, w, m_in, u):   w_sum = w_sum + w;  m = m + m_in;
//!                         take  = w > 0.0 && u * w_sum < w
//! finalize_ris(p_hat_y):  W = w_sum / (m * p_hat_y)   (0 unless a sample, m > 0, p_hat_y > 0)
//! finalize_gris(p_hat_y): W = w_sum / p_hat_y         (0 unless a sample and p_hat_y > 0)
//! ```
//!
//! `u` is a uniform in [0, 1) (e.g. [`Pcg32::next_f32`](crate::Pcg32::next_f32)). Because
//! `u < 1`, the first candidate of positive weight is always taken (`u * w < w` in f32 for
//! every normal `w > 0`), and a candidate of weight 0 never is. Compared with the founding
//! document's `update_reservoir` (which tests `u < w / w_sum`), the product form needs no
//! division and no `w_sum == 0` special case.

/// One reservoir: the selected sample `y` (if any), the running weight sum, the number of
/// candidates it has seen (`m`, a float because generalised RIS adds fractional counts and
/// the GPU stores it as f32), and the unbiased contribution weight `W` once finalised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reservoir<S: Copy> {
    /// The selected sample y; `None` while no candidate of positive weight has been seen.
    pub sample: Option<S>,
    /// Sum of all candidate (or resampling) weights streamed so far.
    pub w_sum: f32,
    /// Number of candidates M (for a merge, the sum of the inputs' M).
    pub m: f32,
    /// Unbiased contribution weight W of `sample`: 0 until a `finalize_*` call sets it.
    pub big_w: f32,
}

impl<S: Copy> Default for Reservoir<S> {
    fn default() -> Self {
        Self::empty()
    }
}

impl<S: Copy> Reservoir<S> {
    /// A reservoir that has seen nothing: no sample, `w_sum = m = W = 0`.
    pub const fn empty() -> Self {
        Self {
            sample: None,
            w_sum: 0.0,
            m: 0.0,
            big_w: 0.0,
        }
    }

    /// Streams one RIS candidate `x` of weight `w = p_hat(x) / p(x)` using the uniform `u` in
    /// [0, 1). Returns whether `x` replaced the selected sample.
    ///
    /// Weights must be finite and non-negative (checked in debug builds); a NaN weight poisons
    /// `w_sum` and is never taken.
    #[inline]
    pub fn update(&mut self, x: S, w: f32, u: f32) -> bool {
        debug_assert!(w >= 0.0 && w.is_finite(), "candidate weight {w}");
        debug_assert!((0.0..1.0).contains(&u), "uniform {u} is not in [0, 1)");
        self.w_sum += w;
        self.m += 1.0;
        let take = w > 0.0 && u * self.w_sum < w;
        if take {
            self.sample = Some(x);
        }
        take
    }

    /// The generalised-RIS step: streams input `x` (the sample of another reservoir, `None` if
    /// that reservoir is empty) with resampling weight `resampling_weight` (already including
    /// its MIS weight, see [`crate::gris`]) and candidate count `m`, using the uniform `u` in
    /// [0, 1). Returns whether `x` replaced the selected sample.
    ///
    /// An empty input must carry weight 0 (checked in debug builds): it still adds its `m`.
    /// With `resampling_weight = other.w_sum` and `m = other.m` this is also the classical
    /// merge of two WRS reservoirs over the same stream.
    #[inline]
    pub fn merge(&mut self, x: Option<S>, resampling_weight: f32, m: f32, u: f32) -> bool {
        debug_assert!(
            resampling_weight >= 0.0 && resampling_weight.is_finite(),
            "resampling weight {resampling_weight}"
        );
        debug_assert!(
            x.is_some() || resampling_weight == 0.0,
            "an empty input has resampling weight {resampling_weight}"
        );
        debug_assert!((0.0..1.0).contains(&u), "uniform {u} is not in [0, 1)");
        self.w_sum += resampling_weight;
        self.m += m;
        let take = resampling_weight > 0.0 && u * self.w_sum < resampling_weight;
        if take {
            self.sample = x;
        }
        take
    }

    /// Sets the RIS contribution weight `W = w_sum / (M * p_hat(y))` (Talbot et al. 2005;
    /// equation for W in section 2.1 of the founding document), where `p_hat_y` is the target
    /// at the selected sample. `W` is 0 when there is no sample, `M` is 0 or `p_hat_y` is not
    /// positive: such a reservoir contributes nothing.
    #[inline]
    pub fn finalize_ris(&mut self, p_hat_y: f32) {
        self.big_w = if self.sample.is_some() && self.m > 0.0 && p_hat_y > 0.0 {
            self.w_sum / (self.m * p_hat_y)
        } else {
            0.0
        };
    }

    /// Sets the generalised-RIS contribution weight `W = w_sum / p_hat(y)` (Lin et al. 2022):
    /// the MIS weights m_i are already inside the resampling weights, so there is no 1/M.
    /// `W` is 0 when there is no sample or `p_hat_y` is not positive.
    #[inline]
    pub fn finalize_gris(&mut self, p_hat_y: f32) {
        self.big_w = if self.sample.is_some() && p_hat_y > 0.0 {
            self.w_sum / p_hat_y
        } else {
            0.0
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Pcg32;

    #[test]
    fn fixed_stream_gives_exact_state() {
        // Hand-computed: every value below is exact in f32, so this pins the arithmetic.
        let mut r = Reservoir::empty();
        assert!(r.update(0u32, 0.5, 0.9)); // w_sum 0.5: 0.45 < 0.5, first positive is taken
        assert!(!r.update(1, 0.0, 0.0)); // weight 0 is never taken, even with u = 0
        assert!(r.update(2, 2.0, 0.1)); // w_sum 2.5: 0.25 < 2
        assert!(!r.update(3, 1.5, 0.95)); // w_sum 4: 3.8 >= 1.5
        assert_eq!(r.sample, Some(2));
        assert_eq!((r.w_sum, r.m), (4.0, 4.0));
        r.finalize_ris(2.0);
        assert_eq!(r.big_w, 0.5); // 4 / (4 * 2)
        r.finalize_gris(2.0);
        assert_eq!(r.big_w, 2.0); // 4 / 2
    }

    #[test]
    fn first_positive_candidate_is_always_taken() {
        let largest_u = 1.0 - f32::EPSILON / 2.0; // the largest f32 below 1
        for w in [1e-30f32, 1e-3, 0.7, 1.0, 3.0, 1e30] {
            let mut r = Reservoir::empty();
            assert!(!r.update(0u32, 0.0, 0.0));
            assert!(r.update(1, w, largest_u), "w = {w}");
            assert_eq!(r.sample, Some(1));
        }
    }

    #[test]
    fn empty_or_zero_target_gives_zero_weight() {
        let mut r: Reservoir<u32> = Reservoir::empty();
        r.finalize_ris(1.0);
        assert_eq!(r.big_w, 0.0);
        r.update(0, 0.0, 0.5);
        r.finalize_ris(1.0);
        assert_eq!((r.sample, r.m, r.big_w), (None, 1.0, 0.0));
        r.update(1, 2.0, 0.5);
        r.finalize_ris(0.0);
        assert_eq!(r.big_w, 0.0);
        r.finalize_gris(0.0);
        assert_eq!(r.big_w, 0.0);
        // An empty input still counts its candidates.
        assert!(!r.merge(None, 0.0, 5.0, 0.0));
        assert_eq!((r.sample, r.m), (Some(1), 7.0));
    }

    /// Chi-square of how often each candidate ends up selected against w_i / sum w.
    fn selection_chi_square(counts: &[u64], weights: &[f32], trials: u64) -> f64 {
        let total: f64 = weights.iter().map(|&w| w as f64).sum();
        counts
            .iter()
            .zip(weights)
            .filter(|(_, &w)| w > 0.0)
            .map(|(&c, &w)| {
                let e = trials as f64 * w as f64 / total;
                (c as f64 - e).powi(2) / e
            })
            .sum()
    }

    const WEIGHTS: [f32; 8] = [1.0, 0.0, 3.0, 0.5, 7.0, 2.0, 0.25, 4.0];

    #[test]
    fn update_selects_proportionally_to_weight() {
        let mut counts = [0u64; WEIGHTS.len()];
        let mut rng = Pcg32::new(11);
        let trials = 200_000;
        for _ in 0..trials {
            let mut r = Reservoir::empty();
            for (i, &w) in WEIGHTS.iter().enumerate() {
                r.update(i, w, rng.next_f32());
            }
            counts[r.sample.unwrap()] += 1;
        }
        assert_eq!(counts[1], 0, "a zero-weight candidate was selected");
        // 6 degrees of freedom (7 positive weights): 22.46 is the 0.1% quantile.
        let chi2 = selection_chi_square(&counts, &WEIGHTS, trials);
        assert!(chi2 < 22.46, "chi2 = {chi2}, counts {counts:?}");
    }

    #[test]
    fn merging_two_halves_selects_like_one_stream() {
        // Two reservoirs over halves of the candidates, merged with weight w_sum and count M,
        // must select with the same probabilities as one reservoir over all of them.
        let mut counts = [0u64; WEIGHTS.len()];
        let mut rng = Pcg32::new(12);
        let trials = 200_000;
        for _ in 0..trials {
            let (mut a, mut b) = (Reservoir::empty(), Reservoir::empty());
            for (i, &w) in WEIGHTS.iter().enumerate() {
                let half = if i < 3 { &mut a } else { &mut b };
                half.update(i, w, rng.next_f32());
            }
            let mut merged = Reservoir::empty();
            merged.merge(a.sample, a.w_sum, a.m, rng.next_f32());
            merged.merge(b.sample, b.w_sum, b.m, rng.next_f32());
            assert_eq!(merged.m, WEIGHTS.len() as f32);
            counts[merged.sample.unwrap()] += 1;
        }
        let chi2 = selection_chi_square(&counts, &WEIGHTS, trials);
        assert!(chi2 < 22.46, "chi2 = {chi2}, counts {counts:?}");
    }

    #[test]
    fn ris_weight_estimates_the_integral() {
        // Target p_hat(x) = x on [0, 1) with uniform candidates: E[p_hat(y) W] = 1/2, and
        // f(y) W with f = x^2 estimates 1/3 (W approximates 1 / (p_hat(y) / 0.5)).
        let mut rng = Pcg32::new(13);
        let runs = 40_000;
        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
        for _ in 0..runs {
            let mut r = Reservoir::empty();
            for _ in 0..8 {
                let x = rng.next_f32();
                r.update(x, x, rng.next_f32());
            }
            let y = r.sample.unwrap_or(0.0);
            r.finalize_ris(y);
            let estimate = (y * y * r.big_w) as f64;
            sum += estimate;
            sum2 += estimate * estimate;
        }
        let mean = sum / runs as f64;
        let std_error = ((sum2 / runs as f64 - mean * mean) / (runs - 1) as f64).sqrt();
        assert!(
            (mean - 1.0 / 3.0).abs() < 4.0 * std_error,
            "mean {mean} +- {std_error}"
        );
    }
}
