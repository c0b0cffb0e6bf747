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
//! - in experiment 3, **RIS(reuse, mode)**: pixel 1 combines its own reservoir with pixel 2's
//!   by generalised RIS ([`gris::combine`]) under the biased `none` weights and the unbiased
//!   `naive` and `mis` ones. (`pairwise` with one neighbour is exactly `mis`, so it has no row.)
//!
//! Each row reports the mean of the per-run estimates ("value"), their sample standard
//! deviation ("std", divisor runs - 1) and the standard error std / sqrt(runs). The selected
//! samples of one RIS row per experiment are kept for a histogram against the normalised
//! target; their distribution is p_hat / integral only up to O(1/M) (RIS is exact in the limit
//! M -> infinity), which at M = 32 is about 1.5 % per bin in experiment 1: invisible to a
//! chi-square test at 10^4 samples, detectable at 10^6.
//!
//! # The experiments
//! 1. p_hat(x) = 4 + 2 sin(2x) on [0, 10], uniform candidates; integral 41 - cos 20
//!    = 40.59192.
//! 2. The same target, candidates from two sources, uniform on [0, 6] and uniform on [4, 10]
//!    (two pixels whose source pdfs cover different parts of the domain). Rows [0, 6]
//!    (25 - cos 12 = 24.15615) and [4, 10] (24 + cos 8 - cos 20 = 23.44642) use each source
//!    alone (32 candidates). Row [0, 10] takes 16 candidates from each source, keeping M = 32
//!    candidates in all as the document's experiments do, with the naive correction: 1/|Z(x)|
//!    in place of 1/M, |Z(x)| = 16 [x in [0, 6]] + 16 [x in [4, 10]] being the number of
//!    candidates whose source could have produced x. "RIS" applies it to every candidate
//!    (generalised RIS, the project's `naive` mode); [`NAIVE_AT_Y`] applies it at the selected
//!    sample only, as the document and Bitterli et al. 2020 write it. Both are unbiased; the
//!    second is about 3x noisier (its 1/|Z(y)| jumps by 2x with y), which is why the renderer
//!    evaluates the MIS weights at every input.
//! 3. Two pixels whose targets have zeros in different places (the document only draws its
//!    two; these are this crate's choice, see [`experiment3_targets`]). The zeros are
//!    occluded intervals, steps like those visibility makes:
//!    pixel 1: p_hat_1(x) = 4 + 2 sin(2x) on [0, 6], 0 on (2, 3) and (4.5, 5);
//!    integral (25 - cos 12) - (4 + cos 4 - cos 6) - (2 + cos 9 - cos 10) = 19.84202.
//!    pixel 2: p_hat_2(x) = 3 + 2 cos(1.5x) on [4, 10], 0 on (5.25, 5.75) and (7, 8);
//!    integral 3 x + (4/3) sin(1.5x) summed over [4, 5.25], [5.75, 7], [8, 10] = 14.65888.
//!    On the overlap [4, 6] both are positive on [4, 4.5), [5, 5.25] and [5.75, 6]; p_hat_1
//!    alone on (5.25, 5.75) and p_hat_2 alone on (4.5, 5). Pixel 2 can produce only part of
//!    what pixel 1 needs, so `none` (M_i / sum M over both reservoirs, M = 32 each) estimates
//!    (1/2) 19.84202 + (1/2) 4.04155 = 11.94178, the second term being p_hat_1's integral
//!    where p_hat_2 > 0 too; `naive` and `mis` are unbiased. Reuse does not lower the std
//!    here: f = p_hat_1 makes pixel 1's own RIS nearly perfect, and p_hat_2 has another shape.
//!
//! # Random numbers
//! Everything draws from one `Pcg32::new(seed)` sequence, in a fixed order (experiment by
//! experiment, run by run, estimator by estimator), so a report is reproducible from
//! `(runs, seed)` and no two runs share random numbers: a run takes 590 draws, and the
//! 2^32 period of the 32-bit PCG covers [`MAX_RUNS`] runs without wrapping. (Seeding every run
//! with its own hashed state instead, as the GPU passes do per pixel, puts all runs on the
//! same 2^32 cycle at random offsets, and at 10^6 runs many of them overlap.) Rows of one
//! experiment are independent except where one reuses another's reservoirs; the reuse rows of
//! experiment 3 share their uniforms.

use std::f64::consts::FRAC_PI_2;
use std::fmt;

use serde::Serialize;

use crate::gris::{self, BiasMode, GrisInput};
use crate::reservoir::Reservoir;
use crate::rng::Pcg32;

