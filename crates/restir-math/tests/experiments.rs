//! The founding document's 1-D experiments, checked against closed forms: ground truths,
//! unbiasedness of RIS and of the unbiased reuse modes, the bias of `none` and of the planted
//! |Z| counts, variance against Monte Carlo and (experiment 3's reuse) against RIS alone, and
//! the distribution of the selected samples.

use std::sync::OnceLock;

use restir_math::experiments::{
    chi_square, experiment1_target, experiment3_targets, experiment3_with, reservoir_reuse_method,
    run_all, Experiment, ExperimentsReport, Row, SineTarget, ZCount, CANDIDATES, NAIVE_AT_Y, REUSE,
    REUSE_AT_Y,
};
use restir_math::BiasMode;
use restir_math::Pcg32;

const RUNS: usize = 10_000;
const SEED: u32 = 0;

/// Chi-square bins (equal probability under the target) and the 0.1 % upper quantile of the
/// chi-square distribution with BINS - 1 = 19 degrees of freedom.
const BINS: usize = restir_math::experiments::CHI_SQUARE_BINS;
const CHI2_19_Q999: f64 = 43.82;

fn report() -> &'static ExperimentsReport {
    static REPORT: OnceLock<ExperimentsReport> = OnceLock::new();
    REPORT.get_or_init(|| run_all(RUNS, SEED))
}

/// The mean test every unbiased row must pass: within 3 standard errors of `truth`.
fn mean_within_three_standard_errors(row: &Row, truth: f64) -> bool {
    row.z_score(truth).abs() < 3.0
}

/// Midpoint rule with `n` points over [lo, hi].
fn midpoint(f: impl Fn(f64) -> f64, (lo, hi): (f64, f64), n: usize) -> f64 {
    let dx = (hi - lo) / n as f64;
    (0..n).map(|i| f(lo + (i as f64 + 0.5) * dx)).sum::<f64>() * dx
}

fn experiment(id: u32) -> &'static Experiment {
    report()
        .experiments
        .iter()
        .find(|e| e.id == id)
        .unwrap_or_else(|| panic!("no experiment {id}"))
}

/// Integral of 4 + 2 sin(2x) over [a, b].
fn sine_integral(a: f64, b: f64) -> f64 {
    4.0 * (b - a) + (2.0 * a).cos() - (2.0 * b).cos()
}

/// Integral of 3 + 2 cos(1.5x) over [a, b].
fn cosine_integral(a: f64, b: f64) -> f64 {
    3.0 * (b - a) + 4.0 / 3.0 * ((1.5 * b).sin() - (1.5 * a).sin())
}

#[test]
fn ground_truths_match_closed_forms() {
    let cases = [
        (1, (0.0, 10.0), 41.0 - 20f64.cos()),
        (2, (0.0, 6.0), 25.0 - 12f64.cos()),
        (2, (4.0, 10.0), 24.0 + 8f64.cos() - 20f64.cos()),
        (2, (0.0, 10.0), 41.0 - 20f64.cos()),
        (
            3,
            (0.0, 6.0),
            sine_integral(0.0, 2.0) + sine_integral(3.0, 4.5) + sine_integral(5.0, 6.0),
        ),
        (
            3,
            (4.0, 10.0),
            cosine_integral(4.0, 5.25) + cosine_integral(5.75, 7.0) + cosine_integral(8.0, 10.0),
        ),
    ];
    for (id, domain, exact) in cases {
        let truth = experiment(id).truth(domain).expect("a ground-truth row");
        assert!(
            (truth - exact).abs() < 1e-6,
            "experiment {id} {domain:?}: {truth} vs {exact}"
        );
    }
    // The document's table 2 values.
    assert!((experiment(2).truth((0.0, 6.0)).unwrap() - 24.156).abs() < 1e-3);
    assert!((experiment(2).truth((4.0, 10.0)).unwrap() - 23.446).abs() < 1e-3);
}

#[test]
fn closed_form_integrals_match_quadrature() {
    // Independent of the closed form: midpoint rule over the masked function itself.
    let [t1, t2] = experiment3_targets();
    for t in [experiment1_target(), t1, t2] {
        let sum = midpoint(|x| t.eval(x), t.domain, 1_000_000);
        assert!((sum - t.total()).abs() < 1e-4, "{sum} vs {}", t.total());
        assert!((t.integral(t.domain.0, t.quantile(0.3)) / t.total() - 0.3).abs() < 1e-9);
    }
}

