// Ray queries: closest hit and occlusion, counted in the status buffer. The traversal is the
// scene's BVH layout's (`traverse` of bvh2.wgsl or cwbvh.wgsl): the composer resolves
// `#import bvh_layout` to the module of the pipeline's specialization.
#import ray
#import bvh_layout
#import bindings_frame

fn trace_closest(ray: Ray) -> Hit {
    atomicAdd(&status.closest_rays, 1u);
    return traverse(ray, false);
}

// True when something blocks the ray within [tmin, tmax].
fn trace_occluded(ray: Ray) -> bool {
    atomicAdd(&status.shadow_rays, 1u);
    return traverse(ray, true).triangle != NO_HIT;
}
