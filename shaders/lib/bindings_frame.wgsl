// Group 1: per-frame state. Two bind groups are built up front, one per G-buffer parity:
// `surfaces` is this iteration's G-buffer, `previous_surfaces` the last iteration's.
#import types

@group(1) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(1) var<storage, read_write> surfaces: array<Surface>;
@group(1) @binding(2) var<storage, read> previous_surfaces: array<Surface>;
@group(1) @binding(3) var<storage, read_write> radiance: array<vec4<f32>>;
@group(1) @binding(4) var<storage, read_write> accumulators: array<Accumulator>;
@group(1) @binding(5) var<storage, read_write> status: Status;

// The index of tile pixel `p` in the frame's buffers.
fn pixel_index(p: vec2<u32>) -> u32 {
    return p.y * frame.width + p.x;
}

// Tile pixel `p`'s position in the full image.
fn image_pixel(p: vec2<u32>) -> vec2<u32> {
    return p + frame.image.xy;
}

// What a pixel's random sequences are keyed by: its index in the full image, so that a tile
// or a region of a render draws the same samples as that part of the whole render.
fn pixel_key(p: vec2<u32>) -> u32 {
    let q = image_pixel(p);
    return q.y * frame.image.z + q.x;
}

fn in_image(p: vec2<u32>) -> bool {
    return p.x < frame.width && p.y < frame.height;
}
