//! The WGSL BVH traversal agrees with obvhs' CPU traversal hit for hit: 100k random rays
//! against 100k random triangles, closest hit (same triangle, t within 1e-4 relative) and
//! any hit (same answer), 0 mismatches allowed.

mod common;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use restir_gpu::testing::KernelRunner;
use restir_math::Pcg32;
use restir_scene::lights::LightTable;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct TestRay {
    origin: [f32; 4], // w = tmax
    direction: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct TestHit {
    triangle: u32,
    t: f32,
    occluded: u32,
    _pad: u32,
}

const NO_HIT: u32 = u32::MAX;

fn random_vec(rng: &mut Pcg32) -> Vec3 {
    Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32())
}

fn random_direction(rng: &mut Pcg32) -> Vec3 {
    loop {
        let v = random_vec(rng) * 2.0 - 1.0;
        let l = v.length_squared();
        if l > 1e-4 && l <= 1.0 {
            return v / l.sqrt();
        }
    }
}

#[test]
fn gpu_traversal_matches_obvhs() {
    const TRIANGLES: usize = 100_000;
    const RAYS: usize = 100_000;
    let mut rng = Pcg32::new(42);
    let tris: Vec<[Vec3; 3]> = (0..TRIANGLES)
        .map(|_| {
            let c = random_vec(&mut rng) * 10.0;
            let size = 0.05 + 0.2 * rng.next_f32();
            [
                c,
                c + random_direction(&mut rng) * size,
                c + random_direction(&mut rng) * size,
            ]
        })
        .collect();
    let scene = common::scene_from_triangles(&tris);
    let runner = KernelRunner::new(common::gpu(), &scene, &LightTable::build(&scene)).unwrap();
    assert_eq!(runner.scene.triangle_count as usize, TRIANGLES);

    let rays: Vec<TestRay> = (0..RAYS)
        .map(|i| {
            let origin = random_vec(&mut rng) * 14.0 - 2.0;
            let direction = random_direction(&mut rng);
            // A quarter of the rays unbounded, the rest with a random extent.
            let tmax = if i % 4 == 0 {
                f32::MAX
            } else {
                0.5 + 8.0 * rng.next_f32()
            };
            TestRay {
                origin: [origin.x, origin.y, origin.z, tmax],
                direction: [direction.x, direction.y, direction.z, 0.0],
            }
        })
        .collect();
    let hits: Vec<TestHit> = runner
        .run("traverse", "main", &rays, RAYS, (RAYS as u32).div_ceil(64))
        .unwrap();

    let bvh = &runner.scene.bvh;
    let gpu_tris = &runner.scene.gpu_triangles;
    let (mut closest_mismatch, mut anyhit_mismatch, mut hit_count) = (0, 0, 0);
    for (i, (ray, gpu)) in rays.iter().zip(&hits).enumerate() {
        let o = Vec3::from_slice(&ray.origin[..3]);
        let d = Vec3::from_slice(&ray.direction[..3]);
        let tmax = ray.origin[3];
        let cpu = bvh.closest_hit(gpu_tris, o, d, tmax);
        let ok = match cpu {
            Some((tri, t)) => {
                hit_count += 1;
                gpu.triangle == tri && ((gpu.t - t).abs() <= 1e-4 * t.abs().max(1e-3))
            }
            None => gpu.triangle == NO_HIT,
        };
        if !ok {
            closest_mismatch += 1;
            if closest_mismatch <= 5 {
                eprintln!("ray {i}: cpu {cpu:?}, gpu {gpu:?}");
            }
        }
        let cpu_occluded = bvh.any_hit(gpu_tris, o, d, tmax);
        if cpu_occluded != (gpu.occluded != 0) {
            anyhit_mismatch += 1;
        }
    }
    // The test only means something if a good share of rays hit and some miss.
    assert!(
        hit_count > RAYS / 5 && hit_count < RAYS * 99 / 100,
        "{hit_count} hits"
    );
    assert_eq!(closest_mismatch, 0, "closest-hit mismatches");
    assert_eq!(anyhit_mismatch, 0, "any-hit mismatches");
}

#[test]
fn a_scene_without_triangles_is_an_error() {
    let scene = common::scene_from_triangles(&[]);
    let err = KernelRunner::new(common::gpu(), &scene, &LightTable::build(&scene))
        .err()
        .expect("an empty scene must be refused");
    assert!(matches!(err, restir_gpu::GpuError::EmptyScene), "{err}");
}