/// Number of candidates M of every RIS estimate (the document's M = 32).
pub const CANDIDATES: usize = 32;
/// The most runs [`run_all`] accepts: 590 draws per run stay inside the PCG's period.
pub const MAX_RUNS: usize = 5_000_000;
/// The default number of runs per experiment.
pub const DEFAULT_RUNS: usize = 10_000;
/// Bins of the chi-square test of the selected samples that the report prints.
pub const CHI_SQUARE_BINS: usize = 20;
/// Points of the normalised target curve kept per experiment for plotting.
pub const TARGET_CURVE_POINTS: usize = 501;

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

/// One line of a table: an estimator of the integral over `domain`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// "ground truth", "Monte Carlo", "RIS" or "RIS(reuse, <bias mode>)".
    pub method: String,
    pub domain: (f64, f64),
    /// Mean of the per-run estimates (the exact integral for the ground truth).
    pub value: f64,
    /// Sample standard deviation of one run's estimate (0 for the ground truth).
    pub std: f64,
    /// std / sqrt(runs) (0 for the ground truth).
    pub std_error: f64,
    /// Number of runs averaged (0 for the ground truth).
    pub runs: usize,
}

impl Row {
    fn exact(domain: (f64, f64), value: f64) -> Self {
        Self {
            method: "ground truth".into(),
            domain,
            value,
            std: 0.0,
            std_error: 0.0,
            runs: 0,
        }
    }

    fn estimate(method: impl Into<String>, domain: (f64, f64), estimates: &[f64]) -> Self {
        let n = estimates.len();
        let mean = estimates.iter().sum::<f64>() / n as f64;
        let variance = estimates.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let std = variance.sqrt();
        Self {
            method: method.into(),
            domain,
            value: mean,
            std,
            std_error: std / (n as f64).sqrt(),
            runs: n,
        }
    }

    /// (value - truth) / std_error: how many standard errors the mean is off `truth`.
    pub fn z_score(&self, truth: f64) -> f64 {
        (self.value - truth) / self.std_error
    }
}

/// A chi-square goodness-of-fit statistic with its degrees of freedom.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ChiSquare {
    pub statistic: f64,
    pub dof: usize,
}

/// Chi-square of `samples` against the normalised `target` over `bins` bins of equal
/// probability under the target (so every bin expects `samples.len() / bins`), with
/// `bins - 1` degrees of freedom. A sample outside the domain counts in neither bin and
/// so raises the statistic.
pub fn chi_square(samples: &[f64], target: &SineTarget, bins: usize) -> ChiSquare {
    assert!(bins >= 2, "a chi-square test needs at least two bins");
    let edges: Vec<f64> = (1..bins)
        .map(|b| target.quantile(b as f64 / bins as f64))
        .collect();
    let mut counts = vec![0u64; bins];
    let (lo, hi) = target.domain;
    for &x in samples.iter().filter(|x| (lo..=hi).contains(*x)) {
        counts[edges.partition_point(|&e| e <= x)] += 1;
    }
    let expected = samples.len() as f64 / bins as f64;
    let statistic = counts
        .iter()
        .map(|&c| (c as f64 - expected).powi(2) / expected)
        .sum();
    ChiSquare {
        statistic,
        dof: bins - 1,
    }
}

/// One experiment: its table and the samples for its histogram.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Experiment {
    /// 1, 2 or 3, as in the founding document.
    pub id: u32,
    pub title: String,
    /// The targets, sources and estimators, in one line.
    pub description: String,
    pub rows: Vec<Row>,
    /// The row (method, and domain where several share the method) whose samples are kept.
    pub selected_by: String,
    /// The sample y selected in each run by `selected_by`.
    pub selected_samples: Vec<f64>,
    /// The target the selected samples are distributed like (up to O(1/M)), unnormalised.
    pub histogram_target: SineTarget,
    /// `(x, histogram_target.pdf(x))` at [`TARGET_CURVE_POINTS`] evenly spaced x over its
    /// domain: the normalised target curve to draw over the histogram.
    pub target_curve: Vec<(f64, f64)>,
}

