//! The scene's BVH for the GPU, built on the host by obvhs in one of two layouts
//! ([`BvhLayout`]), with the triangles reordered so that a leaf's primitives are contiguous
//! and need no index indirection on the GPU:
//!
//! - BVH2: obvhs' `Bvh2` flattened to 32-byte nodes, walked by `shaders/lib/bvh2.wgsl` with
//!   the front-to-back stack scheme of obvhs' `Bvh2::ray_traverse_dynamic`;
//! - CWBVH (Ylitie et al. 2017): obvhs' compressed 8-wide BVH, 80-byte nodes with child boxes
//!   quantised to 8 bits, walked by `shaders/lib/cwbvh.wgsl` in the order of obvhs'
//!   `traverse!` macro.
//!
//! - hw: no tree of ours on the GPU: the device's ray-query hardware (VK_KHR_ray_query) builds
//!   its own acceleration structure over the triangles, fed in the leaf order of a BVH2 built
//!   here (an acceleration-structure builder may depend on input order: lavapipe's is 70-200x
//!   slower to trace on randomly ordered triangles), whose CPU traversal stays the reference.
//!
//! The traversal test compares each GPU traversal with obvhs' CPU traversal of the same tree,
//! hit for hit.

use std::{fmt, str::FromStr, time::Duration};

use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec3A};
use obvhs::{
    bvh2::builder::build_bvh2_from_tris,
    cwbvh::{builder::build_cwbvh_from_tris, CwBvh},
    ray::{Ray, RayHit},
    triangle::Triangle as BvhTriangle,
    BvhBuildParams,
};

/// Entries of the fixed-size BVH2 traversal stack in `shaders/lib/bvh2.wgsl`. A BVH deeper
/// than its layout's stack is rejected on the host ([`GpuBvh::fits_gpu_stack`]); the shaders
/// also count overflows.
pub const GPU_STACK_SIZE: usize = 64;
/// Entries of the CWBVH traversal stack in `shaders/lib/cwbvh.wgsl`: one node group (a
/// `vec2<u32>`) per level at most, of a tree about a third as deep as the BVH2. obvhs' own
/// CPU traversal uses 32 as well.
pub const GPU_CWBVH_STACK_SIZE: usize = 32;

/// Which tree the GPU walks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BvhLayout {
    /// Binary BVH, 32-byte nodes with full-precision boxes.
    Bvh2,
    /// Compressed wide BVH8, 80-byte nodes, eight 8-bit quantised child boxes each.
    #[default]
    Cwbvh,
    /// The device's hardware ray queries over its own acceleration structure (a BLAS over
    /// the triangles in a BVH2's leaf order, in a one-instance TLAS).
    Hw,
}

impl BvhLayout {
    /// Every layout; [`Hw`](Self::Hw) needs a device with ray queries to run (any machine
    /// composes and validates its shaders).
    pub const ALL: [BvhLayout; 3] = [BvhLayout::Bvh2, BvhLayout::Cwbvh, BvhLayout::Hw];
    /// The layouts whose tree the WGSL walks itself: they run on every device.
    pub const SOFTWARE: [BvhLayout; 2] = [BvhLayout::Bvh2, BvhLayout::Cwbvh];

    pub fn name(self) -> &'static str {
        match self {
            Self::Bvh2 => "bvh2",
            Self::Cwbvh => "cwbvh",
            Self::Hw => "hw",
        }
    }

    /// Whether the traversal needs hardware ray queries.
    pub fn is_hardware(self) -> bool {
        self == Self::Hw
    }
}

impl fmt::Display for BvhLayout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BvhLayout {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| format!("unknown BVH layout `{s}`: expected bvh2, cwbvh or hw"))
    }
}

/// One CWBVH node as the WGSL traversal reads it: obvhs' `CwBvhNode`, byte for byte, with its
/// byte arrays read as little-endian words.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuCwbvhNode {
    /// Origin of the child-box grid.
    pub origin: [f32; 3],
    /// The three exponents of the grid's cell size in bytes 0-2, the inner-child mask in 3.
    pub exponents_imask: u32,
    pub child_base: u32,
    pub primitive_base: u32,
    /// `child_meta`, 8 bytes.
    pub child_meta: [u32; 2],
    /// Quantised child boxes: (min lo, min hi, max lo, max hi) per axis, a byte per child.
    pub x: [u32; 4],
    pub y: [u32; 4],
    pub z: [u32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuCwbvhNode>() == 80);
const _: () = assert!(
    std::mem::size_of::<GpuCwbvhNode>() == std::mem::size_of::<obvhs::cwbvh::node::CwBvhNode>()
);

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

