//! `accumulate`: running mean and second moment of `radiance` over iterations, plus the AOVs
//! -> `accumulators`. Groups: scene, frame.
pub const NAME: &str = "accumulate";
