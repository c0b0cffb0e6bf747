//! The experiments' target functions: masked sinusoids with exact integrals.

use serde::Serialize;

/// A target function `p(x) = offset + amplitude sin(frequency x + phase)` on `domain` minus
/// the `occluded` intervals, and 0 elsewhere: every target of the experiments is one.
///
/// `offset > |amplitude|`, so the function is positive wherever it is not masked: its zeros
/// are steps, like those visibility puts into a renderer's target. (A target that crosses 0
/// continuously inside another pixel's support makes the naive weights' estimator heavy-tailed:
/// with the neighbour's p_hat going linearly to 0 where the pixel's stays positive, the ratio
/// p_hat_q / p_hat_neighbour in the resampling weight has infinite variance.) Integrals over
/// any interval are exact: the antiderivative summed over the visible pieces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SineTarget {
    pub offset: f64,
    pub amplitude: f64,
    /// Angular frequency; must not be 0.
    pub frequency: f64,
    pub phase: f64,
    /// The interval [lo, hi] outside which the function is 0.
    pub domain: (f64, f64),
    /// Open intervals inside `domain` where the function is 0, sorted and disjoint.
    pub occluded: Vec<(f64, f64)>,
}

impl SineTarget {
    /// An antiderivative of the unmasked sinusoid.
    fn antiderivative(&self, x: f64) -> f64 {
        self.offset * x - self.amplitude / self.frequency * (self.frequency * x + self.phase).cos()
    }

    /// The function's value at `x`.
    pub fn eval(&self, x: f64) -> f64 {
        let (lo, hi) = self.domain;
        let visible = (lo..=hi).contains(&x) && !self.occluded.iter().any(|&(a, b)| a < x && x < b);
        if visible {
            self.offset + self.amplitude * (self.frequency * x + self.phase).sin()
        } else {
            0.0
        }
    }

    /// The closed intervals where the function is positive, in order.
    pub fn visible_intervals(&self) -> Vec<(f64, f64)> {
        let mut pieces = Vec::with_capacity(self.occluded.len() + 1);
        let mut start = self.domain.0;
        for &(a, b) in &self.occluded {
            if a > start {
                pieces.push((start, a.min(self.domain.1)));
            }
            start = start.max(b);
        }
        if start < self.domain.1 {
            pieces.push((start, self.domain.1));
        }
        pieces
    }

    /// The exact integral over [a, b].
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        assert!(self.frequency != 0.0, "frequency must not be 0");
        debug_assert!(
            self.offset > self.amplitude.abs(),
            "the sinusoid must be positive"
        );
        self.visible_intervals()
            .into_iter()
            .map(|(lo, hi)| (lo.max(a), hi.min(b)))
            .filter(|(lo, hi)| lo < hi)
            .map(|(lo, hi)| self.antiderivative(hi) - self.antiderivative(lo))
            .sum()
    }

    /// The integral over the whole domain.
    pub fn total(&self) -> f64 {
        self.integral(self.domain.0, self.domain.1)
    }

    /// The normalised density `p(x) / total`.
    pub fn pdf(&self, x: f64) -> f64 {
        self.eval(x) / self.total()
    }

    /// The x in the domain with `integral(lo, x) = q * total` (bisection to f64 resolution).
    pub fn quantile(&self, q: f64) -> f64 {
        let target = q.clamp(0.0, 1.0) * self.total();
        let (mut lo, mut hi) = self.domain;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.integral(self.domain.0, mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// The target of experiments 1 and 2: `4 + 2 sin(2x)` on [0, 10].
pub fn experiment1_target() -> SineTarget {
    SineTarget {
        offset: 4.0,
        amplitude: 2.0,
        frequency: 2.0,
        phase: 0.0,
        domain: (0.0, 10.0),
        occluded: Vec::new(),
    }
}
