//! The camera of a glTF camera animation ([`CameraAnimation`]) at a time.

use glam::{Mat4, Quat, Vec3};

use super::CameraTrack;
use crate::keyframes::CameraAnimation;
use crate::scene::Camera;

impl CameraTrack for CameraAnimation {
    /// The rigid part of [`Self::world_at`], as the loader makes the still camera. Where the
    /// animation makes the transform degenerate (a scale of 0), the orientation is the
    /// product of the chain's rotations and the position the node's world origin.
    fn camera_at(&self, t: f32) -> Camera {
        let world = self.world_at(t);
        let world_from_camera = crate::load::rigid(world).unwrap_or_else(|| {
            let rotation = self
                .chain
                .iter()
                .fold(Quat::IDENTITY, |r, node| r * node.rotation_at(t));
            let position = world.w_axis.truncate();
            let position = if position.is_finite() {
                position
            } else {
                Vec3::ZERO
            };
            Mat4::from_rotation_translation(rotation.normalize(), position)
        });
        Camera {
            world_from_camera,
            yfov: self.yfov,
        }
    }

    fn time_range(&self) -> Option<(f32, f32)> {
        Some((self.start, self.end))
    }

    fn describe(&self) -> String {
        let name = self
            .name
            .as_ref()
            .map_or(String::new(), |n| format!(" \"{n}\""));
        let animated = self.chain.iter().filter(|n| n.is_animated()).count();
        format!(
            "glTF animation {}{name}: {animated} of the camera's {} nodes (its own and its \
             ancestors) move, keyframes from {} s to {} s",
            self.animation,
            self.chain.len(),
            self.start,
            self.end
        )
    }
}
