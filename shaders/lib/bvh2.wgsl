// Closest-hit and any-hit BVH2 traversal with a fixed-size stack (BvhLayout::Bvh2).
//
// The same front-to-back scheme as obvhs' Bvh2::ray_traverse_dynamic, so that the traversal
// test can demand identical hits. A push beyond the stack counts in status.stack_overflows;
// the host turns any count into an error.
#import types
#import math
#import ray
#import bindings_scene
#import bindings_frame

fn safe_inverse(x: f32) -> f32 {
    if abs(x) <= 1.17549435e-38 {
        return select(F32_MAX, -F32_MAX, x < 0.0);
    }
    return 1.0 / x;
}

// Entry distance of the ray into the box, or F32_MAX (obvhs' Aabb::intersect_ray).
fn intersect_aabb(node: BvhNode, origin: vec3<f32>, inv_dir: vec3<f32>) -> f32 {
    let t1 = (node.aabb_min - origin) * inv_dir;
    let t2 = (node.aabb_max - origin) * inv_dir;
    let tmin = min(t1, t2);
    let tmax = max(t1, t2);
    let tmin_n = max(max(tmin.x, tmin.y), tmin.z);
    let tmax_n = min(min(tmax.x, tmax.y), tmax.z);
    if tmax_n >= tmin_n && tmax_n >= 0.0 {
        return tmin_n;
    }
    return F32_MAX;
}

// Intersects a leaf's triangles, shortening the ray; true when an any-hit query is answered.
fn intersect_leaf(node: BvhNode, ray: ptr<function, Ray>, hit: ptr<function, Hit>, any_hit: bool) -> bool {
    for (var i = 0u; i < node.count; i++) {
        var bary: vec2<f32>;
        let t = intersect_triangle(triangles[node.first + i], *ray, &bary);
        if t < (*ray).tmax {
            if scene_has_alpha_test() && !alpha_opaque(node.first + i, bary) {
                continue;
            }
            (*ray).tmax = t;
            *hit = Hit(node.first + i, t, bary);
            if any_hit {
                return true;
            }
        }
    }
    return false;
}

// Closest hit when `any_hit` is false; stops at the first hit when it is true.
fn traverse(ray_in: Ray, any_hit: bool) -> Hit {
    var ray = ray_in;
    var hit = Hit(NO_HIT, ray.tmax, vec2<f32>(0.0));
    let inv_dir = vec3<f32>(
        safe_inverse(ray.direction.x),
        safe_inverse(ray.direction.y),
        safe_inverse(ray.direction.z),
    );
    let root = bvh_nodes[0];
    if intersect_aabb(root, ray.origin, inv_dir) >= ray.tmax {
        return hit;
    }
    if root.count != 0u {
        intersect_leaf(root, &ray, &hit, any_hit);
        return hit;
    }
    var stack: array<u32, BVH_STACK_SIZE>;
    var stack_len = 0u;
    var current = root.first;
    loop {
        var near = bvh_nodes[current];
        var far = bvh_nodes[current + 1u];
        var t_near = intersect_aabb(near, ray.origin, inv_dir);
        var t_far = intersect_aabb(far, ray.origin, inv_dir);
        if t_near > t_far {
            let tmp_node = near;
            near = far;
            far = tmp_node;
            let tmp_t = t_near;
            t_near = t_far;
            t_far = tmp_t;
        }
        // Leaves are intersected right away, near before far, as obvhs does.
        var go_near = t_near < ray.tmax;
        if go_near && near.count != 0u {
            if intersect_leaf(near, &ray, &hit, any_hit) {
                return hit;
            }
            go_near = false;
        }
        var go_far = t_far < ray.tmax;
        if go_far && far.count != 0u {
            if intersect_leaf(far, &ray, &hit, any_hit) {
                return hit;
            }
            go_far = false;
        }
        if go_near && go_far {
            if stack_len == BVH_STACK_SIZE {
                atomicAdd(&status.stack_overflows, 1u);
                break;
            }
            stack[stack_len] = far.first;
            stack_len += 1u;
            current = near.first;
        } else if go_near {
            current = near.first;
        } else if go_far {
            current = far.first;
        } else {
            if stack_len == 0u {
                break;
            }
            stack_len -= 1u;
            current = stack[stack_len];
        }
    }
    return hit;
}

