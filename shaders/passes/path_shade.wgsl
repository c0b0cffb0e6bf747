// path_shade: path vertex b + 2 of every path queued for bounce b (bounce_uniforms.pass_index;
// the camera's hit is vertex 1), as a path tracer with next-event estimation and MIS
// (docs/ESTIMATORS.md, "Paths"). With T the path's throughput and p_b the BSDF pdf of the ray
// that reached the vertex (0 for the ray from vertex 1, whose direct light is the method's):
// - emission found (an emitter's front face, or the environment where the ray escapes):
//   T Le p_b / (p_b + p_l), p_l the light-sampling pdf of that point in solid angle;
// - while vertex <= max_depth: a light sample y (the light sampler's, as nee) queues the shadow ray
//   of T f Le G / p_l(y) x p_l / (p_l + p_b(y)) (areas), and a BSDF sample extends the path,
//   T *= f cos / p_b; from vertex rr_start on it survives with probability
//   q = min(1, max(T)) and T /= q (Russian roulette, unbiased).
// The light sampler's context at a vertex is its ray origin with no normal (a path keeps no
// normal between passes): the same for its light sample and for the pdf of what its BSDF
// ray hits at the next vertex.
//
// Reads: paths_in[0 .. path_counts[2b]], the scene. Writes: radiance[pixel] (adds),
// shadow_rays and path_counts[2b + 1], paths_out and path_counts[2b + 2].
// Dispatch: one invocation per tile pixel; those past the queue's count return at once.
#import types
#import math
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_path
#import lights
#import shading
#import bsdf_sampling
#import hit_surface
#import path

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) local: u32,
) {
    let slot = queue_slot(wg, groups, local);
    let b = bounce_uniforms.pass_index;
    if slot >= atomicLoad(&path_counts[2u * b]) {
        return;
    }
    let state = paths_in[slot];
    let vertex = b + 2u;
    let ray = Ray(state.origin, state.direction, 0.0, F32_MAX);
    var result = vec3<f32>(0.0);
    if state.hit_triangle == NO_HIT {
        let env = environment_seen(ray.direction);
        if state.pdf > 0.0 && env.found {
            result = state.throughput * env.radiance * nee_bsdf_weight(state.pdf, env.light_pdf_solid_angle);
        }
        radiance[state.pixel] += vec4<f32>(result, 0.0);
        return;
    }
    let hit = Hit(state.hit_triangle, state.hit_t, vec2<f32>(state.hit_u, state.hit_v));
    // A zero spread: the finest texture level (the path's cone is not tracked).
    let h = hit_surface(ray, hit, 0.0);
    if state.pdf > 0.0 && any(h.emission > vec3<f32>(0.0)) {
        // Only the light pdf: the emission itself is the hit surface's (its texture filtered).
        let l = triangle_light_at_hit(LightContext(state.origin, vec3<f32>(0.0)), ray, hit);
        let p_l = select(0.0, l.pdf_solid_angle, l.light != NO_LIGHT && frame.light_count > 0u);
        result += state.throughput * h.emission * nee_bsdf_weight(state.pdf, p_l);
    }
    if vertex > frame.max_depth {
        radiance[state.pixel] += vec4<f32>(result, 0.0);
        return;
    }
    let s = h.s;
    let wo = -ray.direction;
    var rng = path_rng(state.pixel, 1u + b);
    var sr: ShadowRay;
    sr.origin = offset_ray_origin(s.position, s.geometric_normal);
    if frame.light_count > 0u {
        let choice = sample_light(LightContext(sr.origin, vec3<f32>(0.0)), &rng);
        let light = choice.light;
        let u = rng_next_f32(&rng);
        let v = rng_next_f32(&rng);
        let lp = light_point(light, u, v);
        let c = contribution_towards(s, wo, light, lp);
        let pdf = light_source_pdf(choice.pmf, lp);
        let p_b = bsdf_pdf_of_light_point_towards(s, wo, lp, c.wi, c.distance);
        let weight = nee_light_weight(pdf, p_b);
        if pdf > 0.0 && weight > 0.0 && any(c.value > vec3<f32>(0.0)) {
            // As `visible`: the segment between the vertex and the light, both ends offset.
            let ray = shadow_ray(s, c);
            sr.pixel = state.pixel;
            sr.origin = ray.origin;
            sr.direction = ray.direction;
            sr.distance = ray.tmax;
            sr.contribution = state.throughput * c.value * (weight / pdf);
            let k = atomicAdd(&path_counts[2u * b + 1u], 1u);
            shadow_rays[k] = sr;
        }
    }
    let sc = scatter(s, wo, rng_next_f32(&rng), rng_next_f32(&rng));
    let roulette = rng_next_f32(&rng);
    if any(sc.weight > vec3<f32>(0.0)) {
        var t = state.throughput * sc.weight;
        var alive = true;
        if vertex >= frame.rr_start {
            let q = min(max(t.x, max(t.y, t.z)), 1.0);
            alive = roulette < q;
            if (SPEC_FLAGS & FLAG_PLANT_RR_BIAS) == 0u {
                t /= q;
            }
        }
        if alive {
            var next: PathState;
            next.origin = sr.origin;
            next.pixel = state.pixel;
            next.direction = sc.direction;
            next.pdf = sc.pdf;
            next.throughput = t;
            next.hit_triangle = NO_HIT;
            queue_path(b + 1u, next);
        }
    }
    radiance[state.pixel] += vec4<f32>(result, 0.0);
}
