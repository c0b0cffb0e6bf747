//! The measured comparison of the estimators on one scene (`restir compare`, whose command
//! line is the CLI's).
//!
//! A high-spp `nee` render (or an EXR written earlier) is the reference. Every configuration
//! of [`standard_configurations`] is rendered twice: at equal spp (N iterations each) and at
//! equal wall time (each renders until the time `nee` took for its N iterations, or a given
//! budget, is spent). Each render is scored against the reference by
//!
//! - relMSE = mean over pixels and RGB channels of (a - b)^2 / (b^2 + 0.01) (a the render,
//!   b the reference; the 0.01 keeps black pixels from dominating), [`rel_mse`];
//! - its ratio to the relMSE of `nee` under the same budget;
//! - the mean-luminance ratio (render / reference), [`luminance_ratio`]: 1 for an unbiased
//!   estimator up to noise, below 1 where a biased one darkens;
//! - block by block ([`blocks`], `--block 32`): the block whose mean-luminance ratio is
//!   furthest from 1, and the block with the largest |z| against both images' standard errors
//!   (the render's iterations; the reference's iterations or `--reference-stderr`), since a
//!   region can be wrong while the image mean is right.
//!
//! The reference's own noise adds to every relMSE: for a reference of R iterations with
//! per-pixel sample variance s^2, the expected addition is mean(s^2 / R / (b^2 + 0.01))
//! ([`reference_noise_floor`]), which the report prints so that one can see that it is
//! negligible. The reference is rendered with a seed distinct from the test renders' so that
//! the two are independent (an `nee` test render with the reference's seed would repeat the
//! reference's first iterations and look better than it is).
//!
//! Every pipeline is compiled before anything is timed: llvmpipe compiles a shader at its first
//! dispatch, so each method is first run once on a tiny image ([`warm_up`]).
//!
//! - [`plan`]: the configurations and budgets;
//! - [`run`](mod@run): the renders, in order;
//! - [`metrics`]: the scores and the reference image;
//! - [`report`]: the table and the JSON.

pub mod blocks;
pub mod metrics;
pub mod plan;
pub mod report;
pub mod run;

pub use blocks::{BlockComparison, BlockImage};
pub use metrics::{
    luminance_ratio, mean_luminance, reference_noise_floor, rel_mse, Reference, REL_MSE_EPSILON,
};
pub use plan::{
    select_configurations, standard_configurations, Budget, Configuration, EqualTime, Plan,
};
pub use report::{Report, RowReport};
pub use run::{
    compare, measure, output_blocks, render_blocks, warm_up, Comparison, Row, REFERENCE_SEED_OFFSET,
};
