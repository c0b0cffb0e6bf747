//! A light BVH (Conty Estevez and Kulla 2018, "Importance Sampling of Many Lights with
//! Adaptive Tree Splitting"; pbrt-v4's `BVHLightSampler`): a binary tree over the bounded
//! lights (emissive triangles, point and spot lights), each node with the [`LightBounds`] of
//! the lights below it. A light is sampled for a shading point (position and normal) by
//! walking down from the root, taking each child with probability proportional to its
//! importance there; its probability is the product of those choices, and
//! [`LightBvh::pmf`] recomputes it for any light by following the light's bit trail (one bit
//! per level: which child). Infinite lights (directional, environment) have no position to
//! bound: they are sampled beside the tree, uniformly, with probability n_inf / (n_inf + 1).
//!
//! The tree is built on the host, top down, splitting each node where pbrt-v4's
//! surface-area-orientation cost ([`LightBounds::cost`]) over 12 buckets per axis is lowest.
//! This module is the reference of `shaders/lib/light_bvh.wgsl`, which samples and evaluates
//! the same tree with the same arithmetic.

pub mod bounds;

pub use bounds::LightBounds;

use glam::Vec3;

/// Buckets per axis of the split search (pbrt-v4's).
const BUCKETS: usize = 12;
/// Below this depth, nodes split by count at the median of the longest axis instead of by
/// cost, so that every bit trail fits in 64 bits for up to 2^24 lights.
const MEDIAN_DEPTH: u32 = 40;
/// The deepest leaf a bit trail can describe.
pub const MAX_DEPTH: u32 = 64;

/// What a light is to the tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BvhLight {
    /// A light with a position and power > 0: a leaf.
    Bounded(LightBounds),
    /// A directional light or the environment with power > 0: sampled beside the tree.
    Infinite,
    /// A light that emits nothing: never sampled (probability 0).
    Unsampled,
}

/// A child of an interior node: another interior node or a light (a leaf).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Child {
    Node(u32),
    Light(u32),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    pub bounds: LightBounds,
    pub children: [Child; 2],
}

#[derive(Clone, Debug, PartialEq)]
pub struct LightBvh {
    /// Interior nodes, depth first: the root first when the root is a node.
    pub nodes: Vec<Node>,
    /// The tree's root; `None` when no bounded light has power.
    pub root: Option<Child>,
    /// Each light's bounds, by light index (`None` for infinite and unsampled lights).
    pub leaves: Vec<Option<LightBounds>>,
    /// Each light's bit trail, by light index: bit d says which child leads to it at depth
    /// d. `None` for lights not in the tree.
    pub trails: Vec<Option<u64>>,
    /// The infinite lights' indices.
    pub infinite: Vec<u32>,
    /// The deepest leaf's depth (the root's children are at depth 1).
    pub depth: u32,
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum LightBvhError {
    #[error("the light BVH is {depth} levels deep, more than its {MAX_DEPTH}-bit trails can describe; use --light-sampler power")]
    TooDeep { depth: u32 },
}

impl LightBvh {
    /// The tree over `lights` (indexed as the light table is).
    pub fn build(lights: &[BvhLight]) -> Result<LightBvh, LightBvhError> {
        let mut bvh = LightBvh {
            nodes: Vec::new(),
            root: None,
            leaves: vec![None; lights.len()],
            trails: vec![None; lights.len()],
            infinite: Vec::new(),
            depth: 0,
        };
        let mut items = Vec::new();
        for (i, l) in lights.iter().enumerate() {
            match *l {
                BvhLight::Bounded(b) if b.phi > 0.0 && b.phi.is_finite() => {
                    bvh.leaves[i] = Some(b);
                    items.push((i as u32, b));
                }
                BvhLight::Infinite => bvh.infinite.push(i as u32),
                _ => {}
            }
        }
        if !items.is_empty() {
            bvh.root = Some(bvh.build_range(&mut items, 0, 0).0);
        }
        if bvh.depth > MAX_DEPTH {
            return Err(LightBvhError::TooDeep { depth: bvh.depth });
        }
        Ok(bvh)
    }

