//! Experiment 3: two pixels whose targets have zeros in different places.
//!
//! # Targets
//! The document only draws its two; these are this crate's choice ([`experiment3_targets`]).
//! The zeros are occluded intervals, steps like those visibility makes:
//! - pixel 1 (the current pixel): p_hat_1(x) = 4 + 2 sin(2x) on [0, 6], 0 on (2, 3) and
//!   (4.5, 5); integral (25 - cos 12) - (4 + cos 4 - cos 6) - (2 + cos 9 - cos 10) = 19.84202;
//! - pixel 2: p_hat_2(x) = 3 + 2 cos(1.5x) on [4, 10], 0 on (5.25, 5.75) and (7, 8); integral
//!   3 x + (4/3) sin(1.5x) summed over [4, 5.25], [5.75, 7], [8, 10] = 14.65888.
//!
//! On the overlap [4, 6] both are positive on [4, 4.5), [5, 5.25] and [5.75, 6] (p_hat_1
//! integrates to 4.04155 there), p_hat_1 alone on (5.25, 5.75) (1.04116) and p_hat_2 alone on
//! (4.5, 5). Each pixel runs RIS with 32 candidates from its own source, uniform on its
//! domain (rows "RIS" [0, 6] and [4, 10]).
//!
//! # Reuse of the candidates: the document's experiment 3
//! Pixel 1 integrates f = p_hat_1 over [0, 6] from the candidates of both pixels, as in
//! experiment 2: its own 32 (source p_1 = 1/6 on [0, 6]) and pixel 2's 32 (source p_2 = 1/6
//! on [4, 10]), the very candidates of the two RIS rows, with fresh uniforms. A pixel passes
//! on only the candidates its own target keeps (p_hat_k(x) > 0): pixel 2's resampling gives
//! the others weight 0, so no reservoir of pixel 2 ever holds them. The naive correction puts
//! 1/|Z(x)| in place of 1/M, where |Z(x)| counts the candidates that could have produced x,
//! excluding the pixels whose target is zero at x ([`ZCount::Targets`]):
//!
//! ```text
//! |Z(x)| = 32 [p_hat_1(x) > 0] + 32 [p_hat_2(x) > 0]
//! RIS(reuse):           w_j = p_hat_1(x_j) / (p_j(x_j) |Z(x_j)|),  W = sum_j w_j / p_hat_1(y)
//! RIS(reuse, 1/|Z(y)|): w_j = p_hat_1(x_j) / p_j(x_j),  W = sum_j w_j / (|Z(y)| p_hat_1(y))
//! ```
//!
//! ([`naive_forms`]; the first is the project's `naive` mode with every candidate an input of
//! M = 1.) With f = p_hat_1 the first estimate f(y) W is sum_j w_j,
//! whose expectation is the integral of p_hat_1(x) (32 [p_hat_1(x) > 0] + 32 [p_hat_2(x) > 0])
//! / |Z(x)|, that of p_hat_1 itself: unbiased. Next to RIS alone, (1/32) sum_i 6 p_hat_1(x_i) over pixel
//! 1's candidates, it halves pixel 1's terms on the shared part of the overlap and adds pixel
//! 2's candidates there. Only a sixth of pixel 2's candidates land there, and the halving
//! spreads pixel 1's terms over two scales, so the std stays about that of RIS alone: 4 %
//! above it with these targets (2.4998 against 2.3969, the exact variances of the two sums
//! by quadrature; the document's own targets gave 2 % below). The second form is unbiased
//! too but, as in experiment 2, its 1/|Z(y)| jumps by 2x with y and makes it much noisier.
//!
//! Counting |Z| otherwise is biased ([`experiment3_with`] plants it): [`ZCount::Sources`]
//! (experiment 2's count, every pixel whose source covers x) also counts pixel 2's 32 on
//! (5.25, 5.75), where it passes none on, and loses half of p_hat_1 there:
//! 19.84202 - 1.04116 / 2 = 19.32144. [`ZCount::All`] (1/M with M = 64 everywhere) gives
//! (19.84202 + 4.04155) / 2 = 11.94178.
//!
//! # Reuse of a reservoir
//! Rows "RIS(reservoir reuse, mode)": pixel 1 combines its RIS reservoir (canonical) with pixel
//! 2's by generalised RIS ([`gris::combine`], target p_hat_1) under the biased `none` weights
//! (M_i / sum M, M = 32 each, expectation (1/2) 19.84202 + (1/2) 4.04155 = 11.94178) and the
//! unbiased `naive` and `mis` ones (`pairwise` with one neighbour is exactly `mis`). With one
//! sample per input this does not lower the std: f = p_hat_1 makes pixel 1's own RIS nearly
//! perfect, and p_hat_2 has another shape. The combined sample Y is not kept for the
//! histogram: with only two inputs whose targets differ it is far from p_hat_1-distributed
//! (W is unbiased all the same), just as one RIS sample from two candidates would be.

