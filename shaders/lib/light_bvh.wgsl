// The light BVH (Conty Estevez and Kulla 2018; pbrt-v4's BVHLightSampler): the mirror, operation
// for operation, of crates/restir-scene/src/light_bvh (the host builds the tree and is the
// tests' reference). A light is sampled for a shading point p with normal n (the zero vector:
// any orientation) by walking down from the root, taking each child with probability
// proportional to its importance at (p, n), one fresh uniform per level; its probability is
// the product of those choices, and light_bvh_pmf recomputes it for any light by following
// the light's bit trail. Infinite lights (directional, environment) are sampled beside the
// tree, uniformly, with probability n_inf / (n_inf + 1). The walk can find no light where a
// node's children both have importance 0 at (p, n): the pmf then sums to less than 1 (no
// bias: no light there can reach the point), and the sample says pmf 0.
//
// The leaves' bounds are not stored: they are computed from the light record, with the
// light's power pmf as its power (the tree's powers are relative).
#import types
#import math
#import rng
#import bindings_scene

// How much wider than exact the cones are (restir_scene::light_bvh::bounds::CONE_MARGIN).
const LIGHT_BVH_CONE_MARGIN: f32 = 1e-3;

struct LightBounds {
    lo: vec3<f32>,
    hi: vec3<f32>,
    phi: f32,
    w: vec3<f32>,
    cos_theta_o: f32,
    cos_theta_e: f32,
}

// A light and the probability it was chosen with (pmf 0: none found).
struct LightChoice {
    light: u32,
    pmf: f32,
}

fn light_bvh_safe_sqrt(x: f32) -> f32 {
    return sqrt(max(x, 0.0));
}

// cos(max(0, a - b)) and sin(max(0, a - b)) from the sines and cosines of a and b in [0, pi].
fn light_bvh_cos_sub(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    return select(cos_a * cos_b + sin_a * sin_b, 1.0, cos_a > cos_b);
}

fn light_bvh_sin_sub(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    return select(sin_a * cos_b - cos_a * sin_b, 0.0, cos_a > cos_b);
}

// The bounds of light `index` alone (LightBounds::triangle, ::point, ::spot).
fn light_bvh_leaf(index: u32) -> LightBounds {
    let l = lights[index];
    var b: LightBounds;
    b.phi = l.pmf;
    b.lo = l.position.xyz;
    b.hi = l.position.xyz;
    if l.kind == LIGHT_TRIANGLE {
        let p1 = l.direction.xyz;
        let p2 = l.intensity.xyz;
        b.lo = min(min(b.lo, p1), p2);
        b.hi = max(max(b.hi, p1), p2);
        let c = cross(p1 - l.position.xyz, p2 - l.position.xyz);
        b.w = select(vec3<f32>(0.0), normalize(c), dot(c, c) > 0.0);
        b.cos_theta_o = 1.0;
        b.cos_theta_e = -sin(LIGHT_BVH_CONE_MARGIN);
    } else if l.kind == LIGHT_SPOT {
        let cos_inner = clamp(l.position.w, -1.0, 1.0);
        let theta_inner = acos(cos_inner);
        let theta_outer = max(acos(clamp(l.direction.w, -1.0, 1.0)), theta_inner);
        b.w = l.direction.xyz;
        b.cos_theta_o = cos_inner;
        b.cos_theta_e = cos(theta_outer - theta_inner + LIGHT_BVH_CONE_MARGIN);
    } else {
        b.w = vec3<f32>(0.0, 0.0, 1.0);
        b.cos_theta_o = -1.0;
        b.cos_theta_e = 0.0;
    }
    return b;
}

// The bounds below child reference `c`.
fn light_bvh_child(c: u32) -> LightBounds {
    if (c & LIGHT_BVH_LEAF) != 0u {
        return light_bvh_leaf(c & ~LIGHT_BVH_LEAF);
    }
    let node = light_bvh_nodes[c];
    return LightBounds(node.lo, node.hi, node.phi, node.w, node.cos_theta_o, node.cos_theta_e);
}

// An upper bound, up to a constant factor, of what lights within `b` send to p with normal n
// (LightBounds::importance).
fn light_bounds_importance(b: LightBounds, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let pc = 0.5 * (b.lo + b.hi);
    let to_p = p - pc;
    let dist2 = dot(to_p, to_p);
    let diagonal = b.hi - b.lo;
    let d2 = max(dist2, 0.5 * length(diagonal));
    var wi = vec3<f32>(0.0);
    if dist2 > 0.0 {
        wi = to_p / sqrt(dist2);
    }
    let cos_w = dot(b.w, wi);
    let sin_w = light_bvh_safe_sqrt(1.0 - cos_w * cos_w);
    let r2 = 0.25 * dot(diagonal, diagonal);
    var cos_b = -1.0;
    if dist2 >= r2 {
        cos_b = light_bvh_safe_sqrt(1.0 - r2 / dist2);
    }
    let sin_b = light_bvh_safe_sqrt(1.0 - cos_b * cos_b);
    let sin_o = light_bvh_safe_sqrt(1.0 - b.cos_theta_o * b.cos_theta_o);
    let cos_x = light_bvh_cos_sub(sin_w, cos_w, sin_o, b.cos_theta_o);
    let sin_x = light_bvh_sin_sub(sin_w, cos_w, sin_o, b.cos_theta_o);
    let cos_p = light_bvh_cos_sub(sin_x, cos_x, sin_b, cos_b);
    if cos_p <= b.cos_theta_e {
        return 0.0;
    }
    var importance = b.phi * cos_p / d2;
    if any(n != vec3<f32>(0.0)) {
        let cos_i = -dot(n, wi);
        let sin_i = light_bvh_safe_sqrt(1.0 - cos_i * cos_i);
        importance *= light_bvh_cos_sub(sin_i, cos_i, sin_b, cos_b);
    }
    return max(importance, 0.0);
}

