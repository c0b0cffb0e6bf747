// Closest-hit and any-hit traversal of a compressed wide BVH8 (BvhLayout::Cwbvh; Ylitie,
// Karras and Laine 2017, "Efficient incoherent ray traversal on GPUs through compressed wide
// BVHs"), in the order of obvhs' `traverse!` macro so that the traversal test can demand
// identical hits.
//
// A node holds eight children whose boxes are quantised to 8 bits on a grid (origin, power-of-
// two cell size per axis). Traversal keeps two groups, each a base index and a bit mask:
// - the node group: bits 24-31 are the hit inner children, ordered by the ray's octant so that
//   the highest bit is the nearest child; bits 0-7 are the node's inner-child mask, which ranks
//   a hit child among its siblings (children are stored contiguously from `child_base`);
// - the triangle group: bits 0-23 are the triangles of the hit leaves, offsets from
//   `primitive_base`.
// The stack holds node groups with children left to visit: at most one per level. A push
// beyond it counts in status.stack_overflows; the host turns any count into an error.
#import types
#import math
#import ray
#import bindings_scene
#import bindings_frame

// obvhs' safe_inverse (a component within f32::EPSILON of zero becomes +-1/EPSILON), with the
// sign of the ray's octant, so that the box test below orders each slab's planes the same way
// as the inverse's sign.
fn cwbvh_inverse(x: f32) -> f32 {
    if abs(x) <= 1.1920929e-7 {
        return select(8388608.0, -8388608.0, x < 0.0);
    }
    return 1.0 / x;
}

// The 4 bytes of a word as floats.
fn cwbvh_bytes(w: u32) -> vec4<f32> {
    return vec4<f32>((vec4<u32>(w) >> vec4<u32>(0u, 8u, 16u, 24u)) & vec4<u32>(0xffu));
}

// Hit children of `node` as obvhs' CwBvhNode::intersect_ray encodes them: inner children in
// bits 24-31 by traversal priority, leaf triangles (unary counts) in bits 0-23.
fn cwbvh_intersect_node(
    node: CwbvhNode,
    origin: vec3<f32>,
    inv_dir: vec3<f32>,
    negative: vec3<bool>,
    tmax: f32,
    oct_inv4: u32,
) -> u32 {
    let e = node.exponents_imask;
    let extent = vec3<f32>(
        bitcast<f32>((e & 0xffu) << 23u),
        bitcast<f32>(((e >> 8u) & 0xffu) << 23u),
        bitcast<f32>(((e >> 16u) & 0xffu) << 23u),
    );
    let scale = extent * inv_dir;
    let offset = (node.origin - origin) * inv_dir;

    // Per child byte: its traversal priority (inner) or triangle offset (leaf), and a 1 (inner)
    // or its unary triangle count (leaf) to shift by it. obvhs' get_child_and_index_bits, a
    // 32-bit half at a time (no term crosses a byte).
    let child_meta = node.child_meta;
    let is_inner = (child_meta & (child_meta << vec2<u32>(1u))) & vec2<u32>(0x10101010u);
    let inner_mask = (is_inner >> vec2<u32>(4u)) * 0xffu;
    let bit_index = (child_meta ^ (vec2<u32>(oct_inv4) & inner_mask)) & vec2<u32>(0x1f1f1f1fu);
    let child_bits = (child_meta >> vec2<u32>(5u)) & vec2<u32>(0x07070707u);

    // Near and far planes per axis: min before max along a positive direction.
    let x = select(node.x, node.x.zwxy, negative.x);
    let y = select(node.y, node.y.zwxy, negative.y);
    let z = select(node.z, node.z.zwxy, negative.z);
    let shifts = vec4<u32>(0u, 8u, 16u, 24u);
    var hit_mask = 0u;
    for (var h = 0u; h < 2u; h++) {
        let tx0 = cwbvh_bytes(x[h]) * scale.x + offset.x;
        let tx1 = cwbvh_bytes(x[2u + h]) * scale.x + offset.x;
        let ty0 = cwbvh_bytes(y[h]) * scale.y + offset.y;
        let ty1 = cwbvh_bytes(y[2u + h]) * scale.y + offset.y;
        let tz0 = cwbvh_bytes(z[h]) * scale.z + offset.z;
        let tz1 = cwbvh_bytes(z[2u + h]) * scale.z + offset.z;
        // obvhs clamps the entry at 1e-4 (its EPSILON), not at the ray's tmin.
        let t_enter = max(max(tx0, ty0), max(tz0, vec4<f32>(0.0001)));
        let t_exit = min(min(tx1, ty1), min(tz1, vec4<f32>(tmax)));
        let bits = (vec4<u32>(child_bits[h]) >> shifts) & vec4<u32>(0xffu);
        let index = (vec4<u32>(bit_index[h]) >> shifts) & vec4<u32>(0xffu);
        let hits = select(vec4<u32>(0u), bits << index, t_enter <= t_exit);
        hit_mask |= hits.x | hits.y | hits.z | hits.w;
    }
    return hit_mask;
}

