// Closest-hit and any-hit queries with the device's hardware ray queries (BvhLayout::Hw,
// VK_KHR_ray_query): the same `traverse` as bvh2.wgsl and cwbvh.wgsl, over a one-instance TLAS
// of one BLAS that holds the scene's triangles in world space, in GPU order, so that a
// committed primitive index is the renderer's triangle index. The composer puts
// `enable wgpu_ray_query;` first in every module of this layout.
//
// Alpha: in a scene without alpha-masked materials every ray is FORCE_OPAQUE (the hardware
// commits hits itself). In one with them the geometry is non-opaque and each candidate
// triangle is confirmed in the proceed loop only where alpha_opaque (material.wgsl) passes,
// the test the software traversals make (triangles of opaque materials pass at once).
// Shadow rays (any_hit) end at the first confirmed hit.
#import types
#import math
#import ray
#import bindings_scene
#import bindings_frame
#import material

@group(0) @binding(15) var scene_tlas: acceleration_structure;

fn traverse(ray_in: Ray, any_hit: bool) -> Hit {
    var flags = 0u;
    if any_hit {
        flags |= RAY_FLAG_TERMINATE_ON_FIRST_HIT;
    }
    if !scene_has_alpha_test() {
        flags |= RAY_FLAG_FORCE_OPAQUE;
    }
    var rq: ray_query;
    rayQueryInitialize(
        &rq,
        scene_tlas,
        RayDesc(flags, 0xFFu, ray_in.tmin, ray_in.tmax, ray_in.origin, ray_in.direction),
    );
    while rayQueryProceed(&rq) {
        if scene_has_alpha_test() {
            let candidate = rayQueryGetCandidateIntersection(&rq);
            if candidate.kind == RAY_QUERY_INTERSECTION_TRIANGLE
                && alpha_opaque(candidate.primitive_index, candidate.barycentrics) {
                rayQueryConfirmIntersection(&rq);
            }
        }
    }
    let committed = rayQueryGetCommittedIntersection(&rq);
    if committed.kind == RAY_QUERY_INTERSECTION_TRIANGLE {
        return Hit(committed.primitive_index, committed.t, committed.barycentrics);
    }
    return Hit(NO_HIT, ray_in.tmax, vec2<f32>(0.0));
}
