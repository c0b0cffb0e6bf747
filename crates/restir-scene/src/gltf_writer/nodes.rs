//! Nodes: mesh instances, KHR_lights_punctual lights, cameras.

use glam::{Mat4, Vec3};
use serde_json::{json, Value};

use super::{num, nums, GltfBuilder, NodeRecord};

impl GltfBuilder {
    fn push_node(&mut self, node: NodeRecord) -> u32 {
        self.nodes.push(node);
        self.has_parent.push(false);
        self.nodes.len() as u32 - 1
    }

    /// A node instancing `mesh` (or an empty node) with a local transform.
    pub fn node(&mut self, name: Option<&str>, mesh: Option<u32>, transform: Mat4) -> u32 {
        self.push_node(NodeRecord {
            name: name.map(str::to_owned),
            mesh,
            matrix: transform,
            ..Default::default()
        })
    }

    /// Makes `child` a child of `parent` (it stops being a scene root).
    ///
    /// # Panics
    /// If either node does not exist or `child` already has a parent (a bug in the caller,
    /// not bad input).
    pub fn add_child(&mut self, parent: u32, child: u32) {
        assert!(
            !self.has_parent[child as usize],
            "node {child} already has a parent"
        );
        self.has_parent[child as usize] = true;
        self.nodes[parent as usize].children.push(child);
    }

    fn light(&mut self, light: Value, transform: Mat4) -> u32 {
        self.lights.push(light);
        let light = self.lights.len() as u32 - 1;
        self.push_node(NodeRecord {
            light: Some(light),
            matrix: transform,
            ..Default::default()
        })
    }

    /// A KHR_lights_punctual point light at the transform's origin. Returns the node.
    pub fn point_light(&mut self, color: Vec3, intensity: f32, transform: Mat4) -> u32 {
        let json = json!({"type": "point", "color": nums(&color.to_array()),
                          "intensity": num(intensity)});
        self.light(json, transform)
    }

    /// A spot light shining along the transform's -Z. Returns the node.
    pub fn spot_light(
        &mut self,
        color: Vec3,
        intensity: f32,
        inner_cone_angle: f32,
        outer_cone_angle: f32,
        transform: Mat4,
    ) -> u32 {
        let json = json!({"type": "spot", "color": nums(&color.to_array()),
                          "intensity": num(intensity),
                          "spot": {"innerConeAngle": num(inner_cone_angle),
                                   "outerConeAngle": num(outer_cone_angle)}});
        self.light(json, transform)
    }

    /// A directional light shining along the transform's -Z. Returns the node.
    pub fn directional_light(&mut self, color: Vec3, intensity: f32, transform: Mat4) -> u32 {
        let json = json!({"type": "directional", "color": nums(&color.to_array()),
                          "intensity": num(intensity)});
        self.light(json, transform)
    }

    /// A perspective camera (vertical field of view `yfov` radians) looking along the
    /// transform's -Z. Returns the node.
    pub fn camera(&mut self, yfov: f32, transform: Mat4) -> u32 {
        self.cameras.push(json!({"type": "perspective",
                                 "perspective": {"yfov": num(yfov), "znear": 0.01}}));
        let camera = self.cameras.len() as u32 - 1;
        self.push_node(NodeRecord {
            camera: Some(camera),
            matrix: transform,
            ..Default::default()
        })
    }
}
