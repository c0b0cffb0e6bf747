//! A scene of a million triangles and more for the traversal benchmarks and tests: the
//! many-lights stage with a field of finely tessellated spheres on its floor. It is generated
//! in memory (a file of that size does not belong in the repository).

use glam::{Mat4, Vec3};

use super::{many_lights_stage, MaterialDesc, PrimitiveDesc};
use crate::{Scene, SceneError};

/// Slices and stacks of each sphere: 2 x 32 x 15 = 960 triangles.
const SLICES: u32 = 32;
const STACKS: u32 = 16;
pub const SPHERE_TRIANGLES: usize = (2 * SLICES * (STACKS - 1)) as usize;

/// The many-lights stage with a square grid of spheres on its floor, enough of them for at
/// least `min_triangles` triangles in all.
pub fn dense_stage(min_triangles: usize) -> Result<Scene, SceneError> {
    let mut b = many_lights_stage();
    let material = b.material(&MaterialDesc::diffuse("spheres", Vec3::new(0.6, 0.5, 0.4)));
    let spheres = min_triangles.div_ceil(SPHERE_TRIANGLES).max(1);
    let side = (spheres as f64).sqrt().ceil() as usize;
    // The stage floor is 12 x 8 m; the grid covers 11 x 7 m of it.
    let pitch = Vec3::new(11.0 / side as f32, 0.0, 7.0 / side as f32);
    let radius = 0.45 * pitch.x.min(pitch.z);
    let (unit_positions, unit_indices) = crate::generate::spheres::uv_sphere(SLICES, STACKS);
    let mut positions = Vec::with_capacity(spheres * unit_positions.len());
    let mut indices = Vec::with_capacity(spheres * unit_indices.len());
    for k in 0..spheres {
        let (i, j) = (k % side, k / side);
        let centre = Vec3::new(
            -5.5 + (i as f32 + 0.5) * pitch.x,
            radius,
            -3.5 + (j as f32 + 0.5) * pitch.z,
        );
        let base = positions.len() as u32;
        let to_world =
            Mat4::from_scale_rotation_translation(Vec3::splat(radius), Default::default(), centre);
        positions.extend(unit_positions.iter().map(|&p| to_world.transform_point3(p)));
        indices.extend(unit_indices.iter().map(|&i| base + i));
    }
    let mesh = b.mesh_with(
        Some("spheres"),
        &[PrimitiveDesc::triangles(&positions, &indices, material)],
    );
    b.node(Some("spheres"), Some(mesh), Mat4::IDENTITY);
    crate::load_slice(&b.to_glb(), None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn has_at_least_the_triangles_asked_for() {
        let (_, indices) = crate::generate::spheres::uv_sphere(SLICES, STACKS);
        assert_eq!(indices.len() / 3, SPHERE_TRIANGLES);
        let stage = crate::load_slice(&many_lights_stage().to_glb(), None).unwrap();
        let scene = dense_stage(20_000).unwrap();
        let added = scene.triangles.len() - stage.triangles.len();
        assert!(
            (20_000..20_000 + SPHERE_TRIANGLES).contains(&added),
            "{added}"
        );
        assert!(scene.triangles.iter().all(|t| t.area() > 0.0));
    }
}
