//! The randomised test scenes (`restir_lab::scenes`), one test binary: a module per concern,
//! [`common`] the scenes generated and loaded once and the geometry of their gaps.
//!
//! - [`randomized`]: every kind and seeds 0..=8 load cleanly, are exactly Lambertian,
//!   deterministic and small, and keep their gaps above the float32 floor;
//! - [`coverage`]: every feature the generator promises is there;
//! - [`density`]: cities of a requested emitter count;
//! - [`exposure`]: the direct light the camera sees is of order 0.05-1.

mod common;
mod coverage;
mod density;
mod exposure;
mod randomized;
