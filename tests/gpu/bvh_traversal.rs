//! The WGSL BVH traversals agree with obvhs' CPU traversal of the same tree hit for hit, for
//! every layout (BVH2, CWBVH): closest hit (same triangle, t within 1e-4 relative) and any hit
//! (same answer), 0 mismatches allowed. The hardware ray queries (`hw`, against the CPU
//! traversal of the BVH2 whose leaf order the BLAS is fed in) are held to the same, with two
//! exceptions that the hardware's own intersection test makes legitimate: a hit on another
//! triangle at the same t whose surface holds the hit point (a shared edge, an overlapping
//! twin: at most 0.1% of hits, 10 of 65k on the million-triangle stage, 5% in the
//! degenerate case), and, in the degenerate
//! case only, rays that start exactly on a triangle (t = 0 hits, which lavapipe does not
//! report and the renderer never asks for). On an adapter without ray queries the hw cases
//! fail, naming the missing feature. On 100k random triangles, on the generated stage of a
//! million triangles, and on degenerate input (coplanar, overlapping and zero-area triangles,
//! rays parallel to faces, rays starting on a surface). A traversal deeper than the GPU stack
//! is an error, never a silent miss.
//!
//! Where the two trees legitimately differ, each GPU traversal still matches its own CPU twin:
//! a ray that starts exactly on a triangle hits it at t = 0 through the BVH2 (as obvhs' BVH2
//! does), while the CWBVH node test ignores boxes that end within 1e-4 of the origin (as
//! obvhs' CWBVH does). The renderer offsets every secondary ray's origin off the surface, so it
//! relies on neither.

use crate::common;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use restir_bvh::BvhLayout;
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

fn test_ray(origin: Vec3, direction: Vec3, tmax: f32) -> TestRay {
    TestRay {
        origin: [origin.x, origin.y, origin.z, tmax],
        direction: [direction.x, direction.y, direction.z, 0.0],
    }
}

/// Mismatch counts of one layout.
#[derive(Debug, Default)]
struct Agreement {
    closest_mismatches: usize,
    anyhit_mismatches: usize,
    hits: usize,
    /// hw only: closest hits on another triangle at the same t (within 1e-4 relative) whose
    /// surface holds the hit point, where the CPU's Möller-Trumbore test picked a neighbour
    /// across a shared edge or an overlapping twin.
    ties: usize,
    /// hw only: rays that start exactly on a triangle, which obvhs' BVH2 hits at t = 0 and the
    /// hardware (lavapipe) does not; skipped.
    surface_starts: usize,
}

/// Traces `rays` on the GPU through a BVH of `layout` over `tris` and compares every answer
/// with obvhs' CPU traversal of the same tree.
fn agreement(tris: &[[Vec3; 3]], rays: &[TestRay], layout: BvhLayout) -> Agreement {
    let scene = common::scene_from_triangles(tris);
    let runner =
        KernelRunner::with_bvh(common::gpu(), &scene, &LightTable::build(&scene), layout).unwrap();
    assert_eq!(runner.scene().triangle_count as usize, tris.len());
    assert_eq!(runner.scene().bvh.layout, layout);
    let hits: Vec<TestHit> = runner
        .run(
            "traverse",
            "main",
            rays,
            rays.len(),
            (rays.len() as u32).div_ceil(64),
        )
        .unwrap();
    let bvh = &runner.scene().bvh;
    let gpu_tris = &runner.scene().gpu_triangles;
    let mut a = Agreement::default();
    for (i, (ray, gpu)) in rays.iter().zip(&hits).enumerate() {
        let o = Vec3::from_slice(&ray.origin[..3]);
        let d = Vec3::from_slice(&ray.direction[..3]);
        let tmax = ray.origin[3];
        let cpu = bvh.closest_hit(gpu_tris, o, d, tmax);
        let hw = layout == BvhLayout::Hw;
        if hw && matches!(cpu, Some((_, t)) if t == 0.0) {
            a.surface_starts += 1;
            continue;
        }
        let t_close = |t: f32| (gpu.t - t).abs() <= 1e-4 * t.abs().max(1e-3);
        let ok = match cpu {
            Some((tri, t)) => {
                a.hits += 1;
                if hw
                    && gpu.triangle != tri
                    && gpu.triangle < gpu_tris.len() as u32
                    && t_close(t)
                    && restir_bvh::touches(
                        &gpu_tris[gpu.triangle as usize],
                        o + d * gpu.t,
                        1e-5 * (1.0 + (o + d * gpu.t).abs().max_element()),
                    )
                {
                    a.ties += 1;
                    true
                } else {
                    gpu.triangle == tri && t_close(t)
                }
            }
            None => gpu.triangle == NO_HIT,
        };
        if !ok {
            a.closest_mismatches += 1;
            if a.closest_mismatches <= 5 {
                eprintln!("{layout} ray {i}: cpu {cpu:?}, gpu {gpu:?}");
            }
        }
        if bvh.any_hit(gpu_tris, o, d, tmax) != (gpu.occluded != 0) {
            a.anyhit_mismatches += 1;
        }
    }
    a
}

