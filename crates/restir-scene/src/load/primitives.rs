//! Mesh primitives -> world-space triangles.

use glam::{Mat3, Mat4, Vec2, Vec3};
use gltf::accessor::Dimensions;
use gltf::mesh::Mode;

use super::container::mesh_label;
use super::Loader;
use crate::error::SceneError;
use crate::scene::Triangle;

/// The triangles (as vertex-index triples) of a primitive's index list in `mode`, following
/// the glTF 2.0 spec's "Topology types". None for modes that have no triangles.
fn assemble(mode: Mode, indices: &[u32]) -> Option<Vec<[u32; 3]>> {
    let n = indices.len();
    let v = |i: usize| indices[i];
    match mode {
        Mode::Triangles => Some(
            indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        ),
        // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
        Mode::TriangleStrip => Some(
            (0..n.saturating_sub(2))
                .map(|i| [v(i), v(i + 1 + i % 2), v(i + 2 - i % 2)])
                .collect(),
        ),
        // p_i = {v_{i+1}, v_{i+2}, v_0}
        Mode::TriangleFan => Some(
            (0..n.saturating_sub(2))
                .map(|i| [v(i + 1), v(i + 2), v(0)])
                .collect(),
        ),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => None,
    }
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

impl Loader<'_> {
    pub(super) fn mesh_instance(
        &mut self,
        mesh: &gltf::Mesh,
        world: Mat4,
    ) -> Result<(), SceneError> {
        self.mesh_instances += 1;
        let label = mesh_label(mesh.index(), mesh.name());
        let det = world.determinant();
        // Mirrored node: swap two vertices so that the front face stays counter-clockwise.
        let flip = det < 0.0;
        let linear = Mat3::from_mat4(world);
        let normal_matrix = if det.is_finite() && det != 0.0 {
            linear.inverse().transpose()
        } else {
            Mat3::ZERO // every triangle is degenerate then; normals fall back anyway
        };
        for primitive in mesh.primitives() {
            let p = primitive.index();
            let err = |attribute: &str, reason: String| SceneError::Accessor {
                mesh: label.clone(),
                primitive: p,
                attribute: attribute.to_string(),
                reason,
            };
            let mode = primitive.mode();
            if matches!(
                mode,
                Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
            ) {
                self.skipped_primitives += 1;
                self.warnings.push(format!(
                    "{label}, primitive {p}: mode {} has no triangles; skipped",
                    mode_name(mode)
                ));
                continue;
            }
            let positions_accessor = primitive
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| err("POSITION", "the attribute is missing".into()))?;
            let positions = self
                .read_floats(&positions_accessor, Dimensions::Vec3)
                .map_err(|r| err("POSITION", r))?;
            let vertex_count = positions.len() / 3;
            let optional = |semantic: gltf::Semantic, name: &str, dims| {
                primitive
                    .get(&semantic)
                    .map(|accessor| {
                        let values = self
                            .read_floats(&accessor, dims)
                            .map_err(|r| err(name, r))?;
                        let n = dims.multiplicity();
                        if values.len() / n != vertex_count {
                            return Err(err(
                                name,
                                format!(
                                    "accessor {} has {} elements but POSITION has {vertex_count}",
                                    accessor.index(),
                                    values.len() / n
                                ),
                            ));
                        }
                        Ok(values)
                    })
                    .transpose()
            };
            let normals = optional(gltf::Semantic::Normals, "NORMAL", Dimensions::Vec3)?;
            let uvs = optional(gltf::Semantic::TexCoords(0), "TEXCOORD_0", Dimensions::Vec2)?;
            let indices = match primitive.indices() {
                Some(accessor) => {
                    let indices = self
                        .read_indices(&accessor)
                        .map_err(|r| err("indices", r))?;
                    if let Some((position, &value)) = indices
                        .iter()
                        .enumerate()
                        .find(|(_, &i)| i as usize >= vertex_count)
                    {
                        return Err(SceneError::IndexOutOfRange {
                            mesh: label.clone(),
                            primitive: p,
                            position,
                            value,
                            vertex_count,
                        });
                    }
                    indices
                }
                None => (0..vertex_count as u32).collect(),
            };
            if mode == Mode::Triangles && indices.len() % 3 != 0 {
                self.warnings.push(format!(
                    "{label}, primitive {p}: {} indices is not a multiple of 3; the last {} are \
                     ignored",
                    indices.len(),
                    indices.len() % 3
                ));
            }
            let material = match primitive.material().index() {
                Some(m) => m as u32,
                None => self.default_material(),
            };
            let Some(triples) = assemble(mode, &indices) else {
                continue;
            };
            let position = |i: u32| {
                let i = i as usize * 3;
                world.transform_point3(Vec3::from_slice(&positions[i..i + 3]))
            };
            let normal = |i: u32| {
                normals.as_ref().map(|n| {
                    let i = i as usize * 3;
                    (normal_matrix * Vec3::from_slice(&n[i..i + 3])).normalize_or_zero()
                })
            };
            let uv = |i: u32| {
                uvs.as_ref().map_or(Vec2::ZERO, |uv| {
                    let i = i as usize * 2;
                    Vec2::from_slice(&uv[i..i + 2])
                })
            };
            self.triangles.reserve(triples.len());
            for mut t in triples {
                if flip {
                    t.swap(1, 2);
                }
                let mut triangle = Triangle {
                    positions: t.map(position),
                    normals: [Vec3::ZERO; 3],
                    uvs: t.map(uv),
                    material,
                };
                let geometric = triangle.geometric_normal();
                if geometric == Vec3::ZERO {
                    self.degenerate += 1;
                    continue;
                }
                triangle.normals = t.map(|i| match normal(i) {
                    Some(n) if n != Vec3::ZERO => n,
                    _ => geometric,
                });
                self.triangles.push(triangle);
            }
        }
        Ok(())
    }
}
