//! Experiment 2: the target of experiment 1, candidates from two sources, uniform on [0, 6]
//! and uniform on [4, 10] (two pixels whose source pdfs cover different parts of the domain).
//!
//! Rows [0, 6] (25 - cos 12 = 24.15615) and [4, 10] (24 + cos 8 - cos 20 = 23.44642) use each
//! source alone (32 candidates). Row [0, 10] takes 16 candidates from each source, keeping
//! M = 32 candidates in all as the document's experiments do, with the naive correction:
//! 1/|Z(x)| in place of 1/M, |Z(x)| = 16 [x in [0, 6]] + 16 [x in [4, 10]] being the number
//! of candidates whose source could have produced x. "RIS" applies it to every candidate
//! (generalised RIS, the project's `naive` mode); [`NAIVE_AT_Y`] applies it at the selected
//! sample only, as the document and Bitterli et al. 2020 write it (formulas at
//! [`naive_forms`]). Both are unbiased; the second is about 3x noisier (its 1/|Z(y)| jumps by
//! 2x with y), which is why the renderer evaluates the MIS weights at every input.

use super::{
    covering, estimate, experiment1_target, monte_carlo, naive_forms, ris, target_curve, uniform,
    Candidate, Column, Experiment, Row, CANDIDATES,
};
use crate::rng::Pcg32;

/// The method name of experiment 2's second [0, 10] estimator: the naive correction applied
/// at the selected sample only (Bitterli et al. 2020), instead of at every candidate.
pub const NAIVE_AT_Y: &str = "RIS(1/|Z(y)|)";

/// Experiment 2 (see the module documentation): per run, Monte Carlo and RIS from each
/// source alone, then Monte Carlo over [0, 10] and both forms of the naive correction over
/// 16 + 16 candidates.
pub(super) fn experiment2(runs: usize, rng: &mut Pcg32) -> Experiment {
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
    let z = |x: f64| (covering(&[a, b], x) * per_source) as f32;
    let mut selected = Vec::with_capacity(runs);
    let mut candidates = Vec::with_capacity(CANDIDATES);
    for _ in 0..runs {
        for (k, domain) in [a, b].into_iter().enumerate() {
            columns[2 * k]
                .estimates
                .push(monte_carlo(&target, domain, rng));
            let r = ris(&target, domain, rng, None);
            columns[2 * k + 1].estimates.push(estimate(&target, &r));
        }
        columns[4].estimates.push(monte_carlo(&target, whole, rng));

        // The same 16 + 16 candidates and uniforms feed both forms of the naive correction.
        candidates.clear();
        for source in [a, b] {
            let width = source.1 - source.0;
            for _ in 0..per_source {
                let x = uniform(rng, source);
                let u = rng.next_f32();
                let w = (target.eval(x) * width) as f32;
                candidates.push(Candidate { x, w, u });
            }
        }
        let [per_candidate, at_y] = naive_forms(&candidates, &target, z);
        columns[5].estimates.push(estimate(&target, &per_candidate));
        selected.extend(per_candidate.sample);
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
