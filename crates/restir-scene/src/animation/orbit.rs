//! `--orbit SECONDS`: a camera circling the scene from outside.

use glam::Vec3;

use super::{look_at, CameraTrack};
use crate::scene::{Bounds, Camera};

/// A camera on a circle about the vertical axis (+Y) through the centre of the scene's
/// bounds, always looking at the centre, one full turn every `seconds`: at the default
/// camera's distance ([`Camera::looking_at`]: the bounds' bounding sphere fills the 45 degree
/// view, so the whole scene stays in view and the camera outside it, whatever the scene's
/// own camera) and field of view, `elevation` above the centre's horizontal plane. It starts
/// on the +Z side (at elevation 0, the default camera up to rounding) and turns the positive
/// way about +Y (from +Z towards +X).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub center: Vec3,
    /// From the centre to the camera.
    pub distance: f32,
    /// Radians above the horizontal plane through the centre (negative: below).
    pub elevation: f32,
    pub seconds: f32,
}

impl Orbit {
    /// The largest elevation, in degrees, up or down (the view direction must not be
    /// vertical, where "up" is undefined).
    pub const MAX_ELEVATION_DEGREES: f32 = 89.0;

    /// The orbit of the scene in `bounds`, one turn in `seconds`, `elevation_degrees` above
    /// the centre. The error says what is wrong with the arguments.
    pub fn new(bounds: Bounds, seconds: f32, elevation_degrees: f32) -> Result<Orbit, String> {
        if !(seconds.is_finite() && seconds > 0.0) {
            return Err(format!(
                "--orbit {seconds}: the time of one turn must be a positive number of seconds"
            ));
        }
        let max = Self::MAX_ELEVATION_DEGREES;
        if elevation_degrees.is_nan() || elevation_degrees.abs() > max {
            return Err(format!(
                "--orbit-elevation {elevation_degrees}: the elevation is between -{max} and \
                 {max} degrees"
            ));
        }
        let still = Camera::looking_at(bounds);
        let center = if bounds.is_empty() {
            Vec3::ZERO
        } else {
            bounds.center()
        };
        let distance = (still.position() - center).length();
        Ok(Orbit {
            center: if center.is_finite() {
                center
            } else {
                Vec3::ZERO
            },
            distance,
            elevation: elevation_degrees.to_radians(),
            seconds,
        })
    }

    /// The angle turned at time `t` (radians, in [0, 2 pi)).
    pub fn angle(&self, t: f32) -> f32 {
        std::f32::consts::TAU * (t / self.seconds).rem_euclid(1.0)
    }
}

impl CameraTrack for Orbit {
    fn camera_at(&self, t: f32) -> Camera {
        let angle = self.angle(t);
        let angle = if angle.is_finite() { angle } else { 0.0 };
        let (sin, cos) = angle.sin_cos();
        let (sin_e, cos_e) = self.elevation.sin_cos();
        let direction = Vec3::new(sin * cos_e, sin_e, cos * cos_e);
        let position = self.center + self.distance * direction;
        look_at(position, self.center, Vec3::Y, Camera::DEFAULT_YFOV)
            .expect("an orbit's elevation is within 89 degrees and its distance positive")
    }

    fn time_range(&self) -> Option<(f32, f32)> {
        None
    }

    fn describe(&self) -> String {
        let c = self.center;
        format!(
            "an orbit about the vertical axis through ({}, {}, {}) at {} from it, {} degrees \
             up, one turn in {} s",
            c.x,
            c.y,
            c.z,
            self.distance,
            self.elevation.to_degrees(),
            self.seconds
        )
    }
}