impl Experiment {
    /// The row of `method` over `domain`, if there is one.
    pub fn row(&self, method: &str, domain: (f64, f64)) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.method == method && r.domain == domain)
    }

    /// The ground truth over `domain`, if the table has one.
    pub fn truth(&self, domain: (f64, f64)) -> Option<f64> {
        self.row("ground truth", domain).map(|r| r.value)
    }

    /// Chi-square of the selected samples against the normalised histogram target.
    pub fn chi_square(&self, bins: usize) -> ChiSquare {
        chi_square(&self.selected_samples, &self.histogram_target, bins)
    }

    /// Counts of the selected samples in `bins` equal-width bins over the target's domain.
    pub fn histogram(&self, bins: usize) -> Vec<u64> {
        let (lo, hi) = self.histogram_target.domain;
        let mut counts = vec![0u64; bins];
        for &x in self
            .selected_samples
            .iter()
            .filter(|x| (lo..=hi).contains(*x))
        {
            let b = (((x - lo) / (hi - lo)) * bins as f64) as usize;
            counts[b.min(bins - 1)] += 1;
        }
        counts
    }
}

/// All three experiments of one `run_all` call.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExperimentsReport {
    pub runs: usize,
    pub seed: u32,
    /// M, the number of candidates per RIS estimate.
    pub candidates: usize,
    pub experiments: Vec<Experiment>,
}

impl ExperimentsReport {
    /// The report as pretty-printed JSON (every field, selected samples included).
    pub fn to_json(&self) -> serde_json::Result<String> {
        serde_json::to_string_pretty(self)
    }
}

impl fmt::Display for ExperimentsReport {
    /// The document's tables: method, domain, value, std (and the standard error).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "1-D RIS experiments: M = {} candidates, {} runs, seed {}",
            self.candidates, self.runs, self.seed
        )?;
        for e in &self.experiments {
            writeln!(f)?;
            writeln!(f, "Experiment {}: {}", e.id, e.title)?;
            writeln!(f, "  {}", e.description)?;
            writeln!(
                f,
                "  {:<20} {:>9} {:>10} {:>9} {:>10}",
                "method", "domain", "value", "std", "std error"
            )?;
            for r in &e.rows {
                let domain = format!("[{}, {}]", r.domain.0, r.domain.1);
                writeln!(
                    f,
                    "  {:<20} {:>9} {:>10.3} {:>9.3} {:>10.4}",
                    r.method, domain, r.value, r.std, r.std_error
                )?;
            }
            let chi2 = e.chi_square(CHI_SQUARE_BINS);
            writeln!(
                f,
                "  histogram: {} samples selected by {}; chi-square {:.1} with {} dof \
                 against p_hat / integral ({CHI_SQUARE_BINS} equal-probability bins)",
                e.selected_samples.len(),
                e.selected_by,
                chi2.statistic,
                chi2.dof
            )?;
        }
        Ok(())
    }
}

/// A uniform sample on [lo, hi).
fn uniform(rng: &mut Pcg32, (lo, hi): (f64, f64)) -> f64 {
    lo + (hi - lo) * rng.next_f64()
}

/// Single-sample Monte Carlo of the integral of `target` over `domain`: f(x) / p(x).
fn monte_carlo(target: &SineTarget, domain: (f64, f64), rng: &mut Pcg32) -> f64 {
    target.eval(uniform(rng, domain)) * (domain.1 - domain.0)
}

/// RIS with `CANDIDATES` uniform candidates on `domain`: the finalised reservoir.
fn ris(target: &SineTarget, domain: (f64, f64), rng: &mut Pcg32) -> Reservoir<f64> {
    let width = domain.1 - domain.0;
    let mut r = Reservoir::empty();
    for _ in 0..CANDIDATES {
        let x = uniform(rng, domain);
        r.update(x, (target.eval(x) * width) as f32, rng.next_f32());
    }
    let p_hat_y = r.sample.map_or(0.0, |y| target.eval(y) as f32);
    r.finalize_ris(p_hat_y);
    r
}

