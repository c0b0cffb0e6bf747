// visibility: one shadow ray for each pixel's selected sample; an occluded sample keeps its M
// but gets W = 0 (visibility reuse, Bitterli et al. 2020 section 4; the founding document 2.3.2).
//
// Reads and writes: reservoirs_out[pixel] in place; reads surfaces.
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
    var r = reservoirs_out[index];
    if r.light == NO_LIGHT || r.big_w <= 0.0 {
        return;
    }
    let s = load_surface(index);
    let c = unshadowed_contribution(s, r.light, r.u, r.v);
    if !visible(s, c) {
        r.big_w = 0.0;
        reservoirs_out[index] = r;
    }
}