use std::f64::consts::FRAC_PI_2;

use super::{
    check_runs, covering, estimate, monte_carlo, naive_forms, ris, target_curve, Candidate, Column,
    Experiment, Row, SineTarget, CANDIDATES,
};
use crate::gris::{self, BiasMode, GrisInput};
use crate::reservoir::Reservoir;
use crate::rng::Pcg32;

/// The method name of the document's reuse row: both pixels' candidates, naive weights
/// 1/|Z(x)| per candidate.
pub const REUSE: &str = "RIS(reuse)";
/// The method name of the same reuse with the naive correction at the selected sample only.
pub const REUSE_AT_Y: &str = "RIS(reuse, 1/|Z(y)|)";

/// The bias modes experiment 3 reports for pixel 1's reuse of pixel 2's reservoir.
pub const EXPERIMENT3_MODES: [BiasMode; 3] = [BiasMode::None, BiasMode::Naive, BiasMode::Mis];

/// The method name of the row where pixel 1 reuses pixel 2's reservoir under `mode`.
pub fn reservoir_reuse_method(mode: BiasMode) -> String {
    format!("RIS(reservoir reuse, {mode})")
}

/// The two pixels' targets of experiment 3:
/// pixel 1: `4 + 2 sin(2x)` on [0, 6], zero on (2, 3) and (4.5, 5);
/// pixel 2: `3 + 2 cos(1.5x)` (phase pi/2) on [4, 10], zero on (5.25, 5.75) and (7, 8).
pub fn experiment3_targets() -> [SineTarget; 2] {
    [
        SineTarget {
            offset: 4.0,
            amplitude: 2.0,
            frequency: 2.0,
            phase: 0.0,
            domain: (0.0, 6.0),
            occluded: vec![(2.0, 3.0), (4.5, 5.0)],
        },
        SineTarget {
            offset: 3.0,
            amplitude: 2.0,
            frequency: 1.5,
            phase: FRAC_PI_2,
            domain: (4.0, 10.0),
            occluded: vec![(5.25, 5.75), (7.0, 8.0)],
        },
    ]
}

/// How the reuse of both pixels' candidates counts |Z(x)|, the candidates that could have
/// produced x (32 per pixel counted).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZCount {
    /// The pixels whose target is positive at x: the document's experiment 3, unbiased.
    Targets,
    /// The pixels whose source covers x, the targets' zeros ignored (experiment 2's count):
    /// biased, since pixel 2 passes on no candidate where p_hat_2 = 0.
    Sources,
    /// Every pixel, wherever x is: the uncorrected 1/M, biased.
    All,
}

impl ZCount {
    /// |Z(x)| for the pixels with `targets`.
    fn at(self, targets: &[SineTarget; 2], x: f64) -> f32 {
        let pixels = match self {
            ZCount::Targets => targets.iter().filter(|t| t.eval(x) > 0.0).count(),
            ZCount::Sources => covering(&targets.each_ref().map(|t| t.domain), x),
            ZCount::All => targets.len(),
        };
        (pixels * CANDIDATES) as f32
    }

    /// How the count reads in a description.
    fn describe(self) -> &'static str {
        match self {
            ZCount::Targets => "|Z(x)| counting the pixels whose p_hat is positive at x",
            ZCount::Sources => "|Z(x)| counting the pixels whose source covers x (biased)",
            ZCount::All => "|Z(x)| = M = 64 everywhere (biased)",
        }
    }
}

/// Pixel 1's reuse of both pixels' candidates (`kept[k]`: pixel k's, uniform on its domain),
/// each streamed with a fresh uniform: the finalised `[per candidate, at y]` reservoirs.
/// One uniform is drawn per kept candidate, passed on or not.
fn reuse_candidates(
    targets: &[SineTarget; 2],
    kept: &[Vec<f64>; 2],
    count: ZCount,
    rng: &mut Pcg32,
) -> [Reservoir<f64>; 2] {
    let current = &targets[0];
    let mut candidates = Vec::with_capacity(2 * CANDIDATES);
    for (own, xs) in targets.iter().zip(kept) {
        let width = own.domain.1 - own.domain.0;
        for &x in xs {
            let u = rng.next_f32();
            if own.eval(x) > 0.0 {
                let w = (current.eval(x) * width) as f32;
                candidates.push(Candidate { x, w, u });
            }
        }
    }
    naive_forms(&candidates, current, |x| count.at(targets, x))
}

