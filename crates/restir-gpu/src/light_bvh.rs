//! The light BVH on the GPU: the tree of [`restir_scene::light_bvh`] built over the GPU light
//! records and packed for `shaders/lib/light_bvh.wgsl` (the `light_bvh_nodes` and
//! `light_bvh_lights` bindings).
//!
//! Each light's bounds come from its record as the shader computes them (a triangle's three
//! vertices, a point or spot light's position, direction and cone), with its power pmf as
//! its power: the tree's powers are relative, and the leaves need no buffer.

use glam::Vec3;
use restir_scene::light_bvh::{BvhLight, Child, LightBounds, LightBvh, LightBvhError};

use crate::{constants, layout};

/// What light record `l` is to the tree.
pub fn bvh_light(l: &layout::Light) -> BvhLight {
    // `pmf <= 0` or NaN: the sampler never picks it.
    if l.pmf.is_nan() || l.pmf <= 0.0 {
        return BvhLight::Unsampled;
    }
    let v = |a: [f32; 4]| Vec3::new(a[0], a[1], a[2]);
    match l.kind {
        constants::LIGHT_TRIANGLE => BvhLight::Bounded(LightBounds::triangle(
            [v(l.position), v(l.direction), v(l.intensity)],
            l.pmf,
        )),
        constants::LIGHT_POINT => BvhLight::Bounded(LightBounds::point(v(l.position), l.pmf)),
        constants::LIGHT_SPOT => BvhLight::Bounded(LightBounds::spot(
            v(l.position),
            v(l.direction),
            l.position[3],
            l.direction[3],
            l.pmf,
        )),
        _ => BvhLight::Infinite,
    }
}

/// The tree over the light records.
pub fn build(lights: &[layout::Light]) -> Result<LightBvh, LightBvhError> {
    let lights: Vec<BvhLight> = lights.iter().map(bvh_light).collect();
    LightBvh::build(&lights)
}

/// The light BVH's two buffers.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuLightBvh {
    /// Interior nodes, the root first.
    pub nodes: Vec<layout::LightBvhNode>,
    /// The header (root reference, infinite light count), the infinite lights' indices, then
    /// every light's bit trail as (low, high) words.
    pub lights: Vec<[u32; 2]>,
}

fn child_ref(c: Child) -> u32 {
    match c {
        Child::Node(k) => k,
        Child::Light(i) => constants::LIGHT_BVH_LEAF | i,
    }
}

/// `bvh` packed for the shader.
pub fn pack(bvh: &LightBvh) -> GpuLightBvh {
    let a3 = |v: Vec3| v.to_array();
    let nodes = bvh
        .nodes
        .iter()
        .map(|n| layout::LightBvhNode {
            lo: a3(n.bounds.lo),
            phi: n.bounds.phi,
            hi: a3(n.bounds.hi),
            cos_theta_o: n.bounds.cos_theta_o,
            w: a3(n.bounds.w),
            cos_theta_e: n.bounds.cos_theta_e,
            children: n.children.map(child_ref),
            _pad: [0; 2],
        })
        .collect();
    let root = bvh.root.map_or(constants::LIGHT_BVH_NONE, child_ref);
    let mut lights = vec![[root, bvh.infinite.len() as u32]];
    lights.extend(bvh.infinite.iter().map(|&i| [i, 0]));
    lights.extend(bvh.trails.iter().map(|t| {
        let t = t.unwrap_or(0);
        [t as u32, (t >> 32) as u32]
    }));
    GpuLightBvh { nodes, lights }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle(p: [[f32; 3]; 3], pmf: f32) -> layout::Light {
        layout::Light {
            kind: constants::LIGHT_TRIANGLE,
            pmf,
            position: [p[0][0], p[0][1], p[0][2], 1.0],
            direction: [p[1][0], p[1][1], p[1][2], 1.0],
            intensity: [p[2][0], p[2][1], p[2][2], 1.0],
            ..Default::default()
        }
    }

    #[test]
    fn packing_keeps_the_tree_and_every_trail() {
        let mut lights: Vec<layout::Light> = (0..37)
            .map(|i| {
                let x = i as f32;
                triangle([[x, 0.0, 0.0], [x + 1.0, 0.0, 0.0], [x, 1.0, 0.0]], 1.0 + x)
            })
            .collect();
        lights.push(layout::Light {
            kind: constants::LIGHT_DIRECTIONAL,
            pmf: 0.5,
            ..Default::default()
        });
        lights.push(triangle([[0.0; 3]; 3], 0.0));
        let bvh = build(&lights).unwrap();
        let gpu = pack(&bvh);
        assert_eq!(gpu.nodes.len(), 36);
        assert_eq!(gpu.lights[0], [0, 1], "root node 0, one infinite light");
        assert_eq!(gpu.lights[1], [37, 0]);
        assert_eq!(gpu.lights.len(), 2 + lights.len());
        // Following each light's trail from the root through the packed children reaches it.
        for (i, t) in bvh.trails.iter().enumerate() {
            let Some(t) = *t else {
                assert!(i >= 37);
                continue;
            };
            let [lo, hi] = gpu.lights[2 + i];
            let trail = lo as u64 | (hi as u64) << 32;
            assert_eq!(trail, t);
            let mut c = gpu.lights[0][0];
            let mut depth = 0;
            while c & constants::LIGHT_BVH_LEAF == 0 {
                c = gpu.nodes[c as usize].children[((trail >> depth) & 1) as usize];
                depth += 1;
            }
            assert_eq!(c & !constants::LIGHT_BVH_LEAF, i as u32);
        }
    }
}
