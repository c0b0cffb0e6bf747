// Light sampling: light_sampler.wgsl picks a light, a point on an emissive triangle is
// uniform in area. A light sample is (light index, u, v); `light_point`
// rebuilds the point from it deterministically, so reservoirs store only those three numbers.
#import types
#import math
#import bindings_scene
#import texture
#import material
#import environment
#import bindings_frame
#import light_sampler

// Uniform point on a triangle from two uniforms: barycentric weights of (p0, p1, p2).
fn uniform_triangle_barycentrics(u: f32, v: f32) -> vec3<f32> {
    let su = sqrt(u);
    let b0 = 1.0 - su;
    let b1 = v * su;
    return vec3<f32>(b0, b1, 1.0 - b0 - b1);
}

// A point on a light, as the shading code needs it.
struct LightPoint {
    position: vec3<f32>,    // point on the light (point/spot/triangle)
    is_delta: bool,         // punctual: no area measure
    normal: vec3<f32>,      // emissive triangle: front-facing geometric normal; directional
                            // and environment: the direction of travel
    is_directional: bool,   // directional or environment: from -normal, unbounded distance
    emission: vec3<f32>,    // triangle: Le at the point; point/spot: intensity; directional:
                            // irradiance; environment: radiance
    area_pdf: f32,          // 1/area for a triangle, 1 for punctual lights, the map's
                            // solid-angle pdf for the environment (measure of the sample)
}

fn triangle_emission(tri_index: u32, bary: vec3<f32>) -> vec3<f32> {
    let tri = triangles[tri_index];
    let material = materials[bitcast<u32>(tri.p0.w)];
    var le = material.emission.rgb;
    let slot = material.emissive_texture;
    if scene_has_textures() && slot_texture(slot) != NO_TEXTURE {
        le *= sample_texture(slot_texture(slot), slot_uv(slot, tri_index, bary)).rgb;
    }
    return le;
}

fn light_point(light_index: u32, u: f32, v: f32) -> LightPoint {
    let light = lights[light_index];
    var lp: LightPoint;
    lp.is_delta = light.kind != LIGHT_TRIANGLE;
    lp.is_directional = light.kind == LIGHT_DIRECTIONAL;
    lp.area_pdf = 1.0;
    lp.emission = light.intensity.rgb;
    lp.position = light.position.xyz;
    lp.normal = light.direction.xyz;
    if scene_has_environment() && light.kind == LIGHT_ENVIRONMENT {
        let e = environment_sample(light, u, v);
        lp.is_delta = false;
        lp.is_directional = true;
        lp.normal = -e.direction;
        lp.emission = e.radiance;
        // A sample at a pole has pdf 0 and no radiance: any positive measure keeps it out.
        lp.area_pdf = select(1.0, e.pdf, e.pdf > 0.0);
        return lp;
    }
    if light.kind == LIGHT_TRIANGLE {
        // The record's copies of the triangle's vertices and emission (the same values as
        // triangles[light.triangle] and its material's).
        let p0 = light.position.xyz;
        let p1 = light.direction.xyz;
        let p2 = light.intensity.xyz;
        let b = uniform_triangle_barycentrics(u, v);
        lp.position = b.x * p0 + b.y * p1 + b.z * p2;
        let c = cross(p1 - p0, p2 - p0);
        let len = length(c);
        lp.normal = c / len;
        lp.area_pdf = 2.0 / len;
        var le = vec3<f32>(light.position.w, light.direction.w, light.intensity.w);
        if scene_has_textures() && light.emissive_texture != NO_TEXTURE {
            // The material's slot: its UV set and transform.
            let slot = materials[bitcast<u32>(triangles[light.triangle].p0.w)].emissive_texture;
            le *= sample_texture(light.emissive_texture, slot_uv(slot, light.triangle, b)).rgb;
        }
        lp.emission = le;
    }
    return lp;
}

// The kind of a light point as a light tile stores it (position.w): 0 a triangle, 1 a point
// or spot light, 2 a directional light, 3 the environment.
fn tile_point_kind(lp: LightPoint) -> f32 {
    if lp.is_directional {
        return select(3.0, 2.0, lp.is_delta);
    }
    return select(0.0, 1.0, lp.is_delta);
}

// The light point a light tile stored.
fn tile_light_point(t: LightTileSample) -> LightPoint {
    var lp: LightPoint;
    lp.position = t.position.xyz;
    lp.is_delta = t.position.w == 1.0 || t.position.w == 2.0;
    lp.normal = t.normal.xyz;
    lp.is_directional = t.position.w >= 2.0;
    lp.emission = t.emission.rgb;
    lp.area_pdf = t.normal.w;
    return lp;
}

// Source pdf of a light sample in its measure: pmf x (1/area or 1).
fn light_source_pdf(pmf: f32, lp: LightPoint) -> f32 {
    return pmf * lp.area_pdf;
}

// Spot falloff of KHR_lights_punctual: t = clamp((cos - cos_outer) / (cos_inner - cos_outer)), t^2.
fn spot_falloff(light: Light, dir_from_light: vec3<f32>) -> f32 {
    let cos_theta = dot(light.direction.xyz, dir_from_light);
    let cos_inner = light.position.w;
    let cos_outer = light.direction.w;
    let t = clamp((cos_theta - cos_outer) / max(cos_inner - cos_outer, 1e-4), 0.0, 1.0);
    return t * t;
}

// What arrives at `x` from a light point, unshadowed, before the surface's BRDF and cosine:
// the direction to the light, its distance (F32_MAX for directional lights) and
// Le * G / cos_x (area), I * falloff / d^2 (point/spot) or E (directional).
struct Incident {
    wi: vec3<f32>,
    distance: f32,
    radiance: vec3<f32>,
}

fn incident_from(light_index: u32, lp: LightPoint, x: vec3<f32>) -> Incident {
    var inc: Incident;
    if (scene_has_directional() || scene_has_environment()) && lp.is_directional {
        inc.wi = -lp.normal;
        inc.distance = F32_MAX;
        inc.radiance = lp.emission;
        return inc;
    }
    let d = lp.position - x;
    let dist2 = max(dot(d, d), 1e-12);
    let dist = sqrt(dist2);
    inc.wi = d / dist;
    inc.distance = dist;
    if scene_has_punctual() && lp.is_delta {
        var intensity = lp.emission;
        let light = lights[light_index];
        if light.kind == LIGHT_SPOT {
            intensity *= spot_falloff(light, -inc.wi);
        }
        inc.radiance = intensity / dist2;
    } else {
        // One-sided emitter: only its front face emits.
        let cos_light = dot(lp.normal, -inc.wi);
        inc.radiance = select(vec3<f32>(0.0), lp.emission * (cos_light / dist2), cos_light > 0.0);
    }
    return inc;
}

// What a ray that escapes the scene along `direction` sees of the environment light, and the
// light-sampling pdf of that direction in solid angle (pmf x the map's pdf).
struct EnvironmentHit {
    found: bool,
    radiance: vec3<f32>,
    light_pdf_solid_angle: f32,
    u: f32,                 // the light sample (u, v) of that direction
    v: f32,
}

fn environment_seen(direction: vec3<f32>) -> EnvironmentHit {
    var e: EnvironmentHit;
    e.found = false;
    if !scene_has_environment() || frame.environment_light == NO_LIGHT {
        return e;
    }
    let light = lights[frame.environment_light];
    let l = environment_lookup(light, direction);
    e.found = true;
    e.radiance = l.radiance;
    e.light_pdf_solid_angle = infinite_light_pmf(frame.environment_light) * l.pdf;
    e.u = l.u;
    e.v = l.v;
    return e;
}