fn assert_agrees(tris: &[[Vec3; 3]], rays: &[TestRay], min_hits: usize) {
    assert_agrees_with(tris, rays, min_hits, false);
}

/// `degenerate`: rays starting on a surface (the hw traversal skips them), on shared edges and
/// on exact duplicates are planted.
fn assert_agrees_with(tris: &[[Vec3; 3]], rays: &[TestRay], min_hits: usize, degenerate: bool) {
    for layout in BvhLayout::ALL {
        let a = agreement(tris, rays, layout);
        eprintln!("{layout}: {a:?} of {} rays", rays.len());
        // The test only means something if a good share of rays hit and some miss.
        assert!(
            a.hits >= min_hits && a.hits < rays.len(),
            "{layout}: {} hits",
            a.hits
        );
        assert_eq!(a.closest_mismatches, 0, "{layout}: closest-hit mismatches");
        assert_eq!(a.anyhit_mismatches, 0, "{layout}: any-hit mismatches");
        // Ties: 10 of 65k hits on the million-triangle stage, 140 of 11k in the degenerate
        // case.
        let tie_bound = if degenerate { 0.05 } else { 0.001 };
        assert!(
            a.ties as f64 <= tie_bound * a.hits as f64,
            "{layout}: {} ties of {} hits",
            a.ties,
            a.hits
        );
        assert!(
            degenerate || a.surface_starts == 0,
            "{layout}: {} rays start on a surface",
            a.surface_starts
        );
    }
}

/// Random rays through a box: a quarter unbounded, the rest of a random extent.
fn random_rays(rng: &mut Pcg32, n: usize, lo: Vec3, hi: Vec3) -> Vec<TestRay> {
    (0..n)
        .map(|i| {
            let origin = lo + random_vec(rng) * (hi - lo);
            let tmax = if i % 4 == 0 {
                f32::MAX
            } else {
                (0.05 + 0.6 * rng.next_f32()) * (hi - lo).length()
            };
            test_ray(origin, random_direction(rng), tmax)
        })
        .collect()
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
    let rays = random_rays(&mut rng, RAYS, Vec3::splat(-2.0), Vec3::splat(12.0));
    assert_agrees(&tris, &rays, RAYS / 5);
}

#[test]
fn a_million_triangles() {
    let scene = restir_scene::generate::dense_stage(1_000_000).unwrap();
    assert!(scene.triangles.len() >= 1_000_000);
    let tris: Vec<[Vec3; 3]> = scene.triangles.iter().map(|t| t.positions).collect();
    let b = scene.bounds();
    let mut rng = Pcg32::new(7);
    // Half from inside the scene's bounds, half from the camera through the sphere field.
    let mut rays = random_rays(&mut rng, 50_000, b.min, b.max);
    let eye = scene.camera.position();
    rays.extend((0..50_000).map(|_| {
        let target = Vec3::new(-5.5, 0.0, -3.5) + random_vec(&mut rng) * Vec3::new(11.0, 0.5, 7.0);
        test_ray(eye, (target - eye).normalize(), f32::MAX)
    }));
    assert_agrees(&tris, &rays, 50_000);
}

#[test]
fn degenerate_input() {
    let v = Vec3::new;
    let mut tris = Vec::new();
    // A floor of coplanar unit quads (two triangles each, sharing edges and corners), and a
    // second layer over part of it in the same plane (overlapping triangles).
    for i in 0..8 {
        for j in 0..8 {
            let p = v(i as f32, 0.0, j as f32);
            tris.push([p, p + v(1.0, 0.0, 0.0), p + v(1.0, 0.0, 1.0)]);
            tris.push([p, p + v(1.0, 0.0, 1.0), p + v(0.0, 0.0, 1.0)]);
        }
    }
    for i in 0..4 {
        let p = v(i as f32 + 0.5, 0.0, 2.5);
        tris.push([p, p + v(2.0, 0.0, 0.0), p + v(0.0, 0.0, 2.0)]);
        // An exact duplicate as well.
        tris.push([p, p + v(2.0, 0.0, 0.0), p + v(0.0, 0.0, 2.0)]);
    }
    // Zero-area triangles: a point and a segment, among wall triangles at x = 8.
    for k in 0..16 {
        let p = v(8.0, 0.25 * k as f32, 4.0);
        tris.push([p, p, p]);
        tris.push([p, p + v(0.0, 0.2, 0.0), p + v(0.0, 0.4, 0.0)]);
        tris.push([p, p + v(0.0, 0.0, 1.0), p + v(0.0, 0.25, 0.0)]);
    }
    let mut rng = Pcg32::new(3);
    let mut rays = Vec::new();
    for _ in 0..4_000 {
        let on_floor = v(8.0 * rng.next_f32(), 0.0, 8.0 * rng.next_f32());
        // From above, straight down and oblique: hits on shared edges and overlaps.
        let above = on_floor + v(0.0, 1.0 + rng.next_f32(), 0.0);
        rays.push(test_ray(above, v(0.0, -1.0, 0.0), f32::MAX));
        rays.push(test_ray(
            above,
            (on_floor + v(rng.next_f32() - 0.5, 0.0, rng.next_f32() - 0.5) - above).normalize(),
            f32::MAX,
        ));
        // Parallel to the floor, in its plane and just above it, along axes (direction
        // components exactly zero) and diagonally.
        for origin in [on_floor - v(1.0, 0.0, 0.0), on_floor + v(-1.0, 1e-3, 0.0)] {
            rays.push(test_ray(origin, v(1.0, 0.0, 0.0), f32::MAX));
            rays.push(test_ray(origin, v(1.0, 0.0, 1.0).normalize(), f32::MAX));
        }
        // Starting on the floor, leaving it and grazing along it; starting on a wall.
        rays.push(test_ray(on_floor, random_direction(&mut rng), f32::MAX));
        rays.push(test_ray(
            v(8.0, 4.0 * rng.next_f32(), 4.0 + rng.next_f32()),
            random_direction(&mut rng),
            5.0,
        ));
        // Towards the zero-area triangles' wall.
        rays.push(test_ray(
            v(4.0, 4.0 * rng.next_f32(), 4.0 + rng.next_f32()),
            v(1.0, 0.0, 0.0),
            f32::MAX,
        ));
    }
    assert_agrees_with(&tris, &rays, rays.len() / 4, true);
}

