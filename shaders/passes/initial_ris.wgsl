// initial_ris: M = frame.candidates light samples per pixel from the power-proportional source
// pdf p(y) = pmf(light) * (1/area or 1), streamed through a weighted reservoir with
// w = p_hat(y) / p(y), p_hat = luminance(f * Le * G) unshadowed (Talbot et al. 2005;
// the founding document, section 2.1). Output W = w_sum / (M p_hat(y)).
//
// Reads: the scene, surfaces. Writes: reservoirs_out[pixel] (a pixel without a surface gets an
// empty reservoir with M = 0). Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import lights
#import shading
#import reservoir

const STREAM_INITIAL_RIS: u32 = 2u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let s = surfaces[index];
    var r = reservoir_empty();
    if s.hit == 0u || frame.light_count == 0u {
        reservoirs_out[index] = r;
        return;
    }
    var rng = rng_for_pixel(index, frame.iteration, frame.seed, STREAM_INITIAL_RIS);
    var p_hat_selected = 0.0;
    for (var c = 0u; c < frame.candidates; c++) {
        let light = sample_light_index(rng_next_f32(&rng), rng_next_f32(&rng));
        let u = rng_next_f32(&rng);
        let v = rng_next_f32(&rng);
        let pdf = light_source_pdf(light, light_point(light, u, v));
        let p_hat = target_pdf(s, light, u, v);
        let w = select(0.0, p_hat / pdf, pdf > 0.0);
        if reservoir_update(&r, light, u, v, w, rng_next_f32(&rng)) {
            p_hat_selected = p_hat;
        }
    }
    reservoir_finalize_ris(&r, p_hat_selected);
    reservoirs_out[index] = r;
}
