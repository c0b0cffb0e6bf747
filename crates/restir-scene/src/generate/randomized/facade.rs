//! The facade of a city building, apart from the city's layout (city.rs) and the density
//! planning (density.rs), which both take facades, so that neither imports the other.

use glam::Vec3;

/// A street-facing wall of a building: `origin` its bottom corner (on the ground), running
/// `width` along `along` and `height` up, facing `normal` (both unit and horizontal).
#[derive(Clone, Copy, Debug)]
pub(super) struct Facade {
    pub(super) origin: Vec3,
    pub(super) along: Vec3,
    pub(super) normal: Vec3,
    pub(super) width: f32,
    pub(super) height: f32,
}

impl Facade {
    /// The point `t` along the facade, `y` up and `out` in front of it.
    pub(super) fn at(&self, t: f32, y: f32, out: f32) -> Vec3 {
        self.origin + self.along * t + Vec3::Y * y + self.normal * out
    }
}
