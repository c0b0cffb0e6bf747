//! Mesh primitives -> world-space triangles.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use gltf::accessor::Dimensions;
use gltf::mesh::Mode;

use super::labels::mesh_label;
use super::tangents::{mikktspace, uv_area};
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
            let uvs1 = optional(gltf::Semantic::TexCoords(1), "TEXCOORD_1", Dimensions::Vec2)?;
            // The default material (no material) has no normal texture.
            let normal_map = primitive
                .material()
                .index()
                .and_then(|m| self.materials.get(m))
                .and_then(|m| m.normal_texture);
            let file_tangents = match normal_map {
                Some(_) => optional(gltf::Semantic::Tangents, "TANGENT", Dimensions::Vec4)?,
                None => None,
            };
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
            // Per-corner local tangents of each triple (before any vertex swap), when the
            // material has a normal texture and a frame can be had.
            let local_tangents: Option<Vec<[Vec4; 3]>> = match normal_map {
                None => None,
                Some(normal_map) => {
                    let set = normal_map.tex_coord;
                    let uv_set = if set == 1 { &uvs1 } else { &uvs };
                    match (file_tangents, uv_set) {
                        (Some(t), _) => Some(
                            triples
                                .iter()
                                .map(|c| {
                                    c.map(|i| {
                                        let i = i as usize * 4;
                                        Vec4::from_slice(&t[i..i + 4])
                                    })
                                })
                                .collect(),
                        ),
                        (None, None) => {
                            self.warnings.push(format!(
                                "{label}, primitive {p}: its material's normal texture uses \
                                 TEXCOORD_{set}, which the primitive lacks, and it has no \
                                 TANGENT: no tangents, the normal texture is not applied"
                            ));
                            None
                        }
                        (None, Some(uv_values)) => {
                            let to_vec3 = |v: &[f32]| -> Vec<Vec3> {
                                v.chunks_exact(3).map(Vec3::from_slice).collect()
                            };
                            let local_positions = to_vec3(&positions);
                            let local_normals = normals.as_deref().map(to_vec3);
                            let local_uvs: Vec<Vec2> =
                                uv_values.chunks_exact(2).map(Vec2::from_slice).collect();
                            let generated = mikktspace(
                                &triples,
                                &local_positions,
                                local_normals.as_deref(),
                                &local_uvs,
                            );
                            match generated {
                                Some(mut generated) => {
                                    // No frame where the UVs are degenerate.
                                    for (c, t) in triples.iter().zip(&mut generated) {
                                        let area = uv_area(c.map(|i| local_uvs[i as usize]));
                                        if area == 0.0 || !area.is_finite() {
                                            *t = [Vec4::ZERO; 3];
                                        }
                                    }
                                    Some(generated)
                                }
                                None => {
                                    self.warnings.push(format!(
                                        "{label}, primitive {p}: MikkTSpace could not make \
                                         tangents (degenerate geometry or UVs): the normal \
                                         texture is not applied"
                                    ));
                                    None
                                }
                            }
                        }
                    }
                }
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
            let uv_of = |set: &Option<Vec<f32>>, i: u32| {
                set.as_ref().map_or(Vec2::ZERO, |uv| {
                    let i = i as usize * 2;
                    Vec2::from_slice(&uv[i..i + 2])
                })
            };
            // Under a mirroring node the bitangent (w * cross(n, t)) must flip to keep
            // following the texture's +v: cross(M n, M t) = det(M) M^-T cross(n, t).
            let sign_flip = if flip { -1.0 } else { 1.0 };
            self.triangles.reserve(triples.len());
            for (k, mut t) in triples.iter().copied().enumerate() {
                let mut corner_tangents = local_tangents.as_ref().map(|l| l[k]);
                if flip {
                    t.swap(1, 2);
                    if let Some(c) = &mut corner_tangents {
                        c.swap(1, 2);
                    }
                }
                let mut triangle = Triangle {
                    positions: t.map(position),
                    uvs: t.map(|i| uv_of(&uvs, i)),
                    uvs1: t.map(|i| uv_of(&uvs1, i)),
                    material,
                    ..Triangle::default()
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
                if let Some(local) = corner_tangents {
                    let mut frames = [Vec4::ZERO; 3];
                    for c in 0..3 {
                        let n = triangle.normals[c];
                        let t = linear * local[c].truncate();
                        let t = (t - n * n.dot(t)).normalize_or_zero();
                        if t != Vec3::ZERO && t.is_finite() {
                            let w = if local[c].w < 0.0 { -1.0 } else { 1.0 };
                            frames[c] = t.extend(w * sign_flip);
                        }
                    }
                    if frames.contains(&Vec4::ZERO) {
                        // A frame for some corners only would switch the map on and off
                        // across the triangle.
                        frames = [Vec4::ZERO; 3];
                        self.no_tangent_frame += 1;
                    }
                    triangle.tangents = frames;
                }
                self.triangles.push(triangle);
            }
        }
        Ok(())
    }
}