    /// The subtree over `items` at `depth`, reached by `trail`; its root and bounds (the
    /// union of its children's, bottom up: one cone union per node).
    fn build_range(
        &mut self,
        items: &mut [(u32, LightBounds)],
        trail: u64,
        depth: u32,
    ) -> (Child, LightBounds) {
        self.depth = self.depth.max(depth);
        if items.len() == 1 {
            let (light, b) = items[0];
            self.trails[light as usize] = Some(trail);
            return (Child::Light(light), b);
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let (mut cmin, mut cmax) = (lo, hi);
        for (_, b) in items.iter() {
            lo = lo.min(b.lo);
            hi = hi.max(b.hi);
            cmin = cmin.min(b.centroid());
            cmax = cmax.max(b.centroid());
        }
        let split = (depth < MEDIAN_DEPTH)
            .then(|| best_split(items, hi - lo, cmin, cmax))
            .flatten();
        let mut mid = match split {
            Some((dim, bucket)) => partition(items, |b| {
                bucket_of(b.centroid()[dim], cmin[dim], cmax[dim]) <= bucket
            }),
            None => 0,
        };
        if mid == 0 || mid == items.len() {
            // No useful split by cost (or too deep): halve by count along the longest axis.
            let dim = (cmax - cmin).max_position();
            mid = items.len() / 2;
            items.select_nth_unstable_by(mid, |a, b| {
                a.1.centroid()[dim].total_cmp(&b.1.centroid()[dim])
            });
        }
        let index = self.nodes.len() as u32;
        self.nodes.push(Node {
            bounds: items[0].1,
            children: [Child::Light(0); 2],
        });
        let (left, right) = items.split_at_mut(mid);
        let right_trail = trail | 1u64.checked_shl(depth).unwrap_or(0);
        let (c0, b0) = self.build_range(left, trail, depth + 1);
        let (c1, b1) = self.build_range(right, right_trail, depth + 1);
        let bounds = b0.union(&b1);
        self.nodes[index as usize] = Node {
            bounds,
            children: [c0, c1],
        };
        (Child::Node(index), bounds)
    }

    /// The probability of sampling an infinite light rather than the tree.
    pub fn infinite_probability(&self) -> f32 {
        let n = self.infinite.len() as f32;
        n / (n + if self.root.is_some() { 1.0 } else { 0.0 })
    }

    fn child_bounds(&self, c: Child) -> LightBounds {
        match c {
            Child::Node(k) => self.nodes[k as usize].bounds,
            Child::Light(i) => self.leaves[i as usize].expect("a leaf has bounds"),
        }
    }

    /// The two children's probabilities at node `k` for (p, n); `None` when neither can
    /// light the point.
    fn split_probabilities(&self, k: u32, p: Vec3, n: Vec3) -> Option<[f32; 2]> {
        let node = &self.nodes[k as usize];
        let c0 = self.child_bounds(node.children[0]).importance(p, n);
        let c1 = self.child_bounds(node.children[1]).importance(p, n);
        let sum = c0 + c1;
        (sum > 0.0).then(|| [c0 / sum, c1 / sum])
    }

    /// A light for point `p` with normal `n` (zero: any orientation) and its probability,
    /// drawing a fresh uniform at each level (`None`: no light can reach the point).
    pub fn sample(&self, p: Vec3, n: Vec3, mut uniform: impl FnMut() -> f32) -> Option<(u32, f32)> {
        let p_inf = self.infinite_probability();
        let u = uniform();
        if !self.infinite.is_empty() && (self.root.is_none() || u < p_inf) {
            let count = self.infinite.len();
            let k = ((u / p_inf * count as f32) as usize).min(count - 1);
            return Some((self.infinite[k], p_inf / count as f32));
        }
        let mut child = self.root?;
        if let Child::Light(i) = child {
            return (self.child_bounds(child).importance(p, n) > 0.0).then_some((i, 1.0 - p_inf));
        }
        let mut pmf = 1.0 - p_inf;
        loop {
            match child {
                Child::Light(i) => return Some((i, pmf)),
                Child::Node(k) => {
                    let probabilities = self.split_probabilities(k, p, n)?;
                    let side = usize::from(uniform() >= probabilities[0]);
                    pmf *= probabilities[side];
                    child = self.nodes[k as usize].children[side];
                }
            }
        }
    }

    /// The probability that [`LightBvh::sample`] picks `light` at (p, n).
    pub fn pmf(&self, p: Vec3, n: Vec3, light: u32) -> f32 {
        let p_inf = self.infinite_probability();
        if self.infinite.contains(&light) {
            return p_inf / self.infinite.len() as f32;
        }
        let (Some(mut trail), Some(mut child)) = (self.trails[light as usize], self.root) else {
            return 0.0;
        };
        if let Child::Light(_) = child {
            let reached = self.child_bounds(child).importance(p, n) > 0.0;
            return if reached { 1.0 - p_inf } else { 0.0 };
        }
        let mut pmf = 1.0 - p_inf;
        while let Child::Node(k) = child {
            let Some(probabilities) = self.split_probabilities(k, p, n) else {
                return 0.0;
            };
            let side = (trail & 1) as usize;
            trail >>= 1;
            pmf *= probabilities[side];
            child = self.nodes[k as usize].children[side];
        }
        pmf
    }
}

impl LightBvh {
    /// The probability that [`LightBvh::sample`] finds no light at (p, n): a node it reaches
    /// whose children both have importance 0 there (the children's bounds are tighter than
    /// their parent's). With it, the pmf over all lights sums to 1. Visits every node: for
    /// tests and diagnostics.
    pub fn miss_probability(&self, p: Vec3, n: Vec3) -> f32 {
        let Some(root) = self.root else {
            return 0.0;
        };
        let tree = 1.0 - self.infinite_probability();
        if let Child::Light(_) = root {
            let reached = self.child_bounds(root).importance(p, n) > 0.0;
            return if reached { 0.0 } else { tree };
        }
        let mut miss = 0.0f64;
        let mut stack = vec![(root, tree as f64)];
        while let Some((child, reach)) = stack.pop() {
            let Child::Node(k) = child else { continue };
            match self.split_probabilities(k, p, n) {
                None => miss += reach,
                Some(pr) => {
                    let children = self.nodes[k as usize].children;
                    for (c, p) in children.into_iter().zip(pr) {
                        if p > 0.0 {
                            stack.push((c, reach * p as f64));
                        }
                    }
                }
            }
        }
        miss as f32
    }
}

fn bucket_of(c: f32, lo: f32, hi: f32) -> usize {
    (((c - lo) / (hi - lo) * BUCKETS as f32) as usize).min(BUCKETS - 1)
}

/// Moves the items satisfying `left` to the front; returns how many there are.
fn partition(items: &mut [(u32, LightBounds)], left: impl Fn(&LightBounds) -> bool) -> usize {
    let mut mid = 0;
    for i in 0..items.len() {
        if left(&items[i].1) {
            items.swap(i, mid);
            mid += 1;
        }
    }
    mid
}

/// What the split search keeps of a bucket's lights: their box, power and emission spread
/// exactly, their orientation approximately (the sum of their cone axes and the widest
/// cone): the cost only ranks split planes, while the nodes' own cones are exact unions.
#[derive(Clone, Copy)]
struct Bucket {
    lo: Vec3,
    hi: Vec3,
    phi: f32,
    axes: Vec3,
    count: u32,
    cos_theta_o: f32,
    cos_theta_e: f32,
}

impl Bucket {
    const EMPTY: Bucket = Bucket {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
        phi: 0.0,
        axes: Vec3::ZERO,
        count: 0,
        cos_theta_o: 1.0,
        cos_theta_e: 1.0,
    };

