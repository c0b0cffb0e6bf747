//! `nee`: the next-event-estimation baseline, one power-sampled light sample and one shadow
//! ray per pixel -> `radiance`. Groups: scene, frame.
pub const NAME: &str = "nee";