/// Build quality presets (obvhs' `BvhBuildParams`). `Medium` is the default by measurement on
/// the generated million-triangle stage (`restir bench-rays --generated-triangles 1000000
/// --build-presets`, lavapipe, 2 cores): the CWBVH builds in 0.8 s and gives 1.21 Mrays/s of
/// shadow rays, against 0.63 s / 0.85 for fastest, 0.67 s / 1.10 for fast and 1.48 s / 0.92
/// for slow (a second run: 1.36 s / 0.94 against 0.72 / 0.82, 1.10 / 0.86, 1.80 / 1.05); the
/// BVH2 builds in 0.54 s and traces the same at every preset but fastest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BuildQuality {
    Fastest,
    Fast,
    #[default]
    Medium,
    Slow,
}

impl BuildQuality {
    pub const ALL: [BuildQuality; 4] = [Self::Fastest, Self::Fast, Self::Medium, Self::Slow];

    pub fn name(self) -> &'static str {
        match self {
            Self::Fastest => "fastest",
            Self::Fast => "fast",
            Self::Medium => "medium",
            Self::Slow => "slow",
        }
    }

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

/// The obvhs tree itself, kept for CPU traversal (tests, benchmarks, validation).
#[derive(Clone)]
pub enum CpuBvh {
    Bvh2(obvhs::bvh2::Bvh2),
    Cwbvh(CwBvh),
}

/// A BVH ready for upload.
#[derive(Clone)]
pub struct GpuBvh {
    pub layout: BvhLayout,
    /// BVH2 nodes (empty for a CWBVH).
    pub nodes: Vec<GpuBvhNode>,
    /// CWBVH nodes (empty for a BVH2).
    pub cwbvh_nodes: Vec<GpuCwbvhNode>,
    /// GPU triangle index -> index of the triangle in the input slice. Upload the triangles in
    /// this order.
    pub order: Vec<u32>,
    /// Depth of the tree in nodes (a root-only tree has depth 1). The traversal stack holds at
    /// most `max_depth - 1` deferred entries.
    pub max_depth: usize,
    /// Seconds obvhs took to build it (from the triangles' boxes to the final nodes).
    pub build_seconds: f64,
    pub cpu: CpuBvh,
}

impl GpuBvh {
    /// Builds over world-space triangles (vertex positions).
    pub fn build(triangles: &[[Vec3; 3]], layout: BvhLayout, quality: BuildQuality) -> Self {
        let tris: Vec<BvhTriangle> = triangles.iter().map(to_obvhs).collect();
        let mut bvh = Self {
            layout,
            nodes: Vec::new(),
            cwbvh_nodes: Vec::new(),
            order: Vec::new(),
            max_depth: 0,
            build_seconds: 0.0,
            cpu: match layout {
                BvhLayout::Bvh2 | BvhLayout::Hw => CpuBvh::Bvh2(Default::default()),
                BvhLayout::Cwbvh => CpuBvh::Cwbvh(Default::default()),
            },
        };
        if tris.is_empty() {
            return bvh;
        }
        let mut build_time = Duration::ZERO;
        let start = std::time::Instant::now();
        match layout {
            // For hw the BVH2 gives the triangle order and the CPU reference; its nodes stay
            // on the host.
            BvhLayout::Bvh2 | BvhLayout::Hw => {
                let bvh2 = build_bvh2_from_tris(&tris, quality.params(), &mut build_time);
                bvh.nodes = bvh2
                    .nodes
                    .iter()
                    .map(|n| GpuBvhNode {
                        aabb_min: n.aabb().min.to_array(),
                        first: n.first_index,
                        aabb_max: n.aabb().max.to_array(),
                        count: n.prim_count,
                    })
                    .collect();
                bvh.max_depth = tree_depth(&bvh.nodes);
                bvh.order = bvh2.primitive_indices.clone();
                bvh.cpu = CpuBvh::Bvh2(bvh2);
            }
            BvhLayout::Cwbvh => {
                let cwbvh = build_cwbvh_from_tris(&tris, quality.params(), &mut build_time);
                bvh.cwbvh_nodes = cwbvh.nodes.iter().map(|n| bytemuck::cast(*n)).collect();
                bvh.max_depth = cwbvh_depth(&cwbvh);
                bvh.order = cwbvh.primitive_indices.clone();
                bvh.cpu = CpuBvh::Cwbvh(cwbvh);
            }
        }
        bvh.build_seconds = start.elapsed().as_secs_f64();
        bvh
    }

    /// Whether the GPU's fixed-size stack is deep enough for this tree.
    pub fn fits_gpu_stack(&self) -> bool {
        self.layout.is_hardware() || self.max_depth <= self.stack_size() + 1
    }