/// The estimate f(y) W of a finalised reservoir with f = `target`.
fn estimate(target: &SineTarget, r: &Reservoir<f64>) -> f64 {
    r.sample.map_or(0.0, |y| target.eval(y) * r.big_w as f64)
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

/// Experiment 1: RIS against Monte Carlo for one target and one uniform source.
fn experiment1(runs: usize, rng: &mut Pcg32) -> Experiment {
    const ID: u32 = 1;
    let target = experiment1_target();
    let domain = target.domain;
    let mut mc = Column::new("Monte Carlo", domain, runs);
    let mut ris_column = Column::new("RIS", domain, runs);
    let mut selected = Vec::with_capacity(runs);
    for _ in 0..runs {
        mc.estimates.push(monte_carlo(&target, domain, rng));
        let r = ris(&target, domain, rng);
        ris_column.estimates.push(estimate(&target, &r));
        selected.extend(r.sample);
    }
    Experiment {
        id: ID,
        title: "RIS".into(),
        description: format!(
            "p_hat(x) = 4 + 2 sin(2x) on [0, 10], f = p_hat; {CANDIDATES} uniform candidates"
        ),
        rows: vec![
            Row::exact(domain, target.total()),
            mc.row(),
            ris_column.row(),
        ],
        selected_by: "RIS".into(),
        selected_samples: selected,
        target_curve: target_curve(&target),
        histogram_target: target,
    }
}

/// The method name of experiment 2's second [0, 10] estimator: the naive correction applied
/// at the selected sample only (Bitterli et al. 2020), instead of at every candidate.
pub const NAIVE_AT_Y: &str = "RIS(1/|Z(y)|)";

/// Experiment 2: candidates from two sources with different domains, naive correction.
///
/// Row "RIS" on [0, 10] is generalised RIS with every candidate an input of M = 1 and
/// W_j = 1/p_source(x_j): naive weights m_j(x) = 1/|Z(x)|, where |Z(x)| counts the candidates
/// whose source covers x, give resampling weights `w_j = p_hat(x_j) / (p_source(x_j) |Z(x_j)|)`
/// and `W = w_sum / p_hat(y)` (the project's `naive` mode). Row [`NAIVE_AT_Y`] is the
/// document's form: `w_j = p_hat(x_j) / p_source(x_j)` and `W = w_sum / (|Z(y)| p_hat(y))`.
/// Both are unbiased; the second has a much larger variance because its 1/|Z(y)| jumps by a
/// factor of 2 with the selected sample.
fn experiment2(runs: usize, rng: &mut Pcg32) -> Experiment {
    const ID: u32 = 2;
    let target = experiment1_target();
    let (a, b, whole) = ((0.0, 6.0), (4.0, 10.0), target.domain);
    let mut columns = [
        Column::new("Monte Carlo", a, runs),
        Column::new("RIS", a, runs),
        Column::new("Monte Carlo", b, runs),
        Column::new("RIS", b, runs),
        Column::new("Monte Carlo", whole, runs),
        Column::new("RIS", whole, runs),
        Column::new(NAIVE_AT_Y, whole, runs),
    ];
    let per_source = CANDIDATES / 2;
    // |Z(x)|: how many of the candidates come from a source whose pdf is positive at x.
    let z = |x: f64| {
        let covering = [a, b]
            .iter()
            .filter(|(lo, hi)| (*lo..=*hi).contains(&x))
            .count();
        (covering * per_source) as f32
    };
    let mut selected = Vec::with_capacity(runs);
    for _ in 0..runs {
        for (k, domain) in [a, b].into_iter().enumerate() {
            columns[2 * k]
                .estimates
                .push(monte_carlo(&target, domain, rng));
            let r = ris(&target, domain, rng);
            columns[2 * k + 1].estimates.push(estimate(&target, &r));
        }
        columns[4].estimates.push(monte_carlo(&target, whole, rng));

        // The same 16 + 16 candidates and uniforms feed both forms of the naive correction.
        let (mut per_candidate, mut at_y) = (Reservoir::empty(), Reservoir::empty());
        for source in [a, b] {
            let width = source.1 - source.0;
            for _ in 0..per_source {
                let x = uniform(rng, source);
                let u = rng.next_f32();
                let w = (target.eval(x) * width) as f32;
                per_candidate.update(x, w / z(x), u);
                at_y.update(x, w, u);
            }
        }
        let p_hat = |r: &Reservoir<f64>| r.sample.map_or(0.0, |y| target.eval(y) as f32);
        per_candidate.finalize_gris(p_hat(&per_candidate));
        columns[5].estimates.push(estimate(&target, &per_candidate));
        selected.extend(per_candidate.sample);
        // finalize_ris with |Z(y)| in place of M: W = w_sum / (|Z(y)| p_hat(y)).
        if let Some(y) = at_y.sample {
            at_y.m = z(y);
        }
        at_y.finalize_ris(p_hat(&at_y));
        columns[6].estimates.push(estimate(&target, &at_y));
    }
    let mut rows = Vec::new();
    for (k, domain) in [a, b, whole].into_iter().enumerate() {
        rows.push(Row::exact(domain, target.integral(domain.0, domain.1)));
        rows.push(columns[2 * k].row());
        rows.push(columns[2 * k + 1].row());
    }
    rows.push(columns[6].row());
    Experiment {
        id: ID,
        title: "reuse across two source domains".into(),
        description: format!(
            "p_hat(x) = 4 + 2 sin(2x); sources uniform on [0, 6] and on [4, 10]; \
             RIS [0, 10]: {per_source} candidates from each, naive weights 1/|Z(x)| \
             per candidate; {NAIVE_AT_Y}: the same candidates, 1/|Z| at the selected y"
        ),
        rows,
        selected_by: "RIS [0, 10]".into(),
        selected_samples: selected,
        target_curve: target_curve(&target),
        histogram_target: target,
    }
}

/// The bias modes experiment 3 reports for pixel 1's reuse of pixel 2's reservoir.
pub const EXPERIMENT3_MODES: [BiasMode; 3] = [BiasMode::None, BiasMode::Naive, BiasMode::Mis];

/// Experiment 3: two pixels whose targets have zeros in different places; pixel 1 reuses
/// pixel 2's reservoir by generalised RIS (inputs: pixel 1's reservoir, canonical, and pixel
/// 2's; target p_hat_1), for each of [`EXPERIMENT3_MODES`].
///
/// The kept samples are pixel 1's RIS selections. The reused sample Y is not kept: generalised
/// RIS makes W unbiased, but with only two inputs whose targets differ Y is far from
/// p_hat_1-distributed (a chi-square of 204 with 19 dof at 10^4 runs, seed 0), just as one RIS
/// sample from two candidates would be.
fn experiment3(runs: usize, rng: &mut Pcg32) -> Experiment {
    const ID: u32 = 3;
    let [t1, t2] = experiment3_targets();
    let (d1, d2) = (t1.domain, t2.domain);
    let mut columns = vec![
        Column::new("Monte Carlo", d1, runs),
        Column::new("RIS", d1, runs),
        Column::new("Monte Carlo", d2, runs),
        Column::new("RIS", d2, runs),
    ];
    for mode in EXPERIMENT3_MODES {
        columns.push(Column::new(format!("RIS(reuse, {mode})"), d1, runs));
    }
    let p1 = |x: f64| t1.eval(x) as f32;
    let p2 = |x: f64| t2.eval(x) as f32;
    let targets: [&dyn Fn(f64) -> f32; 2] = [&p1, &p2];
    let mut selected = Vec::with_capacity(runs);
    for _ in 0..runs {
        let mut reservoirs = [Reservoir::empty(); 2];
        for (k, target) in [&t1, &t2].into_iter().enumerate() {
            columns[2 * k]
                .estimates
                .push(monte_carlo(target, target.domain, rng));
            reservoirs[k] = ris(target, target.domain, rng);
            columns[2 * k + 1]
                .estimates
                .push(estimate(target, &reservoirs[k]));
        }
        selected.extend(reservoirs[0].sample);
        let inputs = reservoirs.map(|r| GrisInput::from(&r));
        // The same uniforms for every mode: the rows differ only by their MIS weights.
        let start = *rng;
        for (c, mode) in EXPERIMENT3_MODES.into_iter().enumerate() {
            *rng = start;
            let out = gris::combine(mode, &inputs, &targets, &p1, rng);
            columns[4 + c].estimates.push(estimate(&t1, &out));
        }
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
        description: "pixel 1: p_hat_1 = 4 + 2 sin(2x) on [0, 6], 0 on (2, 3) and (4.5, 5); \
                      pixel 2: p_hat_2 = 3 + 2 cos(1.5x) on [4, 10], 0 on (5.25, 5.75) and \
                      (7, 8); pixel 1 reuses pixel 2's reservoir (generalised RIS, target \
                      p_hat_1)"
            .into(),
        rows,
        selected_by: "RIS [0, 6] (pixel 1)".into(),
        selected_samples: selected,
        target_curve: target_curve(&t1),
        histogram_target: t1,
    }
}

/// Runs the three experiments, `runs` runs each, from `seed`.
///
/// # Panics
/// If `runs` is not in `2..=MAX_RUNS` (a sample standard deviation needs two runs).
pub fn run_all(runs: usize, seed: u32) -> ExperimentsReport {
    assert!(
        (2..=MAX_RUNS).contains(&runs),
        "the experiments need 2 to {MAX_RUNS} runs, got {runs}"
    );
    let rng = &mut Pcg32::new(seed);
    ExperimentsReport {
        runs,
        seed,
        candidates: CANDIDATES,
        experiments: vec![
            experiment1(runs, rng),
            experiment2(runs, rng),
            experiment3(runs, rng),
        ],
    }
}
