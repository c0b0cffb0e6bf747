//! The founding document's three 1-D experiments (section 3, tables 1-3), run with this
//! crate's reservoirs and generalised RIS.
//!
//! Every experiment integrates a target function p_hat itself (f = p_hat, as the document's
//! ground truths show) and compares, over `runs` independent runs:
//! - **ground truth**: the integral in closed form ([`SineTarget::integral`]);
//! - **Monte Carlo**: ONE uniform sample per run, `f(x) / p(x)` (the document's Monte Carlo
//!   std, e.g. 13.88 on [0, 10], is that of a single sample);
//! - **RIS**: [`CANDIDATES`] = 32 uniform candidates streamed through a [`Reservoir`], one
//!   selected sample y, estimate `f(y) W`;
//! - variants of RIS that combine candidates from two sources (experiments 2 and 3) or reuse a
//!   neighbour's reservoir (experiment 3).
//!
//! Each row reports the mean of the per-run estimates ("value"), their sample standard
//! deviation ("std", divisor runs - 1) and the standard error std / sqrt(runs). The selected
//! samples of one RIS row per experiment are kept for a histogram against the normalised
//! target; their distribution is p_hat / integral only up to O(1/M) (RIS is exact in the limit
//! M -> infinity), which at M = 32 is about 1.5 % per bin in experiment 1: invisible to a
//! chi-square test at 10^4 samples, detectable at 10^6.
//!
//! # The experiments
//! 1. RIS alone: p_hat(x) = 4 + 2 sin(2x) on [0, 10], uniform candidates (`one.rs`).
//! 2. The same target, candidates from two sources with different domains, the naive
//!    correction 1/|Z(x)| (`two.rs`).
//! 3. Two pixels whose targets have zeros in different places: pixel 1 resamples both
//!    pixels' candidates with the naive correction, |Z(x)| counting only the pixels whose
//!    target is positive at x (the document's experiment 3), and reuses pixel 2's reservoir
//!    by generalised RIS (`three.rs`, [`experiment3_with`]).
//!
//! # Random numbers
//! Everything draws from one `Pcg32::new(seed)` sequence, in a fixed order (experiment by
//! experiment, run by run, estimator by estimator), so a report is reproducible from
//! `(runs, seed)` and no two runs share random numbers: a run takes [`DRAWS_PER_RUN`] = 654
//! draws, and the 2^32 period of the 32-bit PCG covers [`MAX_RUNS`] runs without wrapping.
//! (Seeding every run with its own hashed state instead, as the GPU passes do per pixel, puts
//! all runs on the same 2^32 cycle at random offsets, and at 10^6 runs many of them overlap.)
//! Rows of one experiment are independent except where one reuses another's candidates or
//! reservoirs: experiment 3's reuse rows resample the candidates of its RIS rows, and its
//! reservoir-reuse rows share their uniforms.

mod one;
mod report;
mod target;
mod three;
mod two;

pub use report::{chi_square, ChiSquare, Experiment, ExperimentsReport, Row};
pub use target::{experiment1_target, SineTarget};
pub use three::{
    experiment3_targets, experiment3_with, reservoir_reuse_method, ZCount, EXPERIMENT3_MODES,
    REUSE, REUSE_AT_Y,
};
pub use two::NAIVE_AT_Y;

use crate::reservoir::Reservoir;
use crate::rng::Pcg32;

/// Number of candidates M of every RIS estimate (the document's M = 32).
pub const CANDIDATES: usize = 32;
/// The random draws (32-bit words) one run of [`run_all`] takes: 98 in experiment 1, 294 in
/// experiment 2, 262 in experiment 3.
pub const DRAWS_PER_RUN: usize = 654;
/// The most runs [`run_all`] accepts: [`DRAWS_PER_RUN`] draws per run stay inside the PCG's
/// period.
pub const MAX_RUNS: usize = 5_000_000;
const _: () = assert!((MAX_RUNS as u64) * (DRAWS_PER_RUN as u64) < 1 << 32);
/// The default number of runs per experiment.
pub const DEFAULT_RUNS: usize = 10_000;
/// Bins of the chi-square test of the selected samples that the report prints.
pub const CHI_SQUARE_BINS: usize = 20;
/// Points of the normalised target curve kept per experiment for plotting.
pub const TARGET_CURVE_POINTS: usize = 501;

/// A uniform sample on [lo, hi).
fn uniform(rng: &mut Pcg32, (lo, hi): (f64, f64)) -> f64 {
    lo + (hi - lo) * rng.next_f64()
}

/// Single-sample Monte Carlo of the integral of `target` over `domain`: f(x) / p(x).
fn monte_carlo(target: &SineTarget, domain: (f64, f64), rng: &mut Pcg32) -> f64 {
    target.eval(uniform(rng, domain)) * (domain.1 - domain.0)
}

