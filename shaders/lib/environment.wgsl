// The environment light: an equirectangular map, importance-sampled by luminance x sin(theta)
// through a marginal CDF over rows and a conditional CDF per row (the CPU twin and its tests:
// restir_scene::environment). Its light record (kind LIGHT_ENVIRONMENT) holds the map's
// width and height and the cosine and sine of its rotation about +Y; `environment_texels`
// holds each texel's RGB radiance and its probability, `environment_cdf` the marginal CDF
// (height + 1 entries) and then each row's conditional CDF (width + 1 entries each).
//
// A sample (u, v) is a direction: u picks the row and the point within it, v the column and
// the point within it; its pdf in solid angle is p(texel) W H / (2 pi^2 sin theta). As a
// LightPoint it is directional (incident from -normal, unbounded distance) but not a delta:
// its measure is solid angle, so BSDF sampling can find it and MIS weighs the two.
#import types
#import math
#import bindings_scene

// Map space (the map's centre is -Z, its top row +Y) from world space: a turn by -rotation
// about +Y.
fn environment_to_map(light: Light, d: vec3<f32>) -> vec3<f32> {
    let c = light.position.z;
    let s = light.position.w;
    return vec3<f32>(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}

fn environment_to_world(light: Light, l: vec3<f32>) -> vec3<f32> {
    let c = light.position.z;
    let s = light.position.w;
    return vec3<f32>(c * l.x + s * l.z, l.y, -s * l.x + c * l.z);
}

// The map coordinates (s, t) in [0, 1]^2 of a map-space direction.
fn environment_coordinates(l: vec3<f32>) -> vec2<f32> {
    var s = 0.5 + atan2(l.x, -l.z) * (0.5 * INV_PI);
    s = select(s, s - 1.0, s >= 1.0);
    s = select(s, s + 1.0, s < 0.0);
    let t = acos(clamp(l.y, -1.0, 1.0)) * INV_PI;
    return vec2<f32>(s, t);
}

fn environment_direction(st: vec2<f32>) -> vec3<f32> {
    let theta = st.y * PI;
    let phi = (st.x - 0.5) * (2.0 * PI);
    let sin_theta = sin(theta);
    return vec3<f32>(sin_theta * sin(phi), cos(theta), -sin_theta * cos(phi));
}

struct CdfPick {
    index: u32,
    fraction: f32,
}

// The interval of the CDF environment_cdf[offset .. offset + n + 1] that holds u (the number
// of entries of cdf[1..=n] that are <= u, at most n - 1: an interval of zero width is never
// picked for u < 1) and u's place within it (restir_scene::environment::cdf_lookup).
fn cdf_lookup(offset: u32, n: u32, u: f32) -> CdfPick {
    var first = 0u;
    var len = n;
    for (var step = 0u; step < 32u; step++) {
        if len == 0u {
            break;
        }
        let half = len / 2u;
        if environment_cdf[offset + 1u + first + half] <= u {
            first = first + half + 1u;
            len = len - half - 1u;
        } else {
            len = half;
        }
    }
    let i = min(first, n - 1u);
    let lo = environment_cdf[offset + i];
    let width = environment_cdf[offset + i + 1u] - lo;
    var f = 0.0;
    if width > 0.0 {
        f = clamp((u - lo) / width, 0.0, 0.99999994);
    }
    return CdfPick(i, f);
}

fn environment_size(light: Light) -> vec2<u32> {
    return vec2<u32>(u32(light.position.x), u32(light.position.y));
}

// The texel of map coordinates `st`.
fn environment_texel(size: vec2<u32>, st: vec2<f32>) -> vec2<u32> {
    let x = min(u32(st.x * f32(size.x)), size.x - 1u);
    let y = min(u32(st.y * f32(size.y)), size.y - 1u);
    return vec2<u32>(x, y);
}

// The map's pdf in solid angle at map coordinates `st` of a texel of probability `p`.
fn environment_pdf_at(size: vec2<u32>, st: vec2<f32>, p: f32) -> f32 {
    let sin_theta = sin(st.y * PI);
    if sin_theta <= 0.0 {
        return 0.0;
    }
    return p * f32(size.x) * f32(size.y) / (2.0 * PI * PI * sin_theta);
}

// The direction, radiance and solid-angle pdf (without the light's pmf) of sample (u, v).
struct EnvironmentSample {
    direction: vec3<f32>,
    radiance: vec3<f32>,
    pdf: f32,
}

fn environment_sample(light: Light, u: f32, v: f32) -> EnvironmentSample {
    let size = environment_size(light);
    let row = cdf_lookup(0u, size.y, u);
    let column = cdf_lookup(size.y + 1u + row.index * (size.x + 1u), size.x, v);
    let st = vec2<f32>(
        (f32(column.index) + column.fraction) / f32(size.x),
        (f32(row.index) + row.fraction) / f32(size.y),
    );
    let texel = environment_texels[row.index * size.x + column.index];
    var e: EnvironmentSample;
    e.direction = environment_to_world(light, environment_direction(st));
    e.pdf = environment_pdf_at(size, st, texel.w);
    // A direction at a pole (measure zero) carries nothing.
    e.radiance = select(vec3<f32>(0.0), texel.rgb, e.pdf > 0.0);
    return e;
}

// What the map shows along world direction `d`: its radiance, its solid-angle pdf (without
// the pmf), and the sample (u, v) that environment_sample maps to `d`.
struct EnvironmentLookup {
    radiance: vec3<f32>,
    pdf: f32,
    u: f32,
    v: f32,
}

fn environment_lookup(light: Light, d: vec3<f32>) -> EnvironmentLookup {
    let size = environment_size(light);
    let st = environment_coordinates(environment_to_map(light, d));
    let xy = environment_texel(size, st);
    let texel = environment_texels[xy.y * size.x + xy.x];
    var e: EnvironmentLookup;
    e.radiance = texel.rgb;
    e.pdf = environment_pdf_at(size, st, texel.w);
    let fy = clamp(st.y * f32(size.y) - f32(xy.y), 0.0, 1.0);
    let fx = clamp(st.x * f32(size.x) - f32(xy.x), 0.0, 1.0);
    let m0 = environment_cdf[xy.y];
    e.u = m0 + fy * (environment_cdf[xy.y + 1u] - m0);
    let row = size.y + 1u + xy.y * (size.x + 1u);
    let c0 = environment_cdf[row + xy.x];
    e.v = c0 + fx * (environment_cdf[row + xy.x + 1u] - c0);
    return e;
}