// The probabilities of taking each child of node k at (p, n); negative when neither child
// can light the point.
fn light_bvh_split(k: u32, p: vec3<f32>, n: vec3<f32>) -> vec2<f32> {
    let children = light_bvh_nodes[k].children;
    let c0 = light_bounds_importance(light_bvh_child(children.x), p, n);
    let c1 = light_bounds_importance(light_bvh_child(children.y), p, n);
    let sum = c0 + c1;
    return select(vec2<f32>(-1.0), vec2<f32>(c0 / sum, c1 / sum), sum > 0.0);
}

// The probability of sampling an infinite light rather than the tree.
fn light_bvh_infinite_probability() -> f32 {
    let header = light_bvh_lights[0];
    let tree = select(0.0, 1.0, header.x != LIGHT_BVH_NONE);
    return f32(header.y) / (f32(header.y) + tree);
}

// A light for (p, n) and its probability (LightBvh::sample).
fn light_bvh_sample(p: vec3<f32>, n: vec3<f32>, rng: ptr<function, Rng>) -> LightChoice {
    let header = light_bvh_lights[0];
    let root = header.x;
    let n_inf = header.y;
    let p_inf = light_bvh_infinite_probability();
    let u = rng_next_f32(rng);
    if n_inf > 0u && (root == LIGHT_BVH_NONE || u < p_inf) {
        let k = min(u32(u / p_inf * f32(n_inf)), n_inf - 1u);
        return LightChoice(light_bvh_lights[1u + k].x, p_inf / f32(n_inf));
    }
    var none = LightChoice(0u, 0.0);
    if root == LIGHT_BVH_NONE {
        return none;
    }
    var pmf = 1.0 - p_inf;
    var child = root;
    if (root & LIGHT_BVH_LEAF) != 0u {
        if light_bounds_importance(light_bvh_child(root), p, n) > 0.0 {
            return LightChoice(root & ~LIGHT_BVH_LEAF, pmf);
        }
        return none;
    }
    // At most 64 levels: the bit trails' length (the host refuses deeper trees).
    for (var depth = 0u; depth < 64u; depth++) {
        if (child & LIGHT_BVH_LEAF) != 0u {
            return LightChoice(child & ~LIGHT_BVH_LEAF, pmf);
        }
        let split = light_bvh_split(child, p, n);
        if split.x < 0.0 {
            return none;
        }
        let children = light_bvh_nodes[child].children;
        if rng_next_f32(rng) < split.x {
            pmf *= split.x;
            child = children.x;
        } else {
            pmf *= split.y;
            child = children.y;
        }
    }
    return none;
}

// The probability that light_bvh_sample picks `light` at (p, n) (LightBvh::pmf).
fn light_bvh_pmf(p: vec3<f32>, n: vec3<f32>, light: u32) -> f32 {
    let l = lights[light];
    if l.pmf <= 0.0 {
        return 0.0;
    }
    let header = light_bvh_lights[0];
    let p_inf = light_bvh_infinite_probability();
    if l.kind == LIGHT_DIRECTIONAL || l.kind == LIGHT_ENVIRONMENT {
        return p_inf / f32(header.y);
    }
    let root = header.x;
    var pmf = 1.0 - p_inf;
    if (root & LIGHT_BVH_LEAF) != 0u {
        return select(0.0, pmf, light_bounds_importance(light_bvh_child(root), p, n) > 0.0);
    }
    let trail = light_bvh_lights[1u + header.y + light];
    var child = root;
    for (var depth = 0u; depth < 64u; depth++) {
        if (child & LIGHT_BVH_LEAF) != 0u {
            return pmf;
        }
        let split = light_bvh_split(child, p, n);
        if split.x < 0.0 {
            return 0.0;
        }
        let word = select(trail.x, trail.y, depth >= 32u);
        let right = ((word >> (depth & 31u)) & 1u) != 0u;
        let children = light_bvh_nodes[child].children;
        if right {
            pmf *= split.y;
            child = children.y;
        } else {
            pmf *= split.x;
            child = children.x;
        }
    }
    return 0.0;
}
