// primary_rays: one camera ray per pixel per iteration -> the G-buffer.
//
// Reads: the scene (group 0), frame uniforms. Writes: surfaces[pixel] (packed: position,
// shading and geometric normals turned to the camera's side, base colour, roughness, metallic
// and specularFactor), radiance[pixel] (the emission the camera sees, which the method's last
// pass adds its estimate to).
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
// The film position is uniform over the pixel's square (box filter), so the image is the plain
// mean of the iterations (FLAG_PIXEL_CENTERS asks for a point-sampled image instead, which
// measures light-transport noise without the box filter's). Emitters are one-sided: only a
// front-face hit sees emission. A one-sided (doubleSided = false) reflector is black on its
// back face but still opaque.
#import types
#import math
#import rng
#import bindings_scene
#import bindings_frame
#import bvh
#import camera
#import hit_surface
#import lights

const STREAM_PRIMARY: u32 = 0u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    var rng = rng_for_pixel(pixel_key(p), frame.iteration, frame.seed, STREAM_PRIMARY);
    var jitter = vec2<f32>(rng_next_f32(&rng), rng_next_f32(&rng));
    if (SPEC_FLAGS & FLAG_PIXEL_CENTERS) != 0u {
        jitter = vec2<f32>(0.5);
    }
    let ray = camera_ray(vec2<f32>(image_pixel(p)) + jitter);
    let hit = trace_closest(ray);

    var s: Surface;
    s.hit = 0u;
    s.material = 0u;
    s.depth = F32_MAX;
    if hit.triangle == NO_HIT {
        store_surface(index, s);
        // The environment seen directly (black without one).
        let env = environment_seen(ray.direction);
        radiance[index] = vec4<f32>(select(vec3<f32>(0.0), env.radiance, env.found), 1.0);
        return;
    }
    let spread = 2.0 * frame.camera_position.w / f32(frame.image.w);
    let h = hit_surface(ray, hit, spread);
    store_surface(index, h.s);
    radiance[index] = vec4<f32>(h.emission, 1.0);
}
