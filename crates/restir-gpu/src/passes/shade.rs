//! `shade`: f * Le * G * V * W of each pixel's final reservoir, plus the emission seen ->
//! `radiance`. Groups: scene, frame, reservoirs (reading the final buffer).
pub const NAME: &str = "shade";
