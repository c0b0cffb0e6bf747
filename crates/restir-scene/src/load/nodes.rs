//! The node tree: world transforms, the first perspective camera, punctual lights.

use glam::{Mat4, Vec3};
use gltf::json;
use gltf::json::validation::Checked;

use super::{sanitize, Loader};
use crate::error::SceneError;
use crate::scene::{Camera, PunctualKind, PunctualLight};

/// The rigid part of a camera node's world transform: -Z (forward) is kept, +Y is made
/// orthogonal to it, X = Y x Z. Scale and shear are removed; a mirroring transform loses its
/// mirror (the camera stays right-handed). None when the axes are degenerate or non-finite.
pub(crate) fn rigid(world: Mat4) -> Option<Mat4> {
    let z = world.z_axis.truncate().normalize_or_zero();
    let y0 = world.y_axis.truncate();
    let y = (y0 - z * y0.dot(z)).normalize_or_zero();
    let t = world.w_axis.truncate();
    if z == Vec3::ZERO || y == Vec3::ZERO || !t.is_finite() {
        return None;
    }
    let x = y.cross(z);
    Some(Mat4::from_cols(
        x.extend(0.0),
        y.extend(0.0),
        z.extend(0.0),
        t.extend(1.0),
    ))
}

impl Loader<'_> {
    /// Walks the scene depth-first (children in order, the order "first camera" refers to),
    /// emitting triangles and lights; returns the first perspective camera.
    pub(super) fn walk_scene(&mut self) -> Result<Option<Camera>, SceneError> {
        let doc = self.doc;
        if self.usage.no_scene {
            self.warnings
                .push("the file has no scene: rendering every root node".to_string());
        }
        let roots: Vec<gltf::Node> = self
            .usage
            .roots
            .iter()
            .filter_map(|&n| doc.nodes().nth(n))
            .collect();
        let mut visited = vec![false; doc.nodes().len()];
        let mut stack: Vec<(gltf::Node, Mat4)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, Mat4::IDENTITY))
            .collect();
        let mut camera = None;
        let mut skinned = 0usize;
        let mut morphed = 0usize;
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                return Err(SceneError::NodeGraph { node: node.index() });
            }
            let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            if camera.is_none() {
                camera = self.camera(&node, world);
                if camera.is_some() {
                    self.camera_node = Some(node.index());
                }
            }
            if let Some(light) = node.light() {
                self.light(&node, &light, world);
            }
            if let Some(mesh) = node.mesh() {
                skinned += node.skin().is_some() as usize;
                morphed += mesh.primitives().any(|p| p.morph_targets().len() > 0) as usize;
                self.mesh_instance(&mesh, world)?;
            }
            let children: Vec<gltf::Node> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world)));
        }
        if skinned > 0 {
            self.warnings.push(format!(
                "{skinned} skinned mesh instances are rendered unskinned (bind pose)"
            ));
        }
        if morphed > 0 {
            self.warnings.push(format!(
                "{morphed} mesh instances have morph targets, which are ignored"
            ));
        }
        Ok(camera)
    }

    fn camera(&mut self, node: &gltf::Node, world: Mat4) -> Option<Camera> {
        let index = node.camera()?.index();
        let json = self.doc.as_json().cameras.get(index)?;
        let skip = |why: &str| {
            format!(
                "camera {index} on node {}: {why}; it is skipped",
                node.index()
            )
        };
        let yfov = match (&json.type_, &json.perspective) {
            (Checked::Valid(json::camera::Type::Perspective), Some(p)) => p.yfov,
            (Checked::Valid(json::camera::Type::Orthographic), _) => {
                self.warnings.push(skip(
                    "orthographic cameras are not supported (pinhole only)",
                ));
                return None;
            }
            _ => {
                self.warnings
                    .push(skip("its perspective parameters are missing"));
                return None;
            }
        };
        if !(yfov.is_finite() && yfov > 0.0 && yfov < std::f32::consts::PI) {
            self.warnings
                .push(skip(&format!("yfov {yfov} is not in (0, pi)")));
            return None;
        }
        let Some(world_from_camera) = rigid(world) else {
            self.warnings
                .push(skip("its node transform is degenerate or non-finite"));
            return None;
        };
        Some(Camera {
            world_from_camera,
            yfov,
        })
    }

    fn light(&mut self, node: &gltf::Node, light: &gltf::khr_lights_punctual::Light, world: Mat4) {
        let label = format!("light {} on node {}", light.index(), node.index());
        let mut color = light.color();
        let mut intensity = [light.intensity()];
        if sanitize(&mut color) | sanitize(&mut intensity) {
            self.warnings.push(format!(
                "{label}: negative or non-finite color/intensity replaced by 0"
            ));
        }
        let position = world.transform_point3(Vec3::ZERO);
        let mut direction = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        if !position.is_finite() || direction == Vec3::ZERO {
            self.warnings.push(format!(
                "{label}: its node transform is degenerate or non-finite; the light is skipped"
            ));
            return;
        }
        let kind = match light.kind() {
            gltf::khr_lights_punctual::Kind::Point => {
                direction = Vec3::NEG_Z;
                PunctualKind::Point
            }
            gltf::khr_lights_punctual::Kind::Directional => PunctualKind::Directional,
            gltf::khr_lights_punctual::Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                // KHR_lights_punctual: 0 <= inner < outer <= pi/2.
                let outer = outer_cone_angle.clamp(0.0, std::f32::consts::FRAC_PI_2);
                let inner = inner_cone_angle.clamp(0.0, outer);
                if outer != outer_cone_angle || inner != inner_cone_angle || inner >= outer {
                    self.warnings.push(format!(
                        "{label}: cone angles inner {inner_cone_angle}, outer \
                         {outer_cone_angle} are outside 0 <= inner < outer <= pi/2; clamped"
                    ));
                }
                PunctualKind::Spot {
                    cos_inner: inner.cos(),
                    cos_outer: outer.cos(),
                }
            }
        };
        self.punctual_lights.push(PunctualLight {
            kind,
            position,
            direction,
            intensity: Vec3::from(color) * intensity[0],
        });
    }
}
