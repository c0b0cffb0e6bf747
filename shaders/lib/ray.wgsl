// Rays, hits and the ray/triangle test shared by the BVH traversals.
//
// The Möller-Trumbore arithmetic is that of obvhs' Triangle::intersect (including its
// sign-bit test of the barycentrics), so that the traversal test can demand identical hits.
#import types
#import math
#import bindings_scene
#import material

struct Ray {
    origin: vec3<f32>,
    direction: vec3<f32>,
    tmin: f32,
    tmax: f32,
}

struct Hit {
    triangle: u32,      // NO_HIT when nothing was hit
    t: f32,
    barycentrics: vec2<f32>,  // weights of p1 and p2
}

// Ray/triangle distance in [tmin, tmax], or F32_MAX; barycentrics in `bary`.
// Möller-Trumbore, measured against the watertight test of Woop, Benthin and Wald (2013) on
// lavapipe (512 x 512 rays on the stage, CWBVH): the watertight test gave 2.80-2.89 / 1.30-
// 1.50 / 2.16 Mrays/s (primary / shadow / incoherent) against 3.10-3.35 / 1.52 / 2.21, and
// answers that differ from obvhs' on edges; Möller-Trumbore stays.
fn intersect_triangle(tri: Triangle, ray: Ray, bary: ptr<function, vec2<f32>>) -> f32 {
    return intersect_vertices(tri.p0.xyz, tri.p1.xyz, tri.p2.xyz, ray, bary);
}

// The same test on triangle `index` of the scene, reading only its 9 coordinates (on a CPU
// rasteriser every word a lane loads costs a scalar load of its own).
fn intersect_triangle_at(index: u32, ray: Ray, bary: ptr<function, vec2<f32>>) -> f32 {
    return intersect_vertices(
        triangles[index].p0.xyz,
        triangles[index].p1.xyz,
        triangles[index].p2.xyz,
        ray,
        bary,
    );
}

fn intersect_vertices(
    v0: vec3<f32>,
    v1: vec3<f32>,
    v2: vec3<f32>,
    ray: Ray,
    bary: ptr<function, vec2<f32>>,
) -> f32 {
    let e1 = v0 - v1;
    let e2 = v2 - v0;
    let n = cross(e1, e2);
    let c = v0 - ray.origin;
    let r = cross(ray.direction, c);
    let det = dot(n, ray.direction);
    let inv_det = 1.0 / det;
    let u = dot(r, e2) * inv_det;
    let v = dot(r, e1) * inv_det;
    let w = 1.0 - u - v;
    let signs = bitcast<u32>(u) | bitcast<u32>(v) | bitcast<u32>(w);
    if det != 0.0 && (signs & 0x80000000u) == 0u {
        let t = dot(n, c) * inv_det;
        if t >= ray.tmin && t <= ray.tmax {
            *bary = vec2<f32>(u, v);
            return t;
        }
    }
    return F32_MAX;
}

