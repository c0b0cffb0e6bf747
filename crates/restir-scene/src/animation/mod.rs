//! Camera animation: what moves the camera from frame to frame of `restir render --frames`.
//! Only the camera moves; meshes, lights and materials stay as loaded (docs/USAGE.md,
//! "Animation").
//!
//! Three sources, each a [`CameraTrack`] (a camera at a time):
//! - [`CameraAnimation`]: the file's glTF animation of the camera's node or its ancestors
//!   (translation, rotation and scale channels; STEP, LINEAR with slerp, CUBICSPLINE), read
//!   by the loader into [`Scene::camera_animation`](crate::Scene::camera_animation);
//! - [`CameraPath`]: keyframes of position, look-at target, up and field of view from a JSON
//!   file (`--camera-path`), interpolated by a time-parameterised Catmull-Rom spline (or
//!   linearly);
//! - [`Orbit`]: the scene's camera turned about the vertical axis through the centre of the
//!   scene's bounds (`--orbit SECONDS`).
//!
//! A still [`Camera`] is a track too (it never moves).

mod gltf;
mod orbit;
mod path;

use glam::{Mat4, Vec3};

pub use crate::keyframes::{hermite, slerp, CameraAnimation, ChainNode, Interpolation, Track};
pub use orbit::Orbit;
pub use path::{CameraPath, CameraPathError, PathInterpolation, PathKeyframe};

use crate::scene::Camera;

/// A camera at each time (seconds).
pub trait CameraTrack {
    /// The camera at time `t`.
    fn camera_at(&self, t: f32) -> Camera;
    /// The times between which the camera moves (it stands still before and after), None
    /// when it never moves or moves forever (an orbit).
    fn time_range(&self) -> Option<(f32, f32)>;
    /// One line for the log: what moves the camera.
    fn describe(&self) -> String;
}

impl CameraTrack for Camera {
    fn camera_at(&self, _t: f32) -> Camera {
        *self
    }
    fn time_range(&self) -> Option<(f32, f32)> {
        None
    }
    fn describe(&self) -> String {
        "the scene's camera, standing still (no glTF camera animation, --orbit or \
         --camera-path)"
            .into()
    }
}

/// The camera at `position` looking at `target`, `up` giving which way is up (made
/// orthogonal to the view direction), with vertical field of view `yfov` (radians). None when
/// the target is the position, or `up` is zero or parallel to the view direction.
pub fn look_at(position: Vec3, target: Vec3, up: Vec3, yfov: f32) -> Option<Camera> {
    let forward = (target - position).normalize_or_zero();
    let right = forward.cross(up).normalize_or_zero();
    if forward == Vec3::ZERO || right == Vec3::ZERO || !position.is_finite() {
        return None;
    }
    let up = right.cross(forward);
    Some(Camera {
        world_from_camera: Mat4::from_cols(
            right.extend(0.0),
            up.extend(0.0),
            (-forward).extend(0.0),
            position.extend(1.0),
        ),
        yfov,
    })
}
