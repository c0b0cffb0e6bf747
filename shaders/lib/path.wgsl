// The wavefront path tracer's shared pieces (docs/ESTIMATORS.md, "Paths"): queue slots, the
// random streams of a path, and the BSDF sample that extends a path from a vertex.
#import types
#import math
#import rng
#import bindings_frame
#import bindings_path
#import brdf

// Random streams of the path passes: path_start uses STREAM_PATH, path_shade of bounce b
// STREAM_PATH + 1 + b; disjoint from the other passes' streams (0-4, 16 + spatial pass).
const STREAM_PATH: u32 = 64u;

// The queue slot of an invocation: the path passes run one invocation per tile pixel, in
// WORKGROUP_X x WORKGROUP_Y workgroups over the same 2-D grid as the per-pixel passes.
fn queue_slot(wg: vec3<u32>, groups: vec3<u32>, local: u32) -> u32 {
    return (wg.y * groups.x + wg.x) * (WORKGROUP_X * WORKGROUP_Y) + local;
}

// The random sequence `stream` of the path of tile pixel `pixel`, keyed by the full-image
// pixel like every other stream.
fn path_rng(pixel: u32, stream: u32) -> Rng {
    let p = vec2<u32>(pixel % frame.width, pixel / frame.width);
    return rng_for_pixel(pixel_key(p), frame.iteration, frame.seed, STREAM_PATH + stream);
}

// A BSDF-sampled continuation of a path from a vertex: the new direction, its solid-angle
// pdf, and the throughput factor f cos / pdf (zero: the sample is rejected, below either the
// shading or the geometric normal).
struct Scatter {
    direction: vec3<f32>,
    pdf: f32,
    weight: vec3<f32>,
}

fn scatter(s: Surface, wo: vec3<f32>, u1: f32, u2: f32) -> Scatter {
    var out: Scatter;
    out.weight = vec3<f32>(0.0);
    out.pdf = 0.0;
    let m = surface_material(s);
    let wi = bsdf_sample(m, s.normal, wo, u1, u2);
    out.direction = wi;
    let cos_s = dot(wi, s.normal);
    if cos_s <= 0.0 || dot(wi, s.geometric_normal) <= 0.0 {
        return out;
    }
    let pdf = bsdf_pdf(m, s.normal, wo, wi);
    if pdf <= 0.0 {
        return out;
    }
    out.pdf = pdf;
    if is_lambert(m) {
        // f cos / p_b = albedo for the Lambert lobe.
        out.weight = s.albedo;
    } else {
        out.weight = brdf_eval(m, s.normal, wo, wi) * (cos_s / pdf);
    }
    return out;
}

// Queues a path for bounce `bounce`.
fn queue_path(bounce: u32, state: PathState) {
    let slot = atomicAdd(&path_counts[2u * bounce], 1u);
    paths_out[slot] = state;
}
