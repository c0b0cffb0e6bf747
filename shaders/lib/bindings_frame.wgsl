// Group 1: per-frame state. Two bind groups are built up front, one per G-buffer parity:
// `surfaces` is this iteration's G-buffer, `previous_surfaces` the last iteration's.
#import types

@group(1) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(1) var<storage, read_write> surfaces: array<Surface>;
@group(1) @binding(2) var<storage, read> previous_surfaces: array<Surface>;
@group(1) @binding(3) var<storage, read_write> radiance: array<vec4<f32>>;
@group(1) @binding(4) var<storage, read_write> accumulators: array<Accumulator>;
@group(1) @binding(5) var<storage, read_write> status: Status;

fn pixel_index(p: vec2<u32>) -> u32 {
    return p.y * frame.width + p.x;
}

fn in_image(p: vec2<u32>) -> bool {
    return p.x < frame.width && p.y < frame.height;
}
