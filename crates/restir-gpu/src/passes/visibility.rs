//! `visibility`: a shadow ray for each canonical reservoir's sample; occluded -> W = 0, in
//! place in buffer A. Groups: scene, frame, reservoirs (fill A).
pub const NAME: &str = "visibility";
