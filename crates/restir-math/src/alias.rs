//! Walker's alias table (Vose's construction): O(1) sampling of a discrete distribution.
//!
//! The light sampler of every estimator: the host builds it over the lights' emitted power and
//! uploads `prob`, `alias` and `pmf`; `shaders/lib/lights.wgsl` samples it with exactly the
//! arithmetic of [`AliasTable::sample`], so CPU and GPU pick the same index for the same two
//! uniforms.

use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum AliasError {
    #[error("cannot build an alias table over zero weights")]
    Empty,
    #[error("weight {index} is {value}: weights must be finite and non-negative")]
    BadWeight { index: usize, value: f64 },
    #[error("all {0} weights are zero: nothing can be sampled")]
    AllZero(usize),
    #[error("{0} weights are more than an alias table indexed by u32 can hold")]
    TooMany(usize),
}

/// One column per outcome: accept the column's own index with probability `prob[i]`, else
/// take `alias[i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct AliasTable {
    /// Acceptance probability of column i, in [0, 1].
    pub prob: Vec<f32>,
    /// The outcome column i falls back to.
    pub alias: Vec<u32>,
    /// The normalised probability of outcome i (what sampling returns i with).
    pub pmf: Vec<f32>,
}

impl AliasTable {
    /// Builds the table over non-negative weights (not necessarily normalised).
    pub fn new(weights: &[f64]) -> Result<Self, AliasError> {
        let n = weights.len();
        if n == 0 {
            return Err(AliasError::Empty);
        }
        if n > u32::MAX as usize {
            return Err(AliasError::TooMany(n));
        }
        for (index, &value) in weights.iter().enumerate() {
            if !value.is_finite() || value < 0.0 {
                return Err(AliasError::BadWeight { index, value });
            }
        }
        let total: f64 = weights.iter().sum();
        if total <= 0.0 {
            return Err(AliasError::AllZero(n));
        }
        let pmf: Vec<f64> = weights.iter().map(|w| w / total).collect();
        // Vose: scaled probabilities n * p_i split into those below and above 1.
        let mut scaled: Vec<f64> = pmf.iter().map(|p| p * n as f64).collect();
        let mut prob = vec![1.0f64; n];
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| scaled[i] < 1.0);
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            prob[s] = scaled[s];
            alias[s] = l as u32;
            scaled[l] -= 1.0 - scaled[s];
            if scaled[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // Whatever is left has scaled probability 1 up to rounding: it always accepts itself.
        for i in small.into_iter().chain(large) {
            prob[i] = 1.0;
            alias[i] = i as u32;
        }
        Ok(Self {
            prob: prob.into_iter().map(|p| p as f32).collect(),
            alias,
            pmf: pmf.into_iter().map(|p| p as f32).collect(),
        })
    }

    pub fn len(&self) -> usize {
        self.prob.len()
    }

    pub fn is_empty(&self) -> bool {
        self.prob.is_empty()
    }

    /// Samples an outcome from two uniforms in [0, 1). Same arithmetic as the WGSL sampler.
    #[inline]
    pub fn sample(&self, u_column: f32, u_accept: f32) -> u32 {
        let n = self.prob.len() as u32;
        let column = ((u_column * n as f32) as u32).min(n - 1);
        if u_accept < self.prob[column as usize] {
            column
        } else {
            self.alias[column as usize]
        }
    }

    /// The probability that [`sample`](Self::sample) returns `i`.
    #[inline]
    pub fn pmf(&self, i: u32) -> f32 {
        self.pmf[i as usize]
    }

    /// The probability of each outcome implied by the table itself (columns are chosen with
    /// probability 1/n): equal to `pmf` up to rounding when the table is right.
    pub fn implied_pmf(&self) -> Vec<f64> {
        let n = self.len();
        let mut p = vec![0.0f64; n];
        for i in 0..n {
            let accept = self.prob[i] as f64;
            p[i] += accept / n as f64;
            p[self.alias[i] as usize] += (1.0 - accept) / n as f64;
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Pcg32;

    #[test]
    fn implied_pmf_matches_weights() {
        let weights = [1.0, 0.0, 3.0, 0.5, 10.0, 2.0, 0.25];
        let table = AliasTable::new(&weights).unwrap();
        let total: f64 = weights.iter().sum();
        for (i, p) in table.implied_pmf().iter().enumerate() {
            assert!((p - weights[i] / total).abs() < 1e-6, "outcome {i}: {p}");
            assert!((table.pmf(i as u32) as f64 - weights[i] / total).abs() < 1e-7);
        }
    }

    #[test]
    fn sample_frequencies_pass_chi_square() {
        let weights: Vec<f64> = (0..20).map(|i| ((i * 7919) % 13) as f64 + 0.5).collect();
        let table = AliasTable::new(&weights).unwrap();
        let mut counts = vec![0u64; weights.len()];
        let mut rng = Pcg32::new(3);
        let n = 400_000u64;
        for _ in 0..n {
            let (u1, u2) = (rng.next_f32(), rng.next_f32());
            counts[table.sample(u1, u2) as usize] += 1;
        }
        let chi2: f64 = counts
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let e = n as f64 * table.pmf(i as u32) as f64;
                (c as f64 - e).powi(2) / e
            })
            .sum();
        // 19 degrees of freedom: 43.8 is the 0.1% quantile.
        assert!(chi2 < 43.8, "chi2 = {chi2}");
    }

    #[test]
    fn zero_weight_is_never_sampled() {
        let table = AliasTable::new(&[0.0, 1.0, 0.0, 2.0]).unwrap();
        let mut rng = Pcg32::new(1);
        for _ in 0..100_000 {
            let i = table.sample(rng.next_f32(), rng.next_f32());
            assert!(i == 1 || i == 3);
        }
    }

    #[test]
    fn bad_weights_are_errors() {
        assert_eq!(AliasTable::new(&[]), Err(AliasError::Empty));
        assert_eq!(AliasTable::new(&[0.0, 0.0]), Err(AliasError::AllZero(2)));
        assert!(matches!(
            AliasTable::new(&[1.0, f64::NAN]),
            Err(AliasError::BadWeight { index: 1, .. })
        ));
        assert!(matches!(
            AliasTable::new(&[-1.0]),
            Err(AliasError::BadWeight { index: 0, .. })
        ));
    }
}