#[test]
fn a_scene_without_triangles_is_an_error() {
    let scene = common::scene_from_triangles(&[]);
    for layout in BvhLayout::ALL {
        let err = KernelRunner::with_bvh(common::gpu(), &scene, &LightTable::build(&scene), layout)
            .err()
            .expect("an empty scene must be refused");
        assert!(matches!(err, restir_gpu::GpuError::EmptyScene), "{err}");
    }
}

/// Clusters of 6 small triangles around points of the diagonal at geometrically growing
/// distances and sizes (factor `growth`, scales from 2^-`range` to 2^`range`): obvhs builds a
/// tree with about a level per cluster. A ray along the diagonal passes through every
/// cluster's box but between its triangles, so that the traversal defers a node at each level.
fn deep_tree_triangles(growth: f32, range: f32) -> Vec<[Vec3; 3]> {
    let levels = (2.0 * range / growth.log2()) as i32;
    let corners = [
        [1.0f32, 1.0, -1.0],
        [1.0, -1.0, 1.0],
        [-1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ];
    (0..levels)
        .flat_map(|k| {
            let s = growth.powi(k - levels / 2);
            corners.into_iter().map(move |d| {
                let p = Vec3::splat(s) + 0.1 * s * Vec3::from(d);
                [p, p + 0.02 * s * Vec3::X, p + 0.02 * s * Vec3::Y]
            })
        })
        .collect()
}

#[test]
fn a_tree_deeper_than_the_stack_is_refused() {
    // 2^-80 to 2^80: deeper than either stack.
    let scene = common::scene_from_triangles(&deep_tree_triangles(2.0, 80.0));
    let lights = LightTable::build(&scene);
    for layout in BvhLayout::SOFTWARE {
        let err = KernelRunner::with_bvh(common::gpu(), &scene, &lights, layout)
            .err()
            .unwrap_or_else(|| panic!("{layout}: a tree deeper than the stack must be refused"));
        assert!(
            matches!(err, restir_gpu::GpuError::BvhTooDeep { .. }),
            "{layout}: {err}"
        );
        assert!(err.to_string().contains("deep"), "{err}");
    }
}

#[test]
fn a_stack_overflow_on_the_gpu_is_an_error() {
    // 2^-30 to 2^30 (no product overflows f32): trees that fit the real stacks; the
    // traversals are compiled with a stack of 4 entries instead.
    let scene = common::scene_from_triangles(&deep_tree_triangles(2.0, 30.0));
    let lights = LightTable::build(&scene);
    let rays: Vec<TestRay> = (0..256)
        .map(|i| {
            let o = Vec3::splat(-1e-20) * (1.0 + i as f32 / 256.0);
            test_ray(o, Vec3::ONE.normalize(), f32::MAX)
        })
        .collect();
    for layout in BvhLayout::SOFTWARE {
        let runner = KernelRunner::with_bvh(common::gpu(), &scene, &lights, layout).unwrap();
        let full: Vec<TestHit> = runner
            .run("traverse", "main", &rays, rays.len(), 4)
            .unwrap_or_else(|e| panic!("{layout}: the real stack is deep enough: {e}"));
        assert!(
            full.iter().all(|h| h.triangle == NO_HIT),
            "{layout}: the rays pass between"
        );
        let cut: Result<Vec<TestHit>, _> =
            runner.run_with_stack("traverse", "main", &rays, rays.len(), 4, Some(4));
        assert!(
            matches!(cut, Err(restir_gpu::GpuError::StackOverflow(n)) if n > 0),
            "{layout}: an overflow must be an error, got {:?}",
            cut.map(|h| h.len())
        );
    }
}
