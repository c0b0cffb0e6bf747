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

/// `values` moved and uniformly scaled into [-1, 1] (their bounding box centred, its largest
/// side 2), computed in f64 so that huge finite values cannot overflow. MikkTSpace's tangent
/// directions do not change under a uniform scale and a translation of the positions or of
/// the UVs, and its arithmetic (products of coordinates) stays finite this way.
fn normalised<const N: usize>(values: impl Iterator<Item = [f32; N]> + Clone) -> Vec<[f32; N]> {
    let mut lo = [f64::INFINITY; N];
    let mut hi = [f64::NEG_INFINITY; N];
    for v in values.clone() {
        for k in 0..N {
            lo[k] = lo[k].min(v[k] as f64);
            hi[k] = hi[k].max(v[k] as f64);
        }
    }
    let extent = (0..N).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
    let scale = if extent > 0.0 && extent.is_finite() {
        2.0 / extent
    } else {
        1.0
    };
    values
        .map(|v| std::array::from_fn(|k| ((v[k] as f64 - 0.5 * (lo[k] + hi[k])) * scale) as f32))
        .collect()
}

/// MikkTSpace tangents (local space, unit xyz, w = +-1 in glTF's convention) of each corner
/// of `triangles`; `None` when MikkTSpace fails (no usable faces). Faces with a non-finite
/// position, normal or UV get zero tangents and are not given to MikkTSpace (NaNs would
/// break its sorting); positions and UVs are normalised first (see [`normalised`]).
pub(super) fn mikktspace(
    triangles: &[[u32; 3]],
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    uvs: &[Vec2],
) -> Option<Vec<[Vec4; 3]>> {
    let finite = |i: u32| {
        let i = i as usize;
        positions[i].is_finite() && uvs[i].is_finite() && normals.is_none_or(|n| n[i].is_finite())
    };
    // Degenerate faces (zero area in space or in UV: dropped by the loader or left without
    // a frame anyway) are left out too: MikkTSpace 0.3 can index out of bounds on them.
    let usable = |f: usize| {
        let c = triangles[f];
        let [a, b, d] = c.map(|i| positions[i as usize].as_dvec3());
        let [ua, ub, ud] = c.map(|i| uvs[i as usize].as_dvec2());
        c.iter().all(|&i| finite(i))
            && (b - a).cross(d - a) != glam::DVec3::ZERO
            && (ub - ua).perp_dot(ud - ua) != 0.0
    };
    let faces: Vec<usize> = (0..triangles.len()).filter(|&f| usable(f)).collect();
    if faces.is_empty() {
        return None;
    }
    // Each kept face gets its own three vertices (MikkTSpace welds equal ones itself).
    let corners = || faces.iter().flat_map(|&f| triangles[f]);
    let local_positions: Vec<Vec3> =
        normalised(corners().map(|i| positions[i as usize].to_array()))
            .into_iter()
            .map(Vec3::from_array)
            .collect();
    let local_uvs: Vec<Vec2> = normalised(corners().map(|i| uvs[i as usize].to_array()))
        .into_iter()
        .map(Vec2::from_array)
        .collect();
    let local_normals: Option<Vec<Vec3>> =
        normals.map(|n| corners().map(|i| n[i as usize]).collect());
    let local_triangles: Vec<[u32; 3]> = (0..faces.len() as u32)
        .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
        .collect();
    let mut geometry = Geometry {
        triangles: &local_triangles,
        positions: &local_positions,
        normals: local_normals.as_deref(),
        uvs: &local_uvs,
        tangents: vec![[Vec4::ZERO; 3]; faces.len()],
    };
    // A last guard: a panic inside the (machine-translated) library on some input it does
    // not expect becomes "no tangents" (the caller warns), never a failed load.
    let generated = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        mikktspace::generate_tangents(&mut geometry)
    }));
    if !matches!(generated, Ok(true)) {
        return None;
    }
    let mut tangents = vec![[Vec4::ZERO; 3]; triangles.len()];
    for (&f, t) in faces.iter().zip(geometry.tangents) {
        tangents[f] = t.map(|t| if t.is_finite() { t } else { Vec4::ZERO });
    }
    Some(tangents)
}

/// Twice the signed area of a triangle in UV space; 0 (within rounding) means its UVs are
/// degenerate and no tangent frame follows from them.
pub(super) fn uv_area(uvs: [Vec2; 3]) -> f32 {
    (uvs[1] - uvs[0]).perp_dot(uvs[2] - uvs[0])
}
