// shade: the ReSTIR estimate of a pixel from its final reservoir,
//     radiance = Le_seen + f(y) Le(y) G(y) V(y) W.
// V needs a shadow ray only in the biased mode `none`, whose reuse target is unshadowed and can
// select occluded samples; otherwise W > 0 means y is visible from this surface (the
// visibility pass zeroes the W of occluded samples, and the unbiased reuse targets include
// V), and V = 1 is known. Under
// Shading::Inputs (FLAG_SHADE_INPUTS) the last reuse pass has already written that term's
// expectation over its selection, sum_i m_i(X_i) W_i f(X_i) V(X_i), to radiance[pixel] (added
// to the emission seen that primary_rays wrote there); shade then keeps it and traces nothing.
//
// Reads: reservoirs_canonical[pixel] (the final reservoir), surfaces, radiance[pixel].
// Writes: radiance[pixel].
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import shading

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let s = load_surface(index);
    let r = reservoirs_canonical[index];
    // The radiance emitted towards the camera (primary_rays), or with the inputs shaded, that
    // plus the last reuse pass's estimate.
    var result = radiance[index].xyz;
    if s.hit != 0u && !shades_inputs() && r.light != NO_LIGHT && r.big_w > 0.0 {
        let c = unshadowed_contribution(s, r.light, r.u, r.v);
        let known_visible = SPEC_BIAS_MODE != BIAS_NONE && (SPEC_FLAGS & FLAG_UNSHADOWED) == 0u;
        if any(c.value > vec3<f32>(0.0)) && (known_visible || visible(s, c)) {
            result += c.value * r.big_w;
        }
    }
    radiance[index] = vec4<f32>(result, 1.0);
}
