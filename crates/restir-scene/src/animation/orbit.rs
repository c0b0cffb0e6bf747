//! `--orbit SECONDS`: the scene's camera carried round the scene.

use glam::{Mat4, Vec3};

use super::CameraTrack;
use crate::scene::{Bounds, Camera};

/// The scene's camera turned rigidly about the vertical axis (+Y) through the centre of the
/// scene's bounds, one full turn every `seconds`, the positive way about +Y (from +Z towards
/// +X: a camera on the +Z side moves to the +X side after a quarter turn). The
/// camera keeps its distance from the axis, its height and its pitch, and its view turns with
/// it: at time 0 (and every whole turn) it is exactly the scene's camera, so frame 0 of an
/// orbit is the still image. A camera on the axis turns on the spot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub base: Camera,
    /// A point of the axis: the centre of the scene's bounds.
    pub center: Vec3,
    pub seconds: f32,
}

impl Orbit {
    /// The orbit of `base` about the centre of `bounds` (the origin for empty bounds), one
    /// turn in `seconds`. The error says what is wrong with `seconds`.
    pub fn new(base: Camera, bounds: Bounds, seconds: f32) -> Result<Orbit, String> {
        if !(seconds.is_finite() && seconds > 0.0) {
            return Err(format!(
                "--orbit {seconds}: the time of one turn must be a positive number of seconds"
            ));
        }
        let center = if bounds.is_empty() {
            Vec3::ZERO
        } else {
            bounds.center()
        };
        Ok(Orbit {
            base,
            center,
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
        if angle == 0.0 || !angle.is_finite() {
            return self.base;
        }
        let turn = Mat4::from_translation(self.center)
            * Mat4::from_rotation_y(angle)
            * Mat4::from_translation(-self.center);
        Camera {
            world_from_camera: turn * self.base.world_from_camera,
            yfov: self.base.yfov,
        }
    }

    fn time_range(&self) -> Option<(f32, f32)> {
        None
    }

    fn describe(&self) -> String {
        let c = self.center;
        format!(
            "an orbit of the scene's camera about the vertical axis through ({}, {}, {}), one \
             turn in {} s",
            c.x, c.y, c.z, self.seconds
        )
    }
}
