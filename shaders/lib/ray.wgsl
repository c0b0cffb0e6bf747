// Rays, hits and the ray/triangle test shared by the BVH traversals.
//
// The Möller-Trumbore arithmetic is that of obvhs' Triangle::intersect (including its
// sign-bit test of the barycentrics), so that the traversal test can demand identical hits.
#import types
#import math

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
fn intersect_triangle(tri: Triangle, ray: Ray, bary: ptr<function, vec2<f32>>) -> f32 {
    let v0 = tri.p0.xyz;
    let v1 = tri.p1.xyz;
    let v2 = tri.p2.xyz;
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