/// Experiment 3 on its own, `runs` runs from `seed`, its candidate reuse counting |Z| by
/// `count`: with [`ZCount::Targets`] the rows are those of [`run_all`](super::run_all)'s
/// experiment 3 (on another random stream); the other counts plant a bias.
///
/// # Panics
/// If `runs` is not in `2..=MAX_RUNS`.
pub fn experiment3_with(count: ZCount, runs: usize, seed: u32) -> Experiment {
    check_runs(runs);
    experiment3(runs, &mut Pcg32::new(seed), count)
}

/// Experiment 3 (see the module documentation): per run, Monte Carlo and RIS for each pixel,
/// pixel 1's reuse of pixel 2's reservoir under each of [`EXPERIMENT3_MODES`], then pixel 1's
/// reuse of both pixels' candidates. The kept samples are the [`REUSE`] row's selections.
pub(super) fn experiment3(runs: usize, rng: &mut Pcg32, count: ZCount) -> Experiment {
    const ID: u32 = 3;
    let targets = experiment3_targets();
    let [t1, t2] = &targets;
    let (d1, d2) = (t1.domain, t2.domain);
    let mut columns = vec![
        Column::new("Monte Carlo", d1, runs),
        Column::new("RIS", d1, runs),
        Column::new("Monte Carlo", d2, runs),
        Column::new("RIS", d2, runs),
        Column::new(REUSE, d1, runs),
        Column::new(REUSE_AT_Y, d1, runs),
    ];
    for mode in EXPERIMENT3_MODES {
        columns.push(Column::new(reservoir_reuse_method(mode), d1, runs));
    }
    let p1 = |x: f64| t1.eval(x) as f32;
    let p2 = |x: f64| t2.eval(x) as f32;
    let target_fns: [&dyn Fn(f64) -> f32; 2] = [&p1, &p2];
    let mut selected = Vec::with_capacity(runs);
    let mut kept = [
        Vec::with_capacity(CANDIDATES),
        Vec::with_capacity(CANDIDATES),
    ];
    for _ in 0..runs {
        let mut reservoirs = [Reservoir::empty(); 2];
        for (k, target) in targets.iter().enumerate() {
            columns[2 * k]
                .estimates
                .push(monte_carlo(target, target.domain, rng));
            kept[k].clear();
            reservoirs[k] = ris(target, target.domain, rng, Some(&mut kept[k]));
            columns[2 * k + 1]
                .estimates
                .push(estimate(target, &reservoirs[k]));
        }
        let inputs = reservoirs.map(|r| GrisInput::from(&r));
        // The same uniforms for every mode: the rows differ only by their MIS weights.
        let start = *rng;
        for (c, mode) in EXPERIMENT3_MODES.into_iter().enumerate() {
            *rng = start;
            let out = gris::combine(mode, &inputs, &target_fns, &p1, rng);
            columns[6 + c].estimates.push(estimate(t1, &out));
        }
        let [per_candidate, at_y] = reuse_candidates(&targets, &kept, count, rng);
        columns[4].estimates.push(estimate(t1, &per_candidate));
        columns[5].estimates.push(estimate(t1, &at_y));
        selected.extend(per_candidate.sample);
    }
    let mut rows = vec![
        Row::exact(d1, t1.total()),
        columns[0].row(),
        columns[1].row(),
        Row::exact(d2, t2.total()),
        columns[2].row(),
        columns[3].row(),
    ];
    rows.extend(columns[4..].iter().map(Column::row));
    Experiment {
        id: ID,
        title: "targets with zeros in different places".into(),
        description: format!(
            "pixel 1: p_hat_1 = 4 + 2 sin(2x) on [0, 6], 0 on (2, 3) and (4.5, 5); \
             pixel 2: p_hat_2 = 3 + 2 cos(1.5x) on [4, 10], 0 on (5.25, 5.75) and (7, 8); \
             {REUSE}: pixel 1 resamples both pixels' {CANDIDATES} + {CANDIDATES} candidates \
             (each pixel's where its p_hat > 0), naive weights 1/|Z(x)| per candidate, {}; \
             {REUSE_AT_Y}: the same, 1/|Z| at the selected y; reservoir reuse: pixel 1 \
             combines its reservoir with pixel 2's (generalised RIS, target p_hat_1)",
            count.describe()
        ),
        rows,
        selected_by: format!("{REUSE} [0, 6]"),
        selected_samples: selected,
        target_curve: target_curve(t1),
        histogram_target: t1.clone(),
    }
}
