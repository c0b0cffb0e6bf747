//! restir's laboratory, beside the renderer: what measures it rather than what it is made of.
//!
//! - [`compare`]: the image metrics (relMSE, the luminance ratio, the reference's noise
//!   floor), the block statistics ([`compare::BlockImage`], [`compare::blocks::bonferroni_z`]),
//!   the reference image and the measured comparison of the estimators (`restir compare`);
//! - [`estimate`]: per-pixel and block estimates with standard errors and the tests that two
//!   agree (the integration tests' machinery, as `common::estimate`);
//! - [`scenes`]: the seeded, randomized test scenes (`restir generate-test-scene`);
//! - [`mitsuba`]: the one runner of Mitsuba 3 (`scripts/mitsuba_reference.py`) and its
//!   on-disk cache; [`references`]: the references committed under `tests/data/references/`,
//!   their manifest and the check that they are current; [`committed_estimates`]: restir's
//!   own high-spp `nee` references committed beside them;
//! - [`bench_equal_time`] and [`bench_animation`]: the cores of `restir bench-equal-time` and
//!   `restir bench-animation`;
//! - [`files`]: the caches' keys, atomic writes and the scenes the benches load.
//!
//! The command lines (clap) are the CLI's (`restir::lab`): this crate takes what it needs
//! from them as plain values, and a method's `restir render` arguments through a
//! [`bench_equal_time::Prepare`] the CLI gives.

pub mod bench_animation;
pub mod bench_equal_time;
pub mod committed_estimates;
pub mod compare;
pub mod estimate;
pub mod files;
pub mod mitsuba;
pub mod references;
pub mod scenes;
