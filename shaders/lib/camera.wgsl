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

// The inverse of camera_ray for any camera given as the frame's camera_* vectors are
// (position.w = tan(yfov / 2), right.w = width / height, an orthonormal basis): the film
// position in pixels of the full image at which that camera sees world point `x`, and
// whether `x` is in front of it (the film position may lie outside the image).
struct FilmPoint {
    film: vec2<f32>,
    in_front: bool,
}

fn camera_film(x: vec3<f32>, position: vec4<f32>, right: vec4<f32>, up: vec3<f32>, forward: vec3<f32>) -> FilmPoint {
    let d = x - position.xyz;
    let z = dot(d, forward);
    if z <= 0.0 {
        return FilmPoint(vec2<f32>(0.0), false);
    }
    let ndc = vec2<f32>(dot(d, right.xyz), dot(d, up)) / z;
    let size = vec2<f32>(frame.image.zw);
    let film = vec2<f32>(
        (ndc.x / (right.w * position.w) + 1.0) * 0.5 * size.x,
        (1.0 - ndc.y / position.w) * 0.5 * size.y,
    );
    return FilmPoint(film, true);
}

// Where this frame's camera sees `x`.
fn current_film(x: vec3<f32>) -> FilmPoint {
    return camera_film(x, frame.camera_position, frame.camera_right, frame.camera_up.xyz, frame.camera_forward.xyz);
}

// Where the previous frame's camera saw `x` (temporal_reuse's back-projection).
fn previous_film(x: vec3<f32>) -> FilmPoint {
    return camera_film(x, frame.previous_camera_position, frame.previous_camera_right, frame.previous_camera_up.xyz, frame.previous_camera_forward.xyz);
}
