// nee: the baseline estimator, as Mitsuba 3's `direct` integrator: per pixel per iteration one
// light sample from the source pdf p_l(y) = pmf(light) * (1/area or 1) with
// a shadow ray, and one BSDF-sampled ray (pdf p_b, brdf.wgsl's mixture), combined by the balance heuristic
// in the area measure: radiance = Le_seen + f Le G V / p_l * p_l / (p_l + p_b_area)
// + f Le cos / p_b * p_b / (p_b + p_l_solid_angle) for a BSDF ray that hits an emitter's front.
// Punctual lights have no p_b: their weight is 1. The pmf is the light sampler's
// (light_sampler.wgsl: power-proportional, or the light BVH's for the surface). `--nee-strategy light|bsdf` takes one half
// alone with weight 1 (FLAG_NEE_LIGHT_ONLY, FLAG_NEE_BSDF_ONLY).
//
// Reads: the scene, surfaces, radiance[pixel] (the emission seen). Writes: radiance[pixel]
// (this iteration's estimate).
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import math
#import rng
#import bindings_scene
#import bindings_frame
#import lights
#import shading
#import bsdf_sampling
#import brdf

const STREAM_NEE: u32 = 1u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let s = load_surface(index);
    var result = radiance[index].xyz;
    if s.hit != 0u && frame.light_count > 0u {
        var rng = rng_for_pixel(pixel_key(p), frame.iteration, frame.seed, STREAM_NEE);
        let ctx = LightContext(s.position, s.geometric_normal);
        let choice = sample_light(ctx, &rng);
        let light = choice.light;
        let u = rng_next_f32(&rng);
        let v = rng_next_f32(&rng);
        let lp = light_point(light, u, v);
        let c = contribution_at(s, light, lp);
        let pdf = light_source_pdf(choice.pmf, lp);
        let p_b = bsdf_pdf_of_light_point(s, lp, c.wi, c.distance);
        let light_weight = nee_light_weight(pdf, p_b);
        if pdf > 0.0 && light_weight > 0.0 && any(c.value > vec3<f32>(0.0)) && visible(s, c) {
            result += c.value * (light_weight / pdf);
        }
        let m = surface_material(s);
        let wo = view_direction(s);
        let wi = bsdf_sample(m, s.normal, wo, rng_next_f32(&rng), rng_next_f32(&rng));
        let bsdf_taken = (SPEC_FLAGS & FLAG_NEE_LIGHT_ONLY) == 0u;
        if bsdf_taken && dot(wi, s.geometric_normal) > 0.0 && dot(wi, s.normal) > 0.0 {
            let origin = offset_ray_origin(s.position, s.geometric_normal);
            let e = find_emitter(ctx, Ray(origin, wi, 0.0, F32_MAX));
            if e.found {
                let p_b = bsdf_pdf(m, s.normal, wo, wi);
                let bsdf_weight = nee_bsdf_weight(p_b, e.light_pdf_solid_angle);
                if is_lambert(m) {
                    // f cos / p_b = albedo for the Lambert lobe.
                    result += s.albedo * e.radiance * bsdf_weight;
                } else {
                    let f_cos = brdf_eval(m, s.normal, wo, wi) * dot(s.normal, wi);
                    result += f_cos * e.radiance * (bsdf_weight / p_b);
                }
            }
        }
    }
    radiance[index] = vec4<f32>(result, 1.0);
}
