//! The data of a glTF camera animation: keyframe tracks and their interpolation
//! ([`sampler`]), the camera's node and its ancestors with their rest transforms and the
//! tracks that move them. A leaf module (the scene holds a [`CameraAnimation`]); the camera
//! it gives at a time is [`crate::animation`]'s.

mod sampler;

use glam::{Mat4, Quat, Vec4};

pub use sampler::{hermite, slerp, Interpolation, Track};

/// One node of the chain from a scene root down to the camera's node.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainNode {
    /// The glTF node index.
    pub node: usize,
    /// The node's local transform as the file gives it (the matrix the loader used for the
    /// still camera).
    pub rest: Mat4,
    /// The same as translation, rotation (x, y, z, w) and scale (decomposed when the file
    /// gives a matrix); the properties no track animates keep these values.
    pub translation: [f32; 3],
    pub rotation: [f32; 4],
    pub scale: [f32; 3],
    pub translation_track: Option<Track>,
    pub rotation_track: Option<Track>,
    pub scale_track: Option<Track>,
}

impl ChainNode {
    pub fn is_animated(&self) -> bool {
        self.translation_track.is_some()
            || self.rotation_track.is_some()
            || self.scale_track.is_some()
    }

    /// The local transform at time `t`: the rest matrix when nothing animates the node, else
    /// T * R * S of the sampled (or rest) properties, computed as the gltf crate computes a
    /// node's matrix (so a node sampled at its rest values gives its rest matrix).
    pub fn local_at(&self, t: f32) -> Mat4 {
        if !self.is_animated() {
            return self.rest;
        }
        let xyz = |track: &Option<Track>, rest: [f32; 3]| {
            track
                .as_ref()
                .map_or(rest, |k| k.sample(t).truncate().into())
        };
        let rotation = self
            .rotation_track
            .as_ref()
            .map_or(self.rotation, |k| k.sample(t).into());
        let transform = gltf::scene::Transform::Decomposed {
            translation: xyz(&self.translation_track, self.translation),
            rotation,
            scale: xyz(&self.scale_track, self.scale),
        };
        Mat4::from_cols_array_2d(&transform.matrix())
    }

    /// The rotation alone at time `t`.
    pub fn rotation_at(&self, t: f32) -> Quat {
        let r = match &self.rotation_track {
            Some(k) => k.sample(t),
            None => Vec4::from(self.rotation),
        };
        Quat::from_vec4(r).normalize()
    }
}

/// A glTF animation that moves the camera: its node's or an ancestor's translation, rotation
/// or scale. Sampled at a time, it gives the camera the loader would make of the file with
/// every animated property set to its value at that time.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraAnimation {
    /// The glTF animation played (the first one that moves the camera).
    pub animation: usize,
    pub name: Option<String>,
    /// A scene root first, the camera's node last.
    pub chain: Vec<ChainNode>,
    /// The camera's vertical field of view (not animated).
    pub yfov: f32,
    /// The earliest and latest keyframe times of the tracks that move the camera (seconds);
    /// the camera stands still outside.
    pub start: f32,
    pub end: f32,
}

impl CameraAnimation {
    /// The camera's node's world transform at time `t` (scale included).
    pub fn world_at(&self, t: f32) -> Mat4 {
        self.chain
            .iter()
            .fold(Mat4::IDENTITY, |world, node| world * node.local_at(t))
    }
}
