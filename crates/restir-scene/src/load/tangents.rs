//! MikkTSpace tangents for primitives with a normal texture and no TANGENT attribute.

use glam::{Vec2, Vec3, Vec4};

/// One primitive in its local space, as MikkTSpace sees it: triangles as vertex-index
/// triples, per-vertex positions, normals and the normal texture's UVs.
struct Geometry<'a> {
    triangles: &'a [[u32; 3]],
    positions: &'a [Vec3],
    /// Per vertex; `None` makes every corner use its face's geometric normal.
    normals: Option<&'a [Vec3]>,
    uvs: &'a [Vec2],
    /// The result, per face corner.
    tangents: Vec<[Vec4; 3]>,
}

impl Geometry<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.triangles[face][vert] as usize
    }
}

impl mikktspace::Geometry for Geometry<'_> {
    fn num_faces(&self) -> usize {
        self.triangles.len()
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        let from_face = || {
            let [a, b, c] = self.triangles[face].map(|i| self.positions[i as usize]);
            (b - a).cross(c - a).normalize_or_zero()
        };
        let n = match self.normals {
            Some(normals) => {
                let n = normals[self.vertex(face, vert)].normalize_or_zero();
                if n == Vec3::ZERO {
                    from_face()
                } else {
                    n
                }
            }
            None => from_face(),
        };
        n.to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        // glTF's v points down the image, but its bitangent (w * cross(normal, tangent))
        // points up it (+Y of the normal map is "up"): MikkTSpace's bitangent follows +v, so
        // it gets v flipped. The tangent (+u) is unaffected.
        let uv = self.uvs[self.vertex(face, vert)];
        [uv.x, 1.0 - uv.y]
    }

    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        self.tangents[face][vert] = Vec4::from_array(tangent);
    }
}

/// MikkTSpace tangents (local space, unit xyz, w = +-1 in glTF's convention) of each corner
/// of `triangles`; `None` when MikkTSpace fails (no usable faces).
pub(super) fn mikktspace(
    triangles: &[[u32; 3]],
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    uvs: &[Vec2],
) -> Option<Vec<[Vec4; 3]>> {
    let mut geometry = Geometry {
        triangles,
        positions,
        normals,
        uvs,
        tangents: vec![[Vec4::ZERO; 3]; triangles.len()],
    };
    mikktspace::generate_tangents(&mut geometry).then_some(geometry.tangents)
}

/// Twice the signed area of a triangle in UV space; 0 (within rounding) means its UVs are
/// degenerate and no tangent frame follows from them.
pub(super) fn uv_area(uvs: [Vec2; 3]) -> f32 {
    (uvs[1] - uvs[0]).perp_dot(uvs[2] - uvs[0])
}
