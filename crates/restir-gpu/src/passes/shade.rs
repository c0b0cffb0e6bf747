//! `shade`: f * Le * G * V * W of each pixel's final reservoir (or, under
//! `Shading::Inputs`, the last reuse pass's sum_i m_i W_i f V already in `radiance`), plus the
//! emission seen -> `radiance`. Groups: scene, frame, reservoirs (reading the final buffer).
pub const NAME: &str = "shade";
