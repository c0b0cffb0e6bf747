//! Generalised resampled importance sampling (GRIS, Lin et al. 2022) with the bias-correction
//! modes of docs/ESTIMATORS.md: the CPU reference of the spatial-reuse pass.
//!
//! # What is computed
//! Input i is a reservoir from pixel i: a sample `X_i` (or none), its unbiased contribution
//! weight `W_i` (for any g, E[g(X_i) W_i] = integral of g over the support Omega_i of X_i) and
//! its candidate count `M_i`, together with that pixel's target function `p_hat_i`. Input 0 is
//! the canonical one: the reservoir of the pixel q that is being shaded. [`combine`] resamples
//! one of the inputs with resampling weights
//!
//! ```text
//! w_i = m_i(X_i) * p_hat_q(X_i) * W_i,      Y = X_i with probability w_i / sum_j w_j,
//! W   = (sum_j w_j) / p_hat_q(Y),           M = sum_j M_j,
//! ```
//!
//! so that f(Y) W estimates the integral of f at pixel q. Its expectation is
//! `sum_i integral over Omega_i of m_i(x) f(x) dx`: the estimator is unbiased exactly when the
//! MIS weights of the inputs that can produce x sum to 1 wherever f(x) != 0. The modes
//! ([`BiasMode`]) are different choices of m_i; [`mis_weight`] computes them.
//!
//! Every p_hat_j in an m_i is pixel j's *own* target, visibility included: an input whose
//! target is 0 at x cannot have produced x, and it is exactly that information which the
//! unbiased modes need. (In the renderer that is a shadow ray per evaluation.)
//!
//! # Arithmetic
//! All in f32, in the order written in each function's documentation, so that the WGSL can
//! mirror it; 0/0 is 0 everywhere (an input that nobody could have produced gets weight 0).

use std::fmt;
use std::str::FromStr;

use thiserror::Error;

use crate::reservoir::Reservoir;
use crate::rng::Pcg32;

/// How the MIS weights m_i of generalised RIS are chosen (docs/ESTIMATORS.md,
/// "Bias-correction modes").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BiasMode {
    /// m_i = M_i / sum_j M_j, independent of x: the original biased combination (Bitterli et
    /// al. 2020, Algorithm 4). Darkens wherever a neighbour cannot produce the pixel's samples.
    None,
    /// The 1/Z correction: m_i(x) = M_i [p_hat_i(x) > 0] / sum_j M_j [p_hat_j(x) > 0].
    Naive,
    /// Generalised balance heuristic: m_i(x) = M_i p_hat_i(x) / sum_j M_j p_hat_j(x).
    Mis,
    /// [`BiasMode::Mis`] over the neighbours that passed the similarity heuristic (relative
    /// depth difference < 0.1, normal dot > cos 25 degrees). The filter is the caller's
    /// business: rejected neighbours are simply not inputs, so here it computes what `Mis` does.
    Hmis,
    /// Pairwise MIS between the canonical input and each of the k neighbours: O(k) target
    /// evaluations instead of the O(k^2) of `Naive` and `Mis`. See [`pairwise_neighbour_weight`].
    Pairwise,
    /// The balance heuristic of [`BiasMode::Mis`] evaluated after the selection (Bitterli et
    /// al. 2020's unbiased algorithm, RTXDI's ray-traced bias correction): inputs are selected
    /// with weights M_i p_hat_q(X_i) W_i, and only the selected Y is evaluated at every
    /// input, W = w_sum m_s(Y) / (M_s p_hat_q(Y)). O(k) targets, one per input.
    PostMis,
}

impl BiasMode {
    /// Every mode, in the order of the CLI's list.
    pub const ALL: [BiasMode; 6] = [
        BiasMode::None,
        BiasMode::Naive,
        BiasMode::Mis,
        BiasMode::Hmis,
        BiasMode::Pairwise,
        BiasMode::PostMis,
    ];