/// RIS with `CANDIDATES` uniform candidates on `domain`: the finalised reservoir. The
/// candidates are appended to `kept` when there is one (for a later reuse).
fn ris(
    target: &SineTarget,
    domain: (f64, f64),
    rng: &mut Pcg32,
    mut kept: Option<&mut Vec<f64>>,
) -> Reservoir<f64> {
    let width = domain.1 - domain.0;
    let mut r = Reservoir::empty();
    for _ in 0..CANDIDATES {
        let x = uniform(rng, domain);
        r.update(x, (target.eval(x) * width) as f32, rng.next_f32());
        if let Some(kept) = kept.as_deref_mut() {
            kept.push(x);
        }
    }
    let p_hat_y = r.sample.map_or(0.0, |y| target.eval(y) as f32);
    r.finalize_ris(p_hat_y);
    r
}

/// The estimate f(y) W of a finalised reservoir with f = `target`.
fn estimate(target: &SineTarget, r: &Reservoir<f64>) -> f64 {
    r.sample.map_or(0.0, |y| target.eval(y) * r.big_w as f64)
}

/// How many of the `domains` contain `x`.
fn covering(domains: &[(f64, f64)], x: f64) -> usize {
    domains
        .iter()
        .filter(|(lo, hi)| (*lo..=*hi).contains(&x))
        .count()
}

/// One candidate of a combination of sources: its position, its weight
/// `w = p_hat(x) / p_source(x)` and the uniform it is streamed with.
struct Candidate {
    x: f64,
    w: f32,
    u: f32,
}

/// Both forms of the naive correction over the same `candidates` (and uniforms), for target
/// `target`, where `z(x)` is |Z(x)|, the number of candidates that could have produced x.
/// Returns the finalised `[per candidate, at y]` reservoirs:
/// - per candidate (generalised RIS with every candidate an input of M = 1 and
///   W_j = 1/p_source(x_j), the project's `naive` mode): resampling weights `w_j / |Z(x_j)|`,
///   `W = w_sum / p_hat(y)`;
/// - at y (the document's form, and Bitterli et al. 2020's): resampling weights `w_j`,
///   `W = w_sum / (|Z(y)| p_hat(y))`.
fn naive_forms(
    candidates: &[Candidate],
    target: &SineTarget,
    z: impl Fn(f64) -> f32,
) -> [Reservoir<f64>; 2] {
    let (mut per_candidate, mut at_y) = (Reservoir::empty(), Reservoir::empty());
    for c in candidates {
        // A candidate of weight 0 may lie where nothing could have produced it (|Z| = 0).
        let corrected = if c.w > 0.0 { c.w / z(c.x) } else { 0.0 };
        per_candidate.update(c.x, corrected, c.u);
        at_y.update(c.x, c.w, c.u);
    }
    let p_hat = |r: &Reservoir<f64>| r.sample.map_or(0.0, |y| target.eval(y) as f32);
    per_candidate.finalize_gris(p_hat(&per_candidate));
    // finalize_ris with |Z(y)| in place of M.
    if let Some(y) = at_y.sample {
        at_y.m = z(y);
    }
    at_y.finalize_ris(p_hat(&at_y));
    [per_candidate, at_y]
}

/// Accumulates the per-run estimates of one row.
struct Column {
    method: String,
    domain: (f64, f64),
    estimates: Vec<f64>,
}

impl Column {
    fn new(method: impl Into<String>, domain: (f64, f64), runs: usize) -> Self {
        Self {
            method: method.into(),
            domain,
            estimates: Vec::with_capacity(runs),
        }
    }

    fn row(&self) -> Row {
        Row::estimate(self.method.clone(), self.domain, &self.estimates)
    }
}

fn target_curve(target: &SineTarget) -> Vec<(f64, f64)> {
    let (lo, hi) = target.domain;
    let total = target.total();
    (0..TARGET_CURVE_POINTS)
        .map(|i| {
            let x = lo + (hi - lo) * i as f64 / (TARGET_CURVE_POINTS - 1) as f64;
            (x, target.eval(x) / total)
        })
        .collect()
}

/// Panics unless `runs` is in `2..=MAX_RUNS` (a sample standard deviation needs two runs).
fn check_runs(runs: usize) {
    assert!(
        (2..=MAX_RUNS).contains(&runs),
        "the experiments need 2 to {MAX_RUNS} runs, got {runs}"
    );
}

/// Runs the three experiments, `runs` runs each, from `seed`.
///
/// # Panics
/// If `runs` is not in `2..=MAX_RUNS` (a sample standard deviation needs two runs).
pub fn run_all(runs: usize, seed: u32) -> ExperimentsReport {
    check_runs(runs);
    let rng = &mut Pcg32::new(seed);
    ExperimentsReport {
        runs,
        seed,
        candidates: CANDIDATES,
        experiments: vec![
            one::experiment1(runs, rng),
            two::experiment2(runs, rng),
            three::experiment3(runs, rng, ZCount::Targets),
        ],
    }
}
