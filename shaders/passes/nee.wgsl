// nee: the baseline estimator. One light sample per pixel per iteration from the power-
// proportional source pdf p(y) = pmf(light) * (1/area or 1), a shadow ray, and
// radiance = Le_seen + f * Le * G * V / p(y).
//
// Reads: the scene, surfaces. Writes: radiance[pixel] (this iteration's estimate).
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import math
#import rng
#import bindings_scene
#import bindings_frame
#import lights
#import shading

const STREAM_NEE: u32 = 1u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let s = surfaces[index];
    var result = s.emission;
    if s.hit != 0u && frame.light_count > 0u {
        var rng = rng_for_pixel(index, frame.iteration, frame.seed, STREAM_NEE);
        let light = sample_light_index(rng_next_f32(&rng), rng_next_f32(&rng));
        let u = rng_next_f32(&rng);
        let v = rng_next_f32(&rng);
        let c = unshadowed_contribution(s, light, u, v);
        let pdf = light_source_pdf(light, light_point(light, u, v));
        if pdf > 0.0 && any(c.value > vec3<f32>(0.0)) && visible(s, c.wi, c.distance) {
            result += c.value / pdf;
        }
    }
    radiance[index] = vec4<f32>(result, 1.0);
}