    /// The mode's name on the command line and in reports.
    pub const fn name(self) -> &'static str {
        match self {
            BiasMode::None => "none",
            BiasMode::Naive => "naive",
            BiasMode::Mis => "mis",
            BiasMode::Hmis => "hmis",
            BiasMode::Pairwise => "pairwise",
            BiasMode::PostMis => "post-mis",
        }
    }

    /// Whether the mode's weights sum to 1 wherever the canonical target is positive, which
    /// makes [`combine`] unbiased (given unbiased inputs and targets that include visibility).
    pub const fn is_unbiased(self) -> bool {
        !matches!(self, BiasMode::None)
    }
}

impl fmt::Display for BiasMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A bias-mode name that is not one of `none naive mis hmis pairwise post-mis`.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error(
    "unknown bias correction `{0}`: expected one of none, naive, mis, hmis, pairwise, post-mis"
)]
pub struct ParseBiasModeError(pub String);

impl FromStr for BiasMode {
    type Err = ParseBiasModeError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        BiasMode::ALL
            .into_iter()
            .find(|mode| mode.name() == s)
            .ok_or_else(|| ParseBiasModeError(s.to_owned()))
    }
}

/// One input of [`combine`]: a reservoir's sample, its unbiased contribution weight `W_i` and
/// its candidate count `M_i`. The input's target function is passed separately.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrisInput<S> {
    /// X_i, or `None` for an empty reservoir (it still counts its `m`).
    pub sample: Option<S>,
    /// W_i: the input's unbiased contribution weight (0 for an occluded or empty sample).
    pub big_w: f32,
    /// M_i: the number of candidates behind the input.
    pub m: f32,
}

impl<S: Copy> From<&Reservoir<S>> for GrisInput<S> {
    /// The input of a finalised reservoir.
    fn from(r: &Reservoir<S>) -> Self {
        Self {
            sample: r.sample,
            big_w: r.big_w,
            m: r.m,
        }
    }
}

