//! `spatial_reuse`: one pass of spatial reuse over K neighbours in a disk, ping-ponging
//! between reservoir buffers A and B. Groups: scene, frame, reservoirs (step k from the
//! current buffer into the other).
pub const NAME: &str = "spatial_reuse";