    /// Entries of the GPU traversal stack of this layout.
    pub fn stack_size(&self) -> usize {
        match self.layout {
            BvhLayout::Bvh2 | BvhLayout::Hw => GPU_STACK_SIZE,
            BvhLayout::Cwbvh => GPU_CWBVH_STACK_SIZE,
        }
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
        let intersect = |ray: &Ray, id: usize| to_obvhs(&gpu_tris[id]).intersect(ray);
        let found = match &self.cpu {
            CpuBvh::Bvh2(b) => b.ray_traverse(ray, &mut hit, intersect),
            CpuBvh::Cwbvh(b) => b.ray_traverse(ray, &mut hit, intersect),
        };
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
        let intersect = |ray: &Ray, id: usize| to_obvhs(&gpu_tris[id]).intersect(ray);
        !match &self.cpu {
            CpuBvh::Bvh2(b) => b.ray_traverse_miss(ray, intersect),
            CpuBvh::Cwbvh(b) => b.ray_traverse_miss(ray, intersect),
        }
    }
}

/// Whether `p` lies on triangle `tri`: within `eps` of its plane, barycentrics >= -1e-4. A
/// hardware traversal's closest hit on another triangle than the CPU's, at the CPU's hit
/// point, is a tie (a shared edge, an overlapping twin), not an error.
pub fn touches(tri: &[Vec3; 3], p: Vec3, eps: f32) -> bool {
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let n = e1.cross(e2);
    if n.length_squared() == 0.0 {
        return false;
    }
    let q = p - tri[0];
    if q.dot(n).abs() > eps * n.length() {
        return false;
    }
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (q1, q2) = (q.dot(e1), q.dot(e2));
    let det = d11 * d22 - d12 * d12;
    let u = (d22 * q1 - d12 * q2) / det;
    let v = (d11 * q2 - d12 * q1) / det;
    u >= -1e-4 && v >= -1e-4 && u + v <= 1.0 + 1e-4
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

/// Depth of a CWBVH in nodes: the traversal defers at most one node group per level.
fn cwbvh_depth(bvh: &CwBvh) -> usize {
    if bvh.nodes.is_empty() {
        return 0;
    }
    let mut deepest = 0;
    let mut pending = vec![(0usize, 1usize)];
    while let Some((i, depth)) = pending.pop() {
        deepest = deepest.max(depth);
        let n = &bvh.nodes[i];
        for child in 0..8 {
            if !n.is_child_empty(child) && !n.is_leaf(child) {
                pending.push((n.child_node_index(child) as usize, depth + 1));
            }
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
        let bvh = GpuBvh::build(&tris, BvhLayout::Bvh2, BuildQuality::Medium);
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
        let bvh = GpuBvh::build(&grid(1), BvhLayout::Bvh2, BuildQuality::Medium);
        assert_eq!(bvh.max_depth, 1);
        assert_eq!(bvh.nodes.len(), 1);
        let bvh = GpuBvh::build(&grid(1), BvhLayout::Cwbvh, BuildQuality::Medium);
        assert_eq!(bvh.max_depth, 1);
        assert_eq!(bvh.cwbvh_nodes.len(), 1);
    }

    #[test]
    fn cwbvh_leaves_cover_every_triangle_once_and_match_obvhs_bytes() {
        let tris = grid(1000);
        let bvh = GpuBvh::build(&tris, BvhLayout::Cwbvh, BuildQuality::Medium);
        let CpuBvh::Cwbvh(cw) = &bvh.cpu else {
            panic!("a CWBVH")
        };
        let mut seen = vec![0u32; tris.len()];
        for n in &cw.nodes {
            for child in 0..8 {
                if !n.is_child_empty(child) && n.is_leaf(child) {
                    let (first, count) = n.child_primitives(child);
                    for g in first..first + count {
                        seen[g as usize] += 1;
                    }
                }
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "every triangle in one leaf");
        // The GPU twin reads the same bytes: origin, then the packed exponents and mask.
        let (gpu, cpu) = (&bvh.cwbvh_nodes[0], &cw.nodes[0]);
        assert_eq!(gpu.origin, cpu.p.to_array());
        assert_eq!(gpu.exponents_imask >> 24, cpu.imask as u32);
        assert_eq!(gpu.x[2] & 0xff, cpu.child_max_x[0] as u32);
        assert_eq!(gpu.z[1] >> 24, cpu.child_min_z[7] as u32);
        assert!(
            bvh.max_depth >= 3 && bvh.fits_gpu_stack(),
            "depth {}",
            bvh.max_depth
        );
        assert_eq!("cwbvh".parse::<BvhLayout>(), Ok(BvhLayout::Cwbvh));
        assert_eq!("hw".parse::<BvhLayout>(), Ok(BvhLayout::Hw));
        assert!("bvh4"
            .parse::<BvhLayout>()
            .unwrap_err()
            .contains("bvh2, cwbvh or hw"));
    }
}
