// What a BSDF-sampled ray finds (brdf.wgsl samples the direction): the emitter a ray hits,
// with the light-sampling pdf of that point converted to solid angle for MIS, and the BSDF
// pdf of a light point (docs/ESTIMATORS.md, "BSDF samples").
#import types
#import math
#import bindings_scene
#import bvh
#import lights
#import brdf

// The weight of next-event estimation's light sample, of light-sampling pdf p_l and BSDF pdf
// p_b (0 for a punctual light), under the strategy compiled in (`NeeStrategy`): the balance
// heuristic against the BSDF sample, 1 when the light sample is taken alone, 0 when only the
// BSDF sample is (then no shadow ray is traced: callers skip a zero weight).
fn nee_light_weight(p_l: f32, p_b: f32) -> f32 {
    if (SPEC_FLAGS & FLAG_NEE_BSDF_ONLY) != 0u {
        return 0.0;
    }
    if (SPEC_FLAGS & FLAG_NEE_LIGHT_ONLY) != 0u {
        return 1.0;
    }
    return p_l / (p_l + p_b);
}

// The weight of the emission a BSDF sample of pdf p_b finds, of light-sampling pdf p_l in
// solid angle: the balance heuristic, 1 alone, 0 when only the light sample is taken.
fn nee_bsdf_weight(p_b: f32, p_l: f32) -> f32 {
    if (SPEC_FLAGS & FLAG_NEE_LIGHT_ONLY) != 0u {
        return 0.0;
    }
    if (SPEC_FLAGS & FLAG_NEE_BSDF_ONLY) != 0u {
        return 1.0;
    }
    return p_b / (p_b + p_l);
}

// The light sample (light, u, v) a ray found, the radiance it emits towards the ray, and the
// pdf of sampling that point by light sampling, in solid angle at the ray's origin, with the
// light's pmf there.
struct EmitterHit {
    found: bool,
    light: u32,
    u: f32,
    v: f32,
    radiance: vec3<f32>,
    light_pdf_solid_angle: f32,
    light_pmf: f32,
}

// Traces `ray` to its closest hit; `found` when that is the front face of a sampled emitter,
// or the environment where the ray escapes. `ctx` is the light sampler's context of the
// ray's origin: where the light pdf is evaluated.
fn find_emitter(ctx: LightContext, ray: Ray) -> EmitterHit {
    return emitter_at_hit(ctx, ray, trace_closest(ray));
}

// What `ray` finds at `hit`: `found` when it is the front face of a sampled emitter.
fn emitter_at_hit(ctx: LightContext, ray: Ray, hit: Hit) -> EmitterHit {
    var e: EmitterHit;
    e.found = false;
    if hit.triangle == NO_HIT {
        // The ray escapes: the environment, if any. A direction light sampling never picks
        // (a black texel) is no light sample: its (u, v) would rebuild another direction.
        let env = environment_seen(ray.direction);
        if env.found && frame.light_count > 0u && env.light_pdf_solid_angle > 0.0 {
            e.found = true;
            e.light = frame.environment_light;
            e.u = env.u;
            e.v = env.v;
            e.radiance = env.radiance;
            e.light_pdf_solid_angle = env.light_pdf_solid_angle;
            e.light_pmf = infinite_light_pmf(frame.environment_light);
        }
        return e;
    }
    let l = triangle_light_at_hit(ctx, ray, hit);
    if l.light == NO_LIGHT {
        return e;
    }
    // (u, v) that uniform_triangle_barycentrics maps to the hit's barycentrics.
    let b0 = 1.0 - hit.barycentrics.x - hit.barycentrics.y;
    let su = 1.0 - b0;
    e.u = su * su;
    e.v = select(0.0, hit.barycentrics.x / su, su > 0.0);
    e.light = l.light;
    e.radiance = triangle_emission(hit.triangle, vec3<f32>(b0, hit.barycentrics.x, hit.barycentrics.y));
    e.light_pdf_solid_angle = l.pdf_solid_angle;
    e.light_pmf = l.pmf;
    e.found = true;
    return e;
}

// The light a ray sees at triangle hit `hit`: its light-table index (NO_LIGHT unless the hit
// is the front face of a sampled emitter) and the light-sampling pdf of the hit point in
// solid angle at the ray's origin, whose light-sampling context is `ctx`.
struct TriangleLightHit {
    light: u32,
    pdf_solid_angle: f32,
    pmf: f32,
}

fn triangle_light_at_hit(ctx: LightContext, ray: Ray, hit: Hit) -> TriangleLightHit {
    var l = TriangleLightHit(NO_LIGHT, 0.0, 0.0);
    let light = bitcast<u32>(triangle_attributes[hit.triangle].uv2.z);
    if light == NO_LIGHT {
        return l;
    }
    let tri = triangles[hit.triangle];
    let c = cross(tri.p1.xyz - tri.p0.xyz, tri.p2.xyz - tri.p0.xyz);
    let len = length(c);
    let cos_light = -dot(c / len, ray.direction);
    if cos_light <= 0.0 {
        return l;
    }
    l.pmf = light_pmf(ctx, light);
    let area_pdf = l.pmf * 2.0 / len;
    l.light = light;
    l.pdf_solid_angle = area_pdf * hit.t * hit.t / cos_light;
    return l;
}

// The BSDF-sampling pdf of light point `lp` seen from `s` along `wi` at `distance`, in the
// light sample's measure (area; 0 for punctual lights, which a BSDF sample cannot hit).
fn bsdf_pdf_of_light_point(s: Surface, lp: LightPoint, wi: vec3<f32>, distance: f32) -> f32 {
    return bsdf_pdf_of_light_point_towards(s, view_direction(s), lp, wi, distance);
}

// The same for light leaving `s` towards `wo`.
fn bsdf_pdf_of_light_point_towards(s: Surface, wo: vec3<f32>, lp: LightPoint, wi: vec3<f32>, distance: f32) -> f32 {
    if (scene_has_punctual() || scene_has_directional()) && lp.is_delta {
        return 0.0;
    }
    let pdf = bsdf_pdf(surface_material(s), s.normal, wo, wi);
    if scene_has_environment() && lp.is_directional {
        // The environment: its samples are directions, measured in solid angle.
        return pdf;
    }
    let cos_light = max(dot(lp.normal, -wi), 0.0);
    return pdf * cos_light / max(distance * distance, 1e-12);
}
