// The integrand of direct lighting at a G-buffer surface: f * Le * G, its luminance (the
// target function p_hat of every resampling pass) and the visibility term V.
#import types
#import math
#import brdf
#import lights
#import bvh

struct Contribution {
    value: vec3<f32>,   // f * Le * G (unshadowed), 0 where the light is below either normal
    wi: vec3<f32>,
    distance: f32,
}

// f * Le * G at surface `s` for light `light_index` sampled with (u, v).
fn unshadowed_contribution(s: Surface, light_index: u32, u: f32, v: f32) -> Contribution {
    if s.hit == 0u || light_index == NO_LIGHT {
        var c: Contribution;
        c.value = vec3<f32>(0.0);
        return c;
    }
    return contribution_at(s, light_index, light_point(light_index, u, v));
}

// f * Le * G at surface `s` for the point `lp` of light `light_index` (a light sample rebuilt
// once and evaluated at several surfaces, as the reuse passes do).
fn contribution_at(s: Surface, light_index: u32, lp: LightPoint) -> Contribution {
    return contribution_towards(s, vec3<f32>(0.0), light_index, lp);
}

// contribution_at for light leaving `s` towards `wo` (the zero vector: towards the camera,
// as for a G-buffer surface); the path tracer's vertices give their own.
fn contribution_towards(s: Surface, wo: vec3<f32>, light_index: u32, lp: LightPoint) -> Contribution {
    var c: Contribution;
    c.value = vec3<f32>(0.0);
    if s.hit == 0u || light_index == NO_LIGHT {
        return c;
    }
    let inc = incident_from(light_index, lp, s.position);
    c.wi = inc.wi;
    c.distance = inc.distance;
    let cos_s = dot(s.normal, inc.wi);
    let cos_g = dot(s.geometric_normal, inc.wi);
    if cos_s > 0.0 && cos_g > 0.0 {
        // metal_spec == 0: metallic 0 and specularFactor 0, pure Lambert (the bundled scenes),
        // tested before anything is unpacked: the reuse passes evaluate this many times.
        var f = s.albedo * INV_PI;
        if scene_has_glossy() && s.metal_spec != 0u {
            let towards = select(wo, view_direction(s), all(wo == vec3<f32>(0.0)));
            f = brdf_eval(surface_material(s), s.normal, towards, inc.wi);
        }
        c.value = f * inc.radiance * cos_s;
    }
    return c;
}

// The unshadowed target function p_hat_s(y) = luminance(f * Le * G).
fn target_pdf(s: Surface, light_index: u32, u: f32, v: f32) -> f32 {
    return luminance(unshadowed_contribution(s, light_index, u, v).value);
}

// V: true when nothing lies between the surface and the light point.
fn visible(s: Surface, wi: vec3<f32>, distance: f32) -> bool {
    let origin = offset_ray_origin(s.position, s.geometric_normal);
    // The shadow ray ends just short of the light's surface so that it cannot hit the light.
    let tmax = select(distance * (1.0 - 1e-4), F32_MAX, distance >= F32_MAX);
    return !trace_occluded(Ray(origin, wi, 0.0, tmax));
}

// p_hat_s at the point `lp` of light `light_index`.
fn target_pdf_at(s: Surface, light_index: u32, lp: LightPoint) -> f32 {
    return luminance(contribution_at(s, light_index, lp).value);
}

// The target function including visibility, p_hat_s(y) V_s(y), at the point `lp` of light
// `light_index`: what the unbiased reuse modes weigh with. Traces a shadow ray only when the
// unshadowed target is positive.
fn target_pdf_visible_at(s: Surface, light_index: u32, lp: LightPoint) -> f32 {
    let c = contribution_at(s, light_index, lp);
    let p = luminance(c.value);
    if p > 0.0 && visible(s, c.wi, c.distance) {
        return p;
    }
    return 0.0;
}
