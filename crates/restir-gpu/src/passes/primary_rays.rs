//! `primary_rays`: one jittered camera ray per pixel -> this iteration's G-buffer
//! (`surfaces`). Groups: scene, frame.
pub const NAME: &str = "primary_rays";
