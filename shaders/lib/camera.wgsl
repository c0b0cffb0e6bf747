// Pinhole camera rays: -Z forward, +Y up, vertical field of view, pixel (0, 0) top-left.
#import types
#import bindings_frame
#import bvh

// The ray through position `film` of the full image in pixels (x right, y down; (0,0) the
// top-left corner).
fn camera_ray(film: vec2<f32>) -> Ray {
    let tan_half = frame.camera_position.w;
    let aspect = frame.camera_right.w;
    let ndc = vec2<f32>(
        (2.0 * film.x / f32(frame.image.z) - 1.0) * aspect * tan_half,
        (1.0 - 2.0 * film.y / f32(frame.image.w)) * tan_half,
    );
    let dir = normalize(frame.camera_forward.xyz + ndc.x * frame.camera_right.xyz + ndc.y * frame.camera_up.xyz);
    return Ray(frame.camera_position.xyz, dir, 0.0, F32_MAX);
}
