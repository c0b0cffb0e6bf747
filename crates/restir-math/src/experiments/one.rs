//! Experiment 1: RIS alone. p_hat(x) = 4 + 2 sin(2x) on [0, 10] with uniform candidates;
//! integral 41 - cos 20 = 40.59192.

use super::{
    estimate, experiment1_target, monte_carlo, ris, target_curve, Column, Experiment, Row,
    CANDIDATES,
};
use crate::rng::Pcg32;

/// Experiment 1: RIS against Monte Carlo for one target and one uniform source.
pub(super) fn experiment1(runs: usize, rng: &mut Pcg32) -> Experiment {
    const ID: u32 = 1;
    let target = experiment1_target();
    let domain = target.domain;
    let mut mc = Column::new("Monte Carlo", domain, runs);
    let mut ris_column = Column::new("RIS", domain, runs);
    let mut selected = Vec::with_capacity(runs);
    for _ in 0..runs {
        mc.estimates.push(monte_carlo(&target, domain, rng));
        let r = ris(&target, domain, rng, None);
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
