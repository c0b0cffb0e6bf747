//! `initial_ris`: M candidates per pixel through a weighted reservoir (RIS) -> the canonical
//! reservoirs (`reservoirs_out` = buffer A). Groups: scene, frame, reservoirs (fill A).
pub const NAME: &str = "initial_ris";
