//! The statistical tests, one module per topic, sharing one device: unbiasedness of every
//! estimator against high-spp references, block by block against Mitsuba 3 references, the
//! variance comparisons, reuse across frames, and the golden checksums (bitwise regression).

#[path = "../common/mod.rs"]
mod common;

mod blockwise;
mod compare;
mod generated;
mod golden;
mod reuse_gain;
mod temporal;
mod unbiased;
mod unbiased_paths;