/// `num / den`, with 0/0 (and anything over 0) taken as 0.
#[inline]
fn ratio(num: f32, den: f32) -> f32 {
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// Pairwise MIS weight of neighbour i (of k >= 1) at x:
///
/// ```text
/// a = m_i * p_i;   c = (m_canonical / k) * p_canonical;   m_i(x) = a / (a + c) / k
/// ```
///
/// with `p_i = p_hat_i(x)`, `p_canonical = p_hat_0(x)`; 0 when `a + c` is 0.
///
/// # Why the pairwise weights sum to 1
/// Write a_i = M_i p_hat_i(x) for the neighbours i = 1..k and c = (M_0 / k) p_hat_0(x). The
/// neighbours get m_i = (1/k) a_i / (a_i + c) and the canonical input gets
/// m_0 = (1/k) sum_i c / (a_i + c) (see [`pairwise_canonical_weight`]), hence
///
/// ```text
/// m_0 + sum_i m_i = (1/k) sum_i (c + a_i) / (a_i + c) = (1/k) k = 1
/// ```
///
/// whenever every a_i + c > 0, which holds wherever p_hat_0(x) > 0 (and M_0 > 0) because
/// a_i >= 0. Where p_hat_0(x) = 0 a pair with a_i = 0 contributes 0/0 = 0 instead of 1/k, but
/// the shaded pixel's integrand is 0 there as well. Every m_i is non-negative and 0 wherever
/// p_hat_i(x) = 0, so no input is credited with samples it cannot produce: [`combine`] with
/// `target_q = p_hat_0` is unbiased. Each pair costs two target evaluations (p_hat_0 and
/// p_hat_i at the pair's samples), so k neighbours cost O(k) instead of the O(k^2) of the
/// balance heuristic. For k = 1 the weights are exactly the balance heuristic's.
#[inline]
pub fn pairwise_neighbour_weight(
    k: f32,
    m_canonical: f32,
    m_i: f32,
    p_canonical: f32,
    p_i: f32,
) -> f32 {
    let a = m_i * p_i;
    let c = (m_canonical / k) * p_canonical;
    ratio(a, a + c) / k
}

/// Pairwise MIS weight of the canonical input at x, from the canonical `(M_0, p_hat_0(x))`
/// and each neighbour's `(M_i, p_hat_i(x))`:
///
/// ```text
/// c = (m_canonical / k) * p_canonical;   m_0(x) = (sum_i c / (m_i * p_i + c)) / k
/// ```
///
/// summed in neighbour order; each 0/0 term is 0; with no neighbours (k = 0) m_0 = 1.
/// See [`pairwise_neighbour_weight`] for why the weights sum to 1.
pub fn pairwise_canonical_weight(
    m_canonical: f32,
    p_canonical: f32,
    neighbours: impl ExactSizeIterator<Item = (f32, f32)>,
) -> f32 {
    let k = neighbours.len() as f32;
    if k == 0.0 {
        return 1.0;
    }
    let c = (m_canonical / k) * p_canonical;
    let sum: f32 = neighbours.map(|(m_i, p_i)| ratio(c, m_i * p_i + c)).sum();
    sum / k
}

/// The MIS weight m_i(x) of input `i` under `mode`, given every input's candidate count
/// `m[j] = M_j` and target value `p_hat_at_x[j] = p_hat_j(x)` at the sample x in question.
/// Input 0 is the canonical one. (x itself is not needed: the p_hat_j(x) carry it.)
///
/// ```text
/// none:      m[i] / sum_j m[j]
/// naive:     (p_i > 0 ? m[i] : 0) / sum_j (p_j > 0 ? m[j] : 0)
/// mis, hmis: (m[i] * p_i) / sum_j (m[j] * p_j)
/// pairwise:  pairwise_canonical_weight (i = 0) or pairwise_neighbour_weight, k = n - 1
/// ```
///
/// sums in index order, 0/0 = 0. [`combine`] computes the same values but evaluates only the
/// targets a mode needs (pairwise reads p_hat_at_x[0] and p_hat_at_x[i] for a neighbour).
///
/// # Panics
/// If `m` and `p_hat_at_x` differ in length or `i` is out of range.
pub fn mis_weight(mode: BiasMode, i: usize, m: &[f32], p_hat_at_x: &[f32]) -> f32 {
    assert_eq!(m.len(), p_hat_at_x.len(), "one M and one p_hat per input");
    assert!(i < m.len(), "input {i} of {}", m.len());
    match mode {
        BiasMode::None => ratio(m[i], m.iter().sum()),
        BiasMode::Naive => {
            let counted = |j: usize| if p_hat_at_x[j] > 0.0 { m[j] } else { 0.0 };
            ratio(counted(i), (0..m.len()).map(counted).sum())
        }
        BiasMode::Mis | BiasMode::Hmis | BiasMode::PostMis => {
            let den: f32 = m.iter().zip(p_hat_at_x).map(|(mj, pj)| mj * pj).sum();
            ratio(m[i] * p_hat_at_x[i], den)
        }
        BiasMode::Pairwise => {
            if i == 0 {
                let neighbours = m[1..].iter().copied().zip(p_hat_at_x[1..].iter().copied());
                pairwise_canonical_weight(m[0], p_hat_at_x[0], neighbours)
            } else {
                let k = (m.len() - 1) as f32;
                pairwise_neighbour_weight(k, m[0], m[i], p_hat_at_x[0], p_hat_at_x[i])
            }
        }
    }
}

/// Generalised RIS over `inputs` (input 0 canonical) for the pixel whose target is `target_q`
/// (in spatial reuse that is `targets[0]`, passed again), returning the finalised reservoir:
/// the selected `Y`, `w_sum`, `M = sum M_i` and `W = w_sum / p_hat_q(Y)`.
///
/// `targets[j]` is input j's own target p_hat_j; a mode evaluates only the ones it needs:
/// `none` none of them, `naive`/`mis`/`hmis` all n at each input's sample (n^2), `pairwise`
/// k + 1 at the canonical sample and 2 at each neighbour's (3k + 1). `target_q` is evaluated
/// once per non-empty input. One uniform is drawn per input, in input order, whether or not the
/// input is empty, so the GPU consumes the same random numbers. The resampling weight is
/// `(m_i(X_i) * p_hat_q(X_i)) * W_i` and each step is [`Reservoir::merge`].
///
/// # Panics
/// If `targets` does not have one target per input.
pub fn combine<S: Copy>(
    mode: BiasMode,
    inputs: &[GrisInput<S>],
    targets: &[&dyn Fn(S) -> f32],
    target_q: &dyn Fn(S) -> f32,
    rng: &mut Pcg32,
) -> Reservoir<S> {
    assert_eq!(inputs.len(), targets.len(), "one target function per input");
    if mode == BiasMode::PostMis {
        return combine_post_selection(inputs, targets, target_q, rng);
    }
    let n = inputs.len();
    let m: Vec<f32> = inputs.iter().map(|input| input.m).collect();
    let mut p_hat_at_x = vec![0.0f32; n];
    let mut out = Reservoir::empty();
    let mut p_q_selected = 0.0f32;
    for (i, input) in inputs.iter().enumerate() {
        let u = rng.next_f32();
        let (weight, p_q) = match input.sample {
            None => (0.0, 0.0),
            Some(x) => {
                let m_i = match mode {
                    BiasMode::None => mis_weight(mode, i, &m, &p_hat_at_x),
                    BiasMode::PostMis => unreachable!("combined after the selection"),
                    BiasMode::Naive | BiasMode::Mis | BiasMode::Hmis => {
                        for (p, target) in p_hat_at_x.iter_mut().zip(targets) {
                            *p = target(x);
                        }
                        mis_weight(mode, i, &m, &p_hat_at_x)
                    }
                    BiasMode::Pairwise if i == 0 => {
                        let p0 = targets[0](x);
                        let neighbours = (1..n).map(|j| (m[j], targets[j](x)));
                        pairwise_canonical_weight(m[0], p0, neighbours)
                    }
                    BiasMode::Pairwise => pairwise_neighbour_weight(
                        (n - 1) as f32,
                        m[0],
                        m[i],
                        targets[0](x),
                        targets[i](x),
                    ),
                };
                let p_q = target_q(x);
                ((m_i * p_q) * input.big_w, p_q)
            }
        };
        if out.merge(input.sample, weight, input.m, u) {
            p_q_selected = p_q;
        }
    }
    out.finalize_gris(p_q_selected);
    out
}

/// [`combine`] for [`BiasMode::PostMis`]: selection by M_i p_hat_q(X_i) W_i (one uniform per
/// input, as [`combine`] draws them), then the balance-heuristic weight of the selected input s
/// at Y from every input's target, W = w_sum m_s(Y) / (M_s p_hat_q(Y)). Unbiased:
/// E[f(Y) W] = E[sum_s f(X_s) m_s(X_s) W_s] = sum_s integral f m_s = integral f.
fn combine_post_selection<S: Copy>(
    inputs: &[GrisInput<S>],
    targets: &[&dyn Fn(S) -> f32],
    target_q: &dyn Fn(S) -> f32,
    rng: &mut Pcg32,
) -> Reservoir<S> {
    let m: Vec<f32> = inputs.iter().map(|input| input.m).collect();
    let mut out = Reservoir::empty();
    let (mut selected, mut p_q_selected) = (0, 0.0f32);
    for (i, input) in inputs.iter().enumerate() {
        let u = rng.next_f32();
        let p_q = input.sample.map_or(0.0, target_q);
        let weight = (input.m * p_q) * input.big_w;
        if out.merge(input.sample, weight, input.m, u) {
            (selected, p_q_selected) = (i, p_q);
        }
    }
    out.big_w = match out.sample {
        Some(y) if p_q_selected > 0.0 => {
            let p: Vec<f32> = targets.iter().map(|t| t(y)).collect();
            let m_s = mis_weight(BiasMode::Mis, selected, &m, &p);
            out.w_sum * m_s / (m[selected] * p_q_selected)
        }
        _ => 0.0,
    };
    out
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;

    #[test]
    fn names_round_trip() {
        for mode in BiasMode::ALL {
            assert_eq!(mode.to_string().parse::<BiasMode>(), Ok(mode));
        }
        let names: Vec<String> = BiasMode::ALL.iter().map(|m| m.to_string()).collect();
        assert_eq!(
            names,
            ["none", "naive", "mis", "hmis", "pairwise", "post-mis"]
        );
        let err = "MIS".parse::<BiasMode>().unwrap_err();
        assert_eq!(err, ParseBiasModeError("MIS".into()));
        assert!(err
            .to_string()
            .contains("none, naive, mis, hmis, pairwise, post-mis"));
    }

    /// Random (M_j, p_hat_j(x)) configurations: 1 to 8 inputs, about a third of the targets
    /// exactly zero, some counts zero, magnitudes over several decades.
    fn random_configurations(count: usize) -> Vec<(Vec<f32>, Vec<f32>)> {
        let mut rng = Pcg32::new(21);
        (0..count)
            .map(|_| {
                let n = 1 + (rng.next_u32() % 8) as usize;
                let m = (0..n)
                    .map(|_| match rng.next_u32() % 10 {
                        0 => 0.0,
                        1 => 0.5 + rng.next_f32(),
                        _ => (1 + rng.next_u32() % 32) as f32,
                    })
                    .collect();
                let p = (0..n)
                    .map(|_| {
                        if rng.next_u32().is_multiple_of(3) {
                            0.0
                        } else {
                            10f32.powf(6.0 * rng.next_f32() - 3.0)
                        }
                    })
                    .collect();
                (m, p)
            })
            .collect()
    }

    #[test]
    fn unbiased_weights_are_a_partition_of_unity() {
        for (m, p) in random_configurations(20_000) {
            let n = m.len();
            for mode in BiasMode::ALL {
                let w: Vec<f32> = (0..n).map(|i| mis_weight(mode, i, &m, &p)).collect();
                let sum: f32 = w.iter().sum();
                assert!(w.iter().all(|&wi| wi >= 0.0), "{mode}: {w:?}");
                let covered = match mode {
                    BiasMode::None => m.iter().any(|&mj| mj > 0.0),
                    BiasMode::Naive | BiasMode::Mis | BiasMode::Hmis | BiasMode::PostMis => {
                        (0..n).any(|j| m[j] > 0.0 && p[j] > 0.0)
                    }
                    // Pairwise needs the canonical input itself to cover x.
                    BiasMode::Pairwise => n == 1 || (m[0] > 0.0 && p[0] > 0.0),
                };
                let expected = if covered { 1.0 } else { 0.0 };
                let pairwise_uncovered = mode == BiasMode::Pairwise && !covered;
                if !pairwise_uncovered {
                    assert!(
                        (sum - expected).abs() < 1e-5,
                        "{mode}: sum {sum} for M {m:?}, p_hat {p:?}"
                    );
                }
                if mode.is_unbiased() {
                    // No input is credited with a sample that its target rules out.
                    for i in 0..n {
                        if p[i] == 0.0 && !(mode == BiasMode::Pairwise && n == 1) {
                            assert_eq!(w[i], 0.0, "{mode}: input {i}, M {m:?}, p {p:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn pairwise_is_the_balance_heuristic_for_one_neighbour_or_equal_inputs() {
        for (m, p) in random_configurations(2_000) {
            if m.len() == 2 {
                for i in 0..2 {
                    let pw = mis_weight(BiasMode::Pairwise, i, &m, &p);
                    let mis = mis_weight(BiasMode::Mis, i, &m, &p);
                    assert!((pw - mis).abs() < 1e-6, "M {m:?} p {p:?}: {pw} vs {mis}");
                }
            }
        }
        let (m, p) = ([4.0f32; 5], [0.25f32; 5]);
        for i in 0..5 {
            let pw = mis_weight(BiasMode::Pairwise, i, &m, &p);
            assert!((pw - 0.2).abs() < 1e-6, "input {i}: {pw}");
        }
        // With unequal inputs pairwise is a different heuristic (this is not a tautology).
        let (m, p) = ([4.0f32, 1.0, 8.0], [1.0f32, 3.0, 0.5]);
        let pw = mis_weight(BiasMode::Pairwise, 1, &m, &p);
        let mis = mis_weight(BiasMode::Mis, 1, &m, &p);
        assert!((pw - mis).abs() > 1e-2, "{pw} vs {mis}");
    }

    /// A 1-D test pixel: target p_hat(x) on [lo, hi] (zero outside), uniform candidates there.
    struct Pixel {
        lo: f32,
        hi: f32,
        m: u32,
        target: fn(f32) -> f32,
    }

    impl Pixel {
        fn p_hat(&self, x: f32) -> f32 {
            if (self.lo..=self.hi).contains(&x) {
                (self.target)(x)
            } else {
                0.0
            }
        }
    }

    /// Three pixels whose domains and zeros differ; pixel 0 is the shaded (canonical) one and
    /// its integrand is its target, with integral of (1 + x) over [0, 2] = 4.
    fn pixels() -> [Pixel; 3] {
        [
            Pixel {
                lo: 0.0,
                hi: 2.0,
                m: 8,
                target: |x| 1.0 + x,
            },
            Pixel {
                lo: 1.0,
                hi: 3.0,
                m: 4,
                target: |x| 3.0 - x,
            },
            Pixel {
                lo: 0.5,
                hi: 2.5,
                m: 16,
                target: |x| (x - 1.2).max(0.0),
            },
        ]
    }
    const TRUTH: f64 = 4.0;

    /// E[f(Y) W] = sum_i integral over supp(p_hat_i) of m_i(x) f(x) dx, by the midpoint rule.
    fn expected_estimate(mode: BiasMode) -> f64 {
        let px = pixels();
        let m: Vec<f32> = px.iter().map(|p| p.m as f32).collect();
        let (lo, hi, steps) = (0.0f64, 3.0f64, 300_000);
        let dx = (hi - lo) / steps as f64;
        let mut total = 0.0;
        for s in 0..steps {
            let x = (lo + (s as f64 + 0.5) * dx) as f32;
            let p: Vec<f32> = px.iter().map(|pixel| pixel.p_hat(x)).collect();
            let f = p[0] as f64;
            for i in 0..px.len() {
                if p[i] > 0.0 {
                    total += mis_weight(mode, i, &m, &p) as f64 * f * dx;
                }
            }
        }
        total
    }

    #[test]
    fn expected_value_is_exact_for_unbiased_modes_and_low_for_none() {
        for mode in BiasMode::ALL {
            let e = expected_estimate(mode);
            if mode.is_unbiased() {
                assert!((e - TRUTH).abs() < 1e-3, "{mode}: {e}");
            } else {
                // Closed form: (8*4 + 4*2.5 + 16*2.08) / 28 = 2.6886 (1/M over all inputs).
                assert!((e - 75.28 / 28.0).abs() < 1e-3, "{mode}: {e}");
            }
        }
    }

    /// Streams `pixel.m` uniform candidates through a reservoir and finalises it.
    fn ris(pixel: &Pixel, rng: &mut Pcg32) -> Reservoir<f32> {
        let pdf = 1.0 / (pixel.hi - pixel.lo);
        let mut r = Reservoir::empty();
        for _ in 0..pixel.m {
            let x = pixel.lo + (pixel.hi - pixel.lo) * rng.next_f32();
            r.update(x, pixel.p_hat(x) / pdf, rng.next_f32());
        }
        let p_hat_y = r.sample.map_or(0.0, |y| pixel.p_hat(y));
        r.finalize_ris(p_hat_y);
        r
    }

    #[test]
    fn spatial_reuse_across_domains_is_unbiased_except_with_none() {
        let px = pixels();
        let closures: Vec<Box<dyn Fn(f32) -> f32 + '_>> = px
            .iter()
            .map(|p| Box::new(move |x| p.p_hat(x)) as Box<dyn Fn(f32) -> f32>)
            .collect();
        let targets: Vec<&dyn Fn(f32) -> f32> = closures.iter().map(|b| b.as_ref()).collect();
        let runs = 20_000;
        for mode in BiasMode::ALL {
            let mut rng = Pcg32::new(22);
            let (mut sum, mut sum2) = (0.0f64, 0.0f64);
            for _ in 0..runs {
                let inputs: Vec<GrisInput<f32>> =
                    px.iter().map(|p| (&ris(p, &mut rng)).into()).collect();
                let out = combine(mode, &inputs, &targets, targets[0], &mut rng);
                assert_eq!(out.m, 28.0);
                let estimate = out
                    .sample
                    .map_or(0.0, |y| (px[0].p_hat(y) * out.big_w) as f64);
                sum += estimate;
                sum2 += estimate * estimate;
            }
            let mean = sum / runs as f64;
            let std_error = ((sum2 / runs as f64 - mean * mean) / (runs - 1) as f64).sqrt();
            let z = (mean - TRUTH) / std_error;
            if mode.is_unbiased() {
                assert!(z.abs() < 4.0, "{mode}: {mean} +- {std_error}");
            } else {
                assert!(z < -20.0, "{mode}: {mean} +- {std_error}");
            }
        }
    }

    #[test]
    fn pairwise_evaluates_o_k_targets() {
        let k = 8;
        let count = Cell::new(0u32);
        let target = |x: f32| {
            count.set(count.get() + 1);
            1.0 + x
        };
        let targets: Vec<&dyn Fn(f32) -> f32> = vec![&target as &dyn Fn(f32) -> f32; k + 1];
        let inputs: Vec<GrisInput<f32>> = (0..=k)
            .map(|i| GrisInput {
                sample: Some(i as f32 * 0.1),
                big_w: 1.0,
                m: 4.0,
            })
            .collect();
        let target_q = |x: f32| 1.0 + x;
        let evaluations = |mode| {
            count.set(0);
            combine(mode, &inputs, &targets, &target_q, &mut Pcg32::new(1));
            count.get()
        };
        assert_eq!(evaluations(BiasMode::Pairwise), 3 * k as u32 + 1);
        assert_eq!(evaluations(BiasMode::Mis), ((k + 1) * (k + 1)) as u32);
        assert_eq!(evaluations(BiasMode::None), 0);
        assert_eq!(evaluations(BiasMode::PostMis), k as u32 + 1);
    }

    #[test]
    fn one_canonical_input_keeps_its_weight_and_empty_inputs_count() {
        let target = |x: f32| 2.0 * x;
        let input = GrisInput {
            sample: Some(0.75f32),
            big_w: 0.4,
            m: 32.0,
        };
        let empty = GrisInput {
            sample: None,
            big_w: 0.0,
            m: 5.0,
        };
        for mode in BiasMode::ALL {
            let mut rng = Pcg32::new(3);
            let out = combine(mode, &[input], &[&target], &target, &mut rng);
            assert_eq!(out.sample, Some(0.75));
            assert!((out.big_w - 0.4).abs() < 1e-6, "{mode}: {}", out.big_w);
            let out = combine(
                mode,
                &[empty, empty],
                &[&target, &target],
                &target,
                &mut rng,
            );
            assert_eq!((out.sample, out.m, out.big_w), (None, 10.0, 0.0));
        }
    }
}
