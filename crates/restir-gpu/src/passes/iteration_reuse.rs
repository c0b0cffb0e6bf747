//! `iteration_reuse`: iteration s > 0 combines the canonical reservoirs (A) with the previous
//! iteration's final reservoirs (history, their M together capped) of random neighbours -> B
//! (and, under `Shading::Inputs`, the selection-averaged estimate to `radiance`).
//! Groups: scene, frame, reservoirs (history into B).
pub const NAME: &str = "iteration_reuse";
