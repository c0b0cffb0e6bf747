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
    // Where a shadow ray towards the light point ends: an emissive triangle's point moved off
    // its surface along its front normal (towards the shaded surface, which the front faces
    // wherever value > 0), a punctual light's position; unused for directional lights and the
    // environment (distance F32_MAX).
    shadow_end: vec3<f32>,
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
    c.shadow_end = select(offset_ray_origin(lp.position, lp.normal), lp.position, lp.is_delta);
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

// The shadow ray from surface `s` to the light point of `c`: the segment between the two
// points, each moved off its own surface along its own normal (pbrt-v4's SpawnRayTo), so that
// neither the surface nor the light itself can occlude it, at any distance and any |p|. (A
// ray from the offset origin that ends at a fraction of the distance short of the unmoved
// light point ends behind the light wherever the origin's offset, 256 ulps of |p|, exceeds
// that fraction: short rays far from the origin, which then saw the light as an occluder.)
// Directional lights and the environment: an unbounded ray along wi.
fn shadow_ray(s: Surface, c: Contribution) -> Ray {
    let origin = offset_ray_origin(s.position, s.geometric_normal);
    if c.distance >= F32_MAX {
        return Ray(origin, c.wi, 0.0, F32_MAX);
    }
    if (SPEC_FLAGS & FLAG_PLANT_SHORT_SHADOW_RAYS) != 0u {
        return Ray(origin, c.wi, 0.0, c.distance * (1.0 - 1e-4));
    }
    let d = c.shadow_end - origin;
    let length_d = length(d);
    // Ends that meet (a light point on the offset origin): an empty segment, nothing between.
    return Ray(origin, select(c.wi, d / length_d, length_d > 0.0), 0.0, length_d);
}

// V: true when nothing lies between the surface and the light point of `c`.
fn visible(s: Surface, c: Contribution) -> bool {
    return !trace_occluded(shadow_ray(s, c));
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
    if p > 0.0 && visible(s, c) {
        return p;
    }
    return 0.0;
}
