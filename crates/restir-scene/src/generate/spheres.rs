//! The metallic-roughness sphere grid: smooth spheres of increasing roughness, dielectric
//! above and metal below, for looking at the specular lobes.

use glam::{Mat4, Quat, Vec3};

use super::{facing_rect, look_at, radiance, GltfBuilder, MaterialDesc, PrimitiveDesc};

/// The roughness factor of each column of [`sphere_grid`], left to right.
pub const SPHERE_GRID_ROUGHNESS: [f32; 6] = [0.0, 0.1, 0.25, 0.5, 0.75, 1.0];
/// Slices and stacks of each sphere of [`sphere_grid`]: 2 x 40 x 19 = 1,520 triangles.
const SLICES: u32 = 40;
const STACKS: u32 = 20;
/// Triangles of one sphere of [`sphere_grid`].
pub const SPHERE_GRID_SPHERE_TRIANGLES: usize = (2 * SLICES * (STACKS - 1)) as usize;
/// Base colour of the top row (metallic 0, specularFactor 1): a red dielectric.
pub const SPHERE_GRID_DIELECTRIC: Vec3 = Vec3::new(0.7, 0.08, 0.06);
/// Base colour of the bottom row (metallic 1): gold's F0 in linear Rec.709 (approximately).
pub const SPHERE_GRID_GOLD: Vec3 = Vec3::new(1.0, 0.766, 0.336);

/// A unit UV sphere (centre 0, radius 1) with smooth normals (equal to the positions), the
/// degenerate pole triangles left out; counter-clockwise seen from outside.
pub(super) fn uv_sphere(slices: u32, stacks: u32) -> (Vec<Vec3>, Vec<u32>) {
    let mut positions = Vec::new();
    for s in 0..=stacks {
        let theta = std::f32::consts::PI * s as f32 / stacks as f32;
        for l in 0..=slices {
            let phi = 2.0 * std::f32::consts::PI * l as f32 / slices as f32;
            positions.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    let row = slices + 1;
    let mut indices = Vec::new();
    for s in 0..stacks {
        for l in 0..slices {
            let (a, b) = (s * row + l, (s + 1) * row + l);
            if s != 0 {
                indices.extend([a, a + 1, b]);
            }
            if s != stacks - 1 {
                indices.extend([a + 1, b + 1, b]);
            }
        }
    }
    (positions, indices)
}

/// Twelve spheres of radius 0.4 m in a 6 x 2 grid (1 m apart, columns at x = -2.5 .. 2.5,
/// rows at y = 1.5 and 0.5, z = 0): roughness [`SPHERE_GRID_ROUGHNESS`] left to right; the
/// top row a red dielectric (metallic 0, no KHR_materials_specular, so specularFactor 1),
/// the bottom row gold (metallic 1). Smooth normals (NORMAL attribute),
/// [`SPHERE_GRID_SPHERE_TRIANGLES`] triangles each. Unlike the other bundled scenes these
/// materials are not pure Lambert; the floor (y = 0, 12 x 8 m) and the back wall (z = -2)
/// are. Lit by two one-sided emissive quads out of the camera's view (a warm 1.6 x 0.8 m one
/// above and in front of the grid, tilted towards it; a cool 0.6 x 1.2 m one on the left)
/// and a point light above the right. Camera at (0, 1.2, 7) looking at (0, 1, 0), yfov
/// 55 degrees (the grid fits a square image).
pub fn sphere_grid() -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let v = Vec3::new;
    let floor_m = b.material(&MaterialDesc::diffuse("floor", v(0.5, 0.5, 0.5)));
    let wall_m = b.material(&MaterialDesc::diffuse("wall", v(0.6, 0.6, 0.62)));
    let (hx, front, back) = (6.0, 6.0, -2.0);
    b.quad(
        "floor",
        [
            v(-hx, 0.0, front),
            v(hx, 0.0, front),
            v(hx, 0.0, back),
            v(-hx, 0.0, back),
        ],
        floor_m,
    );
    b.quad(
        "back_wall",
        [
            v(-hx, 0.0, back),
            v(hx, 0.0, back),
            v(hx, 5.0, back),
            v(-hx, 5.0, back),
        ],
        wall_m,
    );
    let mut materials = Vec::new();
    for (row, (base, metallic)) in [(SPHERE_GRID_DIELECTRIC, 0.0), (SPHERE_GRID_GOLD, 1.0)]
        .into_iter()
        .enumerate()
    {
        for (col, &roughness) in SPHERE_GRID_ROUGHNESS.iter().enumerate() {
            let kind = if row == 0 { "dielectric" } else { "metal" };
            let name = format!("{kind}_roughness_{roughness}");
            let m = b.material(&MaterialDesc::metal_rough(&name, base, metallic, roughness));
            materials.push((row, col, name, m));
        }
    }
    let (positions, indices) = uv_sphere(SLICES, STACKS);
    let sphere = PrimitiveDesc {
        normals: Some(&positions),
        ..PrimitiveDesc::triangles(&positions, &indices, 0)
    };
    let ids: Vec<u32> = materials.iter().map(|m| m.3).collect();
    let meshes = b.mesh_variants("sphere", &sphere, &ids);
    for ((row, col, name, _), mesh) in materials.iter().zip(meshes) {
        let centre = v(-2.5 + *col as f32, 1.5 - *row as f32, 0.0);
        let transform =
            Mat4::from_scale_rotation_translation(Vec3::splat(0.4), Quat::IDENTITY, centre);
        b.node(Some(name), Some(mesh), transform);
    }
    // Emitters: a warm one above and in front of the grid facing it, a cool one on the left.
    let warm_n = v(0.0, -1.0, -0.6).normalize();
    let warm = b.material(&MaterialDesc::emitter(
        "warm_light",
        radiance(v(1.0, 0.85, 0.7), 12.0),
        v(0.8, 0.8, 0.8),
    ));
    let along = Vec3::X.cross(warm_n).normalize();
    let corners = facing_rect(v(0.0, 3.6, 2.5), warm_n, along, glam::Vec2::new(0.8, 0.4));
    b.quad("warm_light", corners, warm);
    let cool_n = v(1.0, -0.4, -0.5).normalize();
    let cool = b.material(&MaterialDesc::emitter(
        "cool_light",
        radiance(v(0.7, 0.85, 1.0), 8.0),
        v(0.8, 0.8, 0.8),
    ));
    let along = cool_n.cross(Vec3::Y).cross(cool_n).normalize();
    let corners = facing_rect(v(-4.5, 2.4, 2.0), cool_n, along, glam::Vec2::new(0.3, 0.6));
    b.quad("cool_light", corners, cool);
    b.point_light(
        v(1.0, 0.95, 0.9),
        8.0,
        Mat4::from_translation(v(2.5, 3.2, 2.5)),
    );
    b.camera(
        55f32.to_radians(),
        look_at(v(0.0, 1.2, 7.0), v(0.0, 1.0, 0.0), Vec3::Y),
    );
    b
}