// Closest hit when `any_hit` is false; stops at the first hit when it is true.
fn traverse(ray_in: Ray, any_hit: bool) -> Hit {
    var ray = ray_in;
    var hit = Hit(NO_HIT, ray.tmax, vec2<f32>(0.0));
    let inv_dir = vec3<f32>(
        cwbvh_inverse(ray.direction.x),
        cwbvh_inverse(ray.direction.y),
        cwbvh_inverse(ray.direction.z),
    );
    let negative = ray.direction < vec3<f32>(0.0);
    // The octant's children order, 3 bits repeated in every byte (obvhs' ray_get_octant_inv4).
    let oct_inv4 = select(0x04040404u, 0u, negative.x)
        | select(0x02020202u, 0u, negative.y)
        | select(0x01010101u, 0u, negative.z);

    // In private memory: measured against an array per invocation in workgroup memory
    // (indexed by local_invocation_index) on lavapipe, 512 x 512 rays on the stage, private
    // gave 3.35 / 1.52 / 2.23 Mrays/s (primary / shadow / incoherent), workgroup 3.35 /
    // 1.45 / 2.10.
    var stack: array<vec2<u32>, CWBVH_STACK_SIZE>;
    var stack_len = 0u;
    // The root: node 0, as the only (inner, highest-priority) child of a virtual group.
    var nodes = vec2<u32>(0u, 0x80000000u);
    var triangles_left = vec2<u32>(0u, 0u);
    loop {
        while triangles_left.y != 0u {
            let local = firstLeadingBit(triangles_left.y);
            triangles_left.y &= ~(1u << local);
            let index = triangles_left.x + local;
            var bary: vec2<f32>;
            let t = intersect_triangle_at(index, ray, &bary);
            if t < ray.tmax {
                if scene_has_alpha_test() && !alpha_opaque(index, bary) {
                    continue;
                }
                ray.tmax = t;
                hit = Hit(index, t, bary);
                if any_hit {
                    return hit;
                }
            }
        }
        if (nodes.y & 0xff000000u) != 0u {
            let hits = nodes.y;
            let child_bit = firstLeadingBit(hits);
            nodes.y &= ~(1u << child_bit);
            if (nodes.y & 0xff000000u) != 0u {
                if stack_len == CWBVH_STACK_SIZE {
                    atomicAdd(&status.stack_overflows, 1u);
                    break;
                }
                stack[stack_len] = nodes;
                stack_len += 1u;
            }
            let slot = (child_bit - 24u) ^ (oct_inv4 & 0xffu);
            let sibling_rank = countOneBits(hits & ~(0xffffffffu << slot));
            let node = cwbvh_nodes[nodes.x + sibling_rank];
            let hit_mask =
                cwbvh_intersect_node(node, ray.origin, inv_dir, negative, ray.tmax, oct_inv4);
            nodes = vec2<u32>(node.child_base, (hit_mask & 0xff000000u) | (node.exponents_imask >> 24u));
            triangles_left = vec2<u32>(node.primitive_base, hit_mask & 0x00ffffffu);
        } else {
            nodes = vec2<u32>(0u, 0u);
        }
        if triangles_left.y == 0u && (nodes.y & 0xff000000u) == 0u {
            if stack_len == 0u {
                break;
            }
            stack_len -= 1u;
            nodes = stack[stack_len];
        }
    }
    return hit;
}
