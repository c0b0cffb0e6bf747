//! `iteration_reuse`: iteration s > 0 combines the canonical reservoirs (A) with the previous
//! iteration's final reservoirs (history, M capped) of random neighbours -> B.
//! Groups: scene, frame, reservoirs (history into B).
pub const NAME: &str = "iteration_reuse";
