//! The camera's glTF animation: the first animation with a translation, rotation or scale
//! channel on the camera's node or one of its ancestors, read into a
//! [`CameraAnimation`]. Its samplers were validated with the rest of what the scene uses
//! (usage.rs); here every index is still checked, and the keyframe data is checked as the
//! spec requires (strictly increasing times, the right number of values).

use glam::{Mat4, Vec4};
use gltf::accessor::Dimensions;
use gltf::json;
use gltf::json::animation::Property;
use gltf::json::validation::Checked;

use super::usage::camera_channel;
use super::Loader;
use crate::error::SceneError;
use crate::keyframes::{CameraAnimation, ChainNode, Interpolation, Track};
use crate::scene::Camera;

fn property_name(p: Property) -> &'static str {
    match p {
        Property::Translation => "translation",
        Property::Rotation => "rotation",
        Property::Scale => "scale",
        Property::MorphTargetWeights => "weights",
    }
}

impl Loader<'_> {
    /// The animation of `camera` (the camera `walk_scene` returned), None when no animation
    /// moves it. Warns about what else the played animation moves (rendered still) and about
    /// other animations that move the camera (not played).
    pub(super) fn camera_animation(
        &mut self,
        camera: &Camera,
    ) -> Result<Option<CameraAnimation>, SceneError> {
        let Some(camera_node) = self.camera_node else {
            return Ok(None);
        };
        let root = self.doc.as_json();
        // The chain from the camera's node up to its scene root.
        let mut nodes = vec![camera_node];
        while let Some(parent) = self.usage.parent(nodes[nodes.len() - 1]) {
            if nodes.contains(&parent) || nodes.len() > root.nodes.len() {
                break;
            }
            nodes.push(parent);
        }
        nodes.reverse();
        let mut in_chain = vec![false; root.nodes.len()];
        for &n in &nodes {
            in_chain[n] = true;
        }
        let moving: Vec<usize> = (0..root.animations.len())
            .filter(|&a| {
                self.usage.animation(a)
                    && root.animations[a]
                        .channels
                        .iter()
                        .any(|c| camera_channel(c, &in_chain))
            })
            .collect();
        let Some(&played) = moving.first() else {
            return Ok(None);
        };
        if moving.len() > 1 {
            let others: Vec<String> = moving[1..].iter().map(|a| a.to_string()).collect();
            self.warnings.push(format!(
                "animations {} also move the camera; only animation {played} (the first) is \
                 played",
                others.join(", ")
            ));
        }
        let animation = &root.animations[played];
        let mut chain: Vec<ChainNode> = nodes.iter().map(|&n| self.chain_node(n)).collect();
        let mut others = Vec::new();
        for (c, channel) in animation.channels.iter().enumerate() {
            let node = channel.target.node.value();
            let what = |p: &str| format!("channel {c} (node {node} {p})");
            let error = |what: String, reason: String| SceneError::Animation {
                animation: played,
                what,
                reason,
            };
            if node >= root.nodes.len() {
                return Err(error(
                    format!("channel {c}"),
                    format!(
                        "its target node {node} does not exist (the file has {} nodes)",
                        root.nodes.len()
                    ),
                ));
            }
            if !camera_channel(channel, &in_chain) {
                if !in_chain[node] && !others.contains(&node) {
                    others.push(node);
                }
                continue;
            }
            let Checked::Valid(property) = channel.target.path else {
                unreachable!("camera_channel accepts valid paths only")
            };
            let what = what(property_name(property));
            let track = self
                .track(animation, channel, property)
                .map_err(|reason| error(what.clone(), reason))?;
            let at = nodes.iter().position(|&n| n == node).expect("in the chain");
            let slot = match property {
                Property::Translation => &mut chain[at].translation_track,
                Property::Rotation => &mut chain[at].rotation_track,
                _ => &mut chain[at].scale_track,
            };
            if slot.replace(track).is_some() {
                return Err(error(
                    what,
                    "an earlier channel of the animation already animates it (the spec \
                     allows one channel per node and property)"
                        .into(),
                ));
            }
        }
        for node in chain.iter().filter(|n| n.is_animated()) {
            if root.nodes[node.node].matrix.is_some() {
                self.warnings.push(format!(
                    "node {} is animated but has a matrix, which glTF forbids: its matrix is \
                     decomposed into translation, rotation and scale for the animation",
                    node.node
                ));
            }
        }
        if !others.is_empty() {
            self.warnings.push(format!(
                "animation {played} also moves {} nodes that are not the camera or its \
                 ancestors: only the camera is animated, meshes and lights stay where the file \
                 puts them",
                others.len()
            ));
        }
        let ranges = chain
            .iter()
            .flat_map(|n| [&n.translation_track, &n.rotation_track, &n.scale_track])
            .flatten()
            .map(Track::range);
        let (start, end) = ranges.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), (s, e)| {
            (a.min(s), b.max(e))
        });
        Ok(Some(CameraAnimation {
            animation: played,
            name: animation.name.clone(),
            chain,
            yfov: camera.yfov,
            start,
            end,
        }))
    }

    /// Node `n` of the chain at rest.
    fn chain_node(&self, n: usize) -> ChainNode {
        let transform = self
            .doc
            .nodes()
            .nth(n)
            .expect("the chain's nodes were walked")
            .transform();
        let rest = Mat4::from_cols_array_2d(&transform.clone().matrix());
        let (translation, rotation, scale) = transform.decomposed();
        ChainNode {
            node: n,
            rest,
            translation,
            rotation,
            scale,
            translation_track: None,
            rotation_track: None,
            scale_track: None,
        }
    }

    /// The keyframes of `channel` (the error is the reason only).
    fn track(
        &self,
        animation: &json::Animation,
        channel: &json::animation::Channel,
        property: Property,
    ) -> Result<Track, String> {
        let s = channel.sampler.value();
        let sampler = animation.samplers.get(s).ok_or_else(|| {
            format!(
                "its sampler {s} does not exist (the animation has {})",
                animation.samplers.len()
            )
        })?;
        let interpolation = match sampler.interpolation {
            Checked::Valid(json::animation::Interpolation::Step) => Interpolation::Step,
            Checked::Valid(json::animation::Interpolation::Linear) => Interpolation::Linear,
            Checked::Valid(json::animation::Interpolation::CubicSpline) => {
                Interpolation::CubicSpline
            }
            Checked::Invalid => {
                return Err(format!(
                    "sampler {s}'s interpolation is none of LINEAR, STEP, CUBICSPLINE"
                ))
            }
        };
        let accessor = |index: usize, what: &str| {
            self.doc
                .accessors()
                .nth(index)
                .ok_or_else(|| format!("sampler {s}'s {what} accessor {index} does not exist"))
        };
        let input = accessor(sampler.input.value(), "input")?;
        let output = accessor(sampler.output.value(), "output")?;
        let times = self
            .read_floats(&input, Dimensions::Scalar)
            .map_err(|e| format!("sampler {s}'s input (keyframe times): {e}"))?;
        let rotation = property == Property::Rotation;
        let dims = if rotation {
            Dimensions::Vec4
        } else {
            Dimensions::Vec3
        };
        let flat = self
            .read_floats(&output, dims)
            .map_err(|e| format!("sampler {s}'s output: {e}"))?;
        let values = if rotation {
            flat.chunks_exact(4).map(Vec4::from_slice).collect()
        } else {
            flat.chunks_exact(3)
                .map(|v| Vec4::new(v[0], v[1], v[2], 0.0))
                .collect()
        };
        Track::new(times, values, interpolation, rotation).map_err(|e| format!("sampler {s}: {e}"))
    }
}
