//! The experiments' tables: rows, chi-square tests of the selected samples, the report and
//! its text form.

use std::fmt;

use serde::Serialize;

use super::{SineTarget, CHI_SQUARE_BINS};

/// One line of a table: an estimator of the integral over `domain`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// "ground truth", "Monte Carlo", "RIS", or a reuse or correction variant of RIS.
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
    pub(super) fn exact(domain: (f64, f64), value: f64) -> Self {
        Self {
            method: "ground truth".into(),
            domain,
            value,
            std: 0.0,
            std_error: 0.0,
            runs: 0,
        }
    }

    pub(super) fn estimate(
        method: impl Into<String>,
        domain: (f64, f64),
        estimates: &[f64],
    ) -> Self {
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
    /// `(x, histogram_target.pdf(x))` at
    /// [`TARGET_CURVE_POINTS`](super::TARGET_CURVE_POINTS) evenly spaced x over its domain:
    /// the normalised target curve to draw over the histogram.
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

/// All three experiments of one [`run_all`](super::run_all) call.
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
        // One method column wide enough for every row of every table.
        let width = self
            .experiments
            .iter()
            .flat_map(|e| &e.rows)
            .map(|r| r.method.len())
            .fold(20, usize::max);
        for e in &self.experiments {
            writeln!(f)?;
            writeln!(f, "Experiment {}: {}", e.id, e.title)?;
            writeln!(f, "  {}", e.description)?;
            writeln!(
                f,
                "  {:<width$} {:>9} {:>10} {:>9} {:>10}",
                "method", "domain", "value", "std", "std error"
            )?;
            for r in &e.rows {
                let domain = format!("[{}, {}]", r.domain.0, r.domain.1);
                writeln!(
                    f,
                    "  {:<width$} {:>9} {:>10.3} {:>9.3} {:>10.4}",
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