#[test]
fn unbiased_estimators_are_within_three_standard_errors() {
    let mut checked = 0;
    for e in &report().experiments {
        for row in e.rows.iter().filter(|r| r.method != "ground truth") {
            if row.method == reservoir_reuse_method(BiasMode::None) {
                continue;
            }
            assert!(row.runs >= 10_000);
            let truth = e
                .truth(row.domain)
                .expect("a ground truth for every domain");
            assert!(
                mean_within_three_standard_errors(row, truth),
                "experiment {} {} {:?}: {} vs {truth} (z = {:.2})",
                e.id,
                row.method,
                row.domain,
                row.value,
                row.z_score(truth)
            );
            checked += 1;
        }
    }
    // 2 + 7 + 8 estimator rows (Monte Carlo included): none of them silently missing.
    assert_eq!(checked, 17);
}

#[test]
fn ris_has_at_most_a_third_of_monte_carlos_std() {
    let mut checked = 0;
    for e in &report().experiments {
        for mc in e.rows.iter().filter(|r| r.method == "Monte Carlo") {
            let ris = e.row("RIS", mc.domain).expect("an RIS row per domain");
            assert!(
                ris.std <= mc.std / 3.0,
                "experiment {} {:?}: RIS std {} vs Monte Carlo {}",
                e.id,
                mc.domain,
                ris.std,
                mc.std
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 6);
}

#[test]
fn selected_samples_follow_the_normalised_target() {
    for e in &report().experiments {
        assert_eq!(e.selected_samples.len(), RUNS, "experiment {}", e.id);
        let chi2 = e.chi_square(BINS);
        assert_eq!(chi2.dof, BINS - 1);
        assert!(
            chi2.statistic < CHI2_19_Q999,
            "experiment {} ({}): chi2 = {} with {} dof",
            e.id,
            e.selected_by,
            chi2.statistic,
            chi2.dof
        );
    }
}

#[test]
fn chi_square_rejects_samples_that_ignore_the_target() {
    // Uniform samples (what Monte Carlo draws) against each experiment's target: the test
    // above must be able to fail.
    for e in &report().experiments {
        let (lo, hi) = e.histogram_target.domain;
        let mut rng = Pcg32::new(5);
        let uniform: Vec<f64> = (0..RUNS).map(|_| lo + (hi - lo) * rng.next_f64()).collect();
        let chi2 = chi_square(&uniform, &e.histogram_target, BINS);
        assert!(
            chi2.statistic > CHI2_19_Q999,
            "experiment {}: {}",
            e.id,
            chi2.statistic
        );
    }
}

/// The integral of p_hat_1 where p_hat_2 is positive too.
fn shared_integral(t1: &SineTarget) -> f64 {
    [(4.0, 4.5), (5.0, 5.25), (5.75, 6.0)]
        .iter()
        .map(|&(a, b)| t1.integral(a, b))
        .sum()
}

#[test]
fn biased_reservoir_reuse_is_detected_and_matches_its_closed_form() {
    let e = experiment(3);
    let d1 = (0.0, 6.0);
    let truth = e.truth(d1).unwrap();
    let none = e.row(&reservoir_reuse_method(BiasMode::None), d1).unwrap();
    assert!(
        none.z_score(truth) < -5.0,
        "1/M reuse is not detectably biased: {} vs {truth}",
        none.value
    );
    // E[1/M reuse] = (1/2) integral of p_hat_1 + (1/2) integral of p_hat_1 over the part of
    // [0, 6] where p_hat_2 > 0 as well (both reservoirs have M = 32).
    let [t1, _] = experiment3_targets();
    let expected = 0.5 * truth + 0.5 * shared_integral(&t1);
    assert!(
        none.z_score(expected).abs() < 3.0,
        "1/M reuse: {} vs its expectation {expected}",
        none.value
    );
    for mode in [BiasMode::Naive, BiasMode::Mis] {
        let row = e.row(&reservoir_reuse_method(mode), d1).unwrap();
        assert!(
            mean_within_three_standard_errors(row, truth),
            "{mode}: {}",
            row.value
        );
    }
}

/// The variance of a sum of `count` independent terms f(x), x uniform on `domain`.
fn variance_of_sum(count: usize, f: impl Fn(f64) -> f64, domain: (f64, f64)) -> f64 {
    let (width, n) = (domain.1 - domain.0, 1_000_000);
    let mean = midpoint(&f, domain, n) / width;
    let square = midpoint(|x| f(x).powi(2), domain, n) / width;
    count as f64 * (square - mean * mean)
}

#[test]
fn experiment3_reuse_keeps_the_spread_of_ris_alone_and_is_unbiased() {
    let e = experiment(3);
    let d1 = (0.0, 6.0);
    let truth = e.truth(d1).unwrap();
    let ris = e.row("RIS", d1).unwrap();
    let reuse = e.row(REUSE, d1).unwrap();
    assert!(reuse.runs >= 10_000 && reuse.runs == ris.runs);
    assert!(
        reuse.std <= 1.25 * ris.std,
        "reuse std {} vs RIS alone {}",
        reuse.std,
        ris.std
    );
    assert!(
        mean_within_three_standard_errors(reuse, truth),
        "reuse: {} vs {truth} (z = {:.2})",
        reuse.value,
        reuse.z_score(truth)
    );

    // Both are sums over candidates (f = p_hat_1): RIS alone (1/32) sum_i 6 p_hat_1(x_i) over
    // pixel 1's 32, the reuse sum_j 6 p_hat_1(x_j) / |Z(x_j)| over pixel 1's 32 and pixel 2's
    // 32 where p_hat_2 > 0. Their exact stds by quadrature pin the estimators down.
    let [t1, t2] = experiment3_targets();
    let m = CANDIDATES as f64;
    let z = |x: f64| m * ((t1.eval(x) > 0.0) as u8 + (t2.eval(x) > 0.0) as u8) as f64;
    let term = |x: f64| {
        if t1.eval(x) > 0.0 {
            6.0 * t1.eval(x) / z(x)
        } else {
            0.0
        }
    };
    let from_pixel2 = |x: f64| if t2.eval(x) > 0.0 { term(x) } else { 0.0 };
    let ris_exact = variance_of_sum(CANDIDATES, |x| 6.0 * t1.eval(x) / m, d1).sqrt();
    let reuse_exact = (variance_of_sum(CANDIDATES, term, d1)
        + variance_of_sum(CANDIDATES, from_pixel2, t2.domain))
    .sqrt();
    for (row, exact) in [(ris, ris_exact), (reuse, reuse_exact)] {
        assert!(
            (row.std / exact - 1.0).abs() < 0.03,
            "{}: std {} vs exact {exact}",
            row.method,
            row.std
        );
    }

    // The document's form, 1/|Z(y)| at the selected sample, is unbiased too, but its factor
    // jumps by 2x with y.
    let at_y = e.row(REUSE_AT_Y, d1).unwrap();
    assert!(
        mean_within_three_standard_errors(at_y, truth),
        "{}",
        at_y.value
    );
    assert!(at_y.std > 2.0 * ris.std, "{} vs {}", at_y.std, ris.std);
}

#[test]
fn planted_z_counts_fail_the_mean_test_by_their_closed_forms() {
    let [t1, _] = experiment3_targets();
    let d1 = (0.0, 6.0);
    let truth = t1.total();
    let cases = [
        (ZCount::Targets, truth),
        // Pixel 2 passes on no candidate from (5.25, 5.75) but is counted there: half of
        // p_hat_1 is lost on that interval.
        (ZCount::Sources, truth - 0.5 * t1.integral(5.25, 5.75)),
        // 1/64 everywhere: pixel 2's 32 count where they cannot land.
        (ZCount::All, 0.5 * (truth + shared_integral(&t1))),
    ];
    for (count, expected) in cases {
        let e = experiment3_with(count, RUNS, SEED + 1);
        for method in [REUSE, REUSE_AT_Y] {
            let row = e.row(method, d1).unwrap();
            assert!(
                mean_within_three_standard_errors(row, expected),
                "{count:?} {method}: {} vs its expectation {expected}",
                row.value
            );
            if count != ZCount::Targets {
                assert!(
                    row.z_score(truth) < -5.0,
                    "{count:?} {method}: {} is not detectably below {truth}",
                    row.value
                );
            }
        }
    }
}

#[test]
fn report_is_reproducible_and_serialises() {
    let small = run_all(100, 7);
    assert_eq!(small, run_all(100, 7));
    assert_ne!(
        small.experiments[0].rows[1],
        run_all(100, 8).experiments[0].rows[1]
    );
    assert_eq!(small.candidates, CANDIDATES);
    let json: serde_json::Value = serde_json::from_str(&small.to_json().unwrap()).unwrap();
    let rows = &json["experiments"][1]["rows"];
    assert_eq!(rows.as_array().unwrap().len(), 10);
    assert_eq!(rows[9]["method"], NAIVE_AT_Y);
    assert_eq!(rows[0]["domain"], serde_json::json!([0.0, 6.0]));
    let rows = &json["experiments"][2]["rows"];
    assert_eq!(rows.as_array().unwrap().len(), 11);
    assert_eq!(rows[6]["method"], REUSE);
    assert_eq!(rows[7]["method"], REUSE_AT_Y);
    assert_eq!(
        json["experiments"][2]["selected_samples"]
            .as_array()
            .unwrap()
            .len(),
        small.experiments[2].selected_samples.len()
    );
    let text = small.to_string();
    assert!(
        text.contains("RIS(reservoir reuse, mis)")
            && text.contains("RIS(reuse)")
            && text.contains("[4, 10]"),
        "{text}"
    );
}
