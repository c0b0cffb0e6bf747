//! The scene's BVH for the GPU: an obvhs BVH2 built on the host, flattened to 32-byte Pod
//! nodes, with the triangles reordered so that a leaf's primitives are contiguous and need no
//! index indirection on the GPU.
//!
//! `shaders/lib/bvh.wgsl` walks these nodes with the same front-to-back stack scheme as
//! obvhs' `Bvh2::ray_traverse_dynamic`; the traversal test compares the two hit for hit.

use std::time::Duration;

use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec3A};
use obvhs::{
    bvh2::builder::build_bvh2_from_tris,
    ray::{Ray, RayHit},
    triangle::Triangle as BvhTriangle,
    BvhBuildParams,
};

/// Depth of the fixed-size traversal stack in `shaders/lib/bvh.wgsl`. A BVH deeper than this
/// is rejected on the host ([`GpuBvh::check_stack`]); the shader also counts overflows.
pub const GPU_STACK_SIZE: usize = 64;

/// One BVH2 node as the WGSL traversal reads it (two `vec4`s).
/// Inner node: `count == 0`, children at `first` and `first + 1`.
/// Leaf: `count` triangles starting at `first` in the reordered triangle list.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuBvhNode {
    pub aabb_min: [f32; 3],
    pub first: u32,
    pub aabb_max: [f32; 3],
    pub count: u32,
}
const _: () = assert!(std::mem::size_of::<GpuBvhNode>() == 32);

/// Build quality presets (obvhs' `BvhBuildParams`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BuildQuality {
    Fastest,
    Fast,
    #[default]
    Medium,
    Slow,
}

impl BuildQuality {
    fn params(self) -> BvhBuildParams {
        match self {
            Self::Fastest => BvhBuildParams::fastest_build(),
            Self::Fast => BvhBuildParams::fast_build(),
            Self::Medium => BvhBuildParams::medium_build(),
            // Spatial splits would duplicate primitive references, which the contiguous
            // reordering below cannot represent: use the slow preset without them.
            Self::Slow => BvhBuildParams {
                pre_split: false,
                ..BvhBuildParams::slow_build()
            },
        }
    }
}

/// A BVH ready for upload.
#[derive(Clone)]
pub struct GpuBvh {
    pub nodes: Vec<GpuBvhNode>,
    /// GPU triangle index -> index of the triangle in the input slice. Upload the triangles in
    /// this order.
    pub order: Vec<u32>,
    /// Depth of the tree in nodes (a root-only tree has depth 1). The traversal stack holds at
    /// most `max_depth - 1` deferred nodes.
    pub max_depth: usize,
    /// The obvhs tree itself, kept for CPU traversal (tests, validation).
    pub bvh2: obvhs::bvh2::Bvh2,
}

impl GpuBvh {
    /// Builds over world-space triangles (vertex positions).
    pub fn build(triangles: &[[Vec3; 3]], quality: BuildQuality) -> Self {
        let tris: Vec<BvhTriangle> = triangles.iter().map(to_obvhs).collect();
        if tris.is_empty() {
            return Self {
                nodes: Vec::new(),
                order: Vec::new(),
                max_depth: 0,
                bvh2: obvhs::bvh2::Bvh2::default(),
            };
        }
        let mut build_time = Duration::ZERO;
        let bvh2 = build_bvh2_from_tris(&tris, quality.params(), &mut build_time);
        let nodes: Vec<GpuBvhNode> = bvh2
            .nodes
            .iter()
            .map(|n| GpuBvhNode {
                aabb_min: n.aabb().min.to_array(),
                first: n.first_index,
                aabb_max: n.aabb().max.to_array(),
                count: n.prim_count,
            })
            .collect();
        Self {
            max_depth: tree_depth(&nodes),
            nodes,
            order: bvh2.primitive_indices.clone(),
            bvh2,
        }
    }

    /// Whether the GPU's fixed-size stack is deep enough for this tree.
    pub fn fits_gpu_stack(&self) -> bool {
        self.max_depth <= GPU_STACK_SIZE + 1
    }

    /// CPU closest hit with obvhs' traversal over the triangles in GPU order (`gpu_tris`
    /// = input triangles permuted by [`order`](Self::order)): (GPU triangle index, t).
    pub fn closest_hit(
        &self,
        gpu_tris: &[[Vec3; 3]],
        origin: Vec3,
        direction: Vec3,
        tmax: f32,
    ) -> Option<(u32, f32)> {
        let ray = Ray::new(origin.into(), direction.into(), 0.0, tmax);
        let mut hit = RayHit::none();
        let found = self.bvh2.ray_traverse(ray, &mut hit, |ray, id| {
            to_obvhs(&gpu_tris[id]).intersect(ray)
        });
        found.then_some((hit.primitive_id, hit.t))
    }

    /// CPU any hit: whether anything lies on the ray within `(0, tmax)`.
    pub fn any_hit(
        &self,
        gpu_tris: &[[Vec3; 3]],
        origin: Vec3,
        direction: Vec3,
        tmax: f32,
    ) -> bool {
        let ray = Ray::new(origin.into(), direction.into(), 0.0, tmax);
        !self
            .bvh2
            .ray_traverse_miss(ray, |ray, id| to_obvhs(&gpu_tris[id]).intersect(ray))
    }
}

/// Depth of the tree below node 0 (obvhs' own `max_depth` is only a stack-size hint, at least
/// 96).
fn tree_depth(nodes: &[GpuBvhNode]) -> usize {
    if nodes.is_empty() {
        return 0;
    }
    let mut deepest = 0;
    let mut pending = vec![(0usize, 1usize)];
    while let Some((i, depth)) = pending.pop() {
        deepest = deepest.max(depth);
        let n = &nodes[i];
        if n.count == 0 {
            pending.push((n.first as usize, depth + 1));
            pending.push((n.first as usize + 1, depth + 1));
        }
    }
    deepest
}

fn to_obvhs(t: &[Vec3; 3]) -> BvhTriangle {
    BvhTriangle {
        v0: Vec3A::from(t[0]),
        v1: Vec3A::from(t[1]),
        v2: Vec3A::from(t[2]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|i| {
                let p = Vec3::new((i % 10) as f32, (i / 10 % 10) as f32, (i / 100) as f32);
                [p, p + Vec3::X * 0.5, p + Vec3::Y * 0.5]
            })
            .collect()
    }

    #[test]
    fn leaves_cover_every_triangle_once_in_order() {
        let tris = grid(1000);
        let bvh = GpuBvh::build(&tris, BuildQuality::Medium);
        let mut seen = vec![0u32; tris.len()];
        for n in bvh.nodes.iter().filter(|n| n.count > 0) {
            for g in n.first..n.first + n.count {
                seen[g as usize] += 1;
            }
        }
        assert!(
            seen.iter().all(|&c| c == 1),
            "every GPU triangle in exactly one leaf"
        );
        let mut order = bvh.order.clone();
        order.sort_unstable();
        assert_eq!(
            order,
            (0..1000).collect::<Vec<u32>>(),
            "order is a permutation"
        );
        assert!(
            bvh.max_depth >= 10 && bvh.fits_gpu_stack(),
            "depth {}",
            bvh.max_depth
        );
    }

    #[test]
    fn depth_of_a_single_leaf_is_one() {
        let bvh = GpuBvh::build(&grid(1), BuildQuality::Medium);
        assert_eq!(bvh.max_depth, 1);
        assert_eq!(bvh.nodes.len(), 1);
    }
}
