//! Animations: TRS nodes and channels that move them (the camera animations of the tests).

use glam::{Quat, Vec3};
use serde_json::{json, Value};

use super::{nums, GltfBuilder, Section};
use crate::keyframes::Interpolation;

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimatedProperty {
    Translation,
    /// Values are quaternions x, y, z, w.
    Rotation,
    Scale,
}

impl AnimatedProperty {
    fn name(self) -> &'static str {
        match self {
            AnimatedProperty::Translation => "translation",
            AnimatedProperty::Rotation => "rotation",
            AnimatedProperty::Scale => "scale",
        }
    }
    fn components(self) -> usize {
        match self {
            AnimatedProperty::Rotation => 4,
            _ => 3,
        }
    }
}

/// One channel of [`GltfBuilder::animation`], with its own sampler.
#[derive(Clone, Copy, Debug)]
pub struct ChannelDesc<'a> {
    pub node: u32,
    pub property: AnimatedProperty,
    pub interpolation: Interpolation,
    pub times: &'a [f32],
    /// Flat: 3 (4 for rotations) components per value; one value per time, three (in-tangent,
    /// value, out-tangent) for CUBICSPLINE. Not checked: tests write malformed ones too.
    pub values: &'a [f32],
}

impl GltfBuilder {
    /// Gives `node` a translation, rotation and scale (written instead of its matrix, which
    /// they replace): an animated node must have them.
    pub fn set_trs(&mut self, node: u32, translation: Vec3, rotation: Quat, scale: Vec3) {
        self.nodes[node as usize].trs = Some((translation, rotation, scale));
    }

    fn f32_accessor(&mut self, values: &[f32], kind: &str, bounds: bool) -> u32 {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let per = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        let mut json = json!({"componentType": 5126, "count": values.len() / per, "type": kind});
        if bounds && !values.is_empty() {
            // glTF requires min/max on a sampler's input.
            let min = values.iter().copied().fold(f32::INFINITY, f32::min);
            let max = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            json["min"] = nums(&[min]);
            json["max"] = nums(&[max]);
        }
        self.accessor(Section::Animation, &bytes, json)
    }

    /// An animation of `channels`, each with its own sampler. Returns its index.
    pub fn animation(&mut self, name: Option<&str>, channels: &[ChannelDesc]) -> u32 {
        let mut samplers = Vec::new();
        let mut list = Vec::new();
        for (i, c) in channels.iter().enumerate() {
            let input = self.f32_accessor(c.times, "SCALAR", true);
            let kind = if c.property.components() == 4 {
                "VEC4"
            } else {
                "VEC3"
            };
            let output = self.f32_accessor(c.values, kind, false);
            samplers.push(json!({"input": input, "output": output,
                                 "interpolation": c.interpolation.name()}));
            list.push(json!({"sampler": i, "target": {"node": c.node, "path": c.property.name()}}));
        }
        let mut animation = json!({"channels": list, "samplers": samplers});
        if let Some(name) = name {
            animation["name"] = Value::from(name);
        }
        self.animations.push(animation);
        self.animations.len() as u32 - 1
    }
}
