//! `spatial_reuse`: one pass of spatial reuse over K neighbours in a disk, ping-ponging
//! between reservoir buffers A and B. Groups: scene, frame, reservoirs (step k from the
//! current buffer into the other). Under `Shading::Inputs` it also writes the
//! selection-averaged estimate to `radiance`.
pub const NAME: &str = "spatial_reuse";