    fn add(&mut self, b: &LightBounds) {
        self.merge(&Bucket {
            lo: b.lo,
            hi: b.hi,
            phi: b.phi,
            axes: b.w,
            count: 1,
            cos_theta_o: b.cos_theta_o,
            cos_theta_e: b.cos_theta_e,
        });
    }

    fn merge(&mut self, b: &Bucket) {
        self.lo = self.lo.min(b.lo);
        self.hi = self.hi.max(b.hi);
        self.phi += b.phi;
        self.axes += b.axes;
        self.count += b.count;
        self.cos_theta_o = self.cos_theta_o.min(b.cos_theta_o);
        self.cos_theta_e = self.cos_theta_e.min(b.cos_theta_e);
    }

    /// The cost of these lights as one side of a split of a box of extent `parent`: the
    /// axes' spread is taken as acos of their mean resultant length (exact for two axes).
    fn cost(&self, parent: Vec3, dim: usize) -> f32 {
        if self.count == 0 {
            return 0.0;
        }
        let spread = (self.axes.length() / self.count as f32).min(1.0).acos();
        let theta_o = (spread + self.cos_theta_o.clamp(-1.0, 1.0).acos()).min(std::f32::consts::PI);
        let bounds = LightBounds {
            lo: self.lo,
            hi: self.hi,
            phi: self.phi,
            w: Vec3::Z,
            cos_theta_o: theta_o.cos(),
            cos_theta_e: self.cos_theta_e,
        };
        bounds.cost(parent, dim)
    }
}

/// The axis and last bucket of the left side where the cost is lowest, `None` when every
/// centroid is the same point.
fn best_split(
    items: &[(u32, LightBounds)],
    extent: Vec3,
    cmin: Vec3,
    cmax: Vec3,
) -> Option<(usize, usize)> {
    let mut best: Option<(f32, usize, usize)> = None;
    for dim in 0..3 {
        if cmax[dim] <= cmin[dim] {
            continue;
        }
        let mut buckets = [Bucket::EMPTY; BUCKETS];
        for (_, b) in items {
            buckets[bucket_of(b.centroid()[dim], cmin[dim], cmax[dim])].add(b);
        }
        // Prefix and suffix merges: the cost of each of the 11 split planes.
        let mut below = [Bucket::EMPTY; BUCKETS];
        let mut acc = Bucket::EMPTY;
        for k in 0..BUCKETS {
            acc.merge(&buckets[k]);
            below[k] = acc;
        }
        let mut above = Bucket::EMPTY;
        for k in (0..BUCKETS - 1).rev() {
            above.merge(&buckets[k + 1]);
            let cost = below[k].cost(extent, dim) + above.cost(extent, dim);
            if cost.is_finite() && best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, dim, k));
            }
        }
    }
    best.map(|(_, dim, k)| (dim, k))
}
