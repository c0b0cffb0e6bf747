// Group 1: per-frame state. Two bind groups are built up front, one per G-buffer parity:
// `surfaces` is this iteration's G-buffer, `previous_surfaces` the last iteration's.
#import types
#import math

@group(1) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(1) var<storage, read_write> surfaces: array<PackedSurface>;
@group(1) @binding(2) var<storage, read> previous_surfaces: array<PackedSurface>;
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

fn pack_surface(s: Surface) -> PackedSurface {
    var p: PackedSurface;
    p.position_x = s.position.x;
    p.position_y = s.position.y;
    p.position_z = s.position.z;
    p.material = select(NO_HIT, s.material, s.hit != 0u);
    p.normal = oct_encode(s.normal);
    p.geometric_normal = oct_encode(s.geometric_normal);
    p.albedo_rg = pack2x16unorm(s.albedo.rg);
    p.albedo_b_roughness = pack2x16unorm(vec2<f32>(s.albedo.b, s.roughness));
    p.metal_spec = s.metal_spec;
    return p;
}

fn unpack_surface(p: PackedSurface) -> Surface {
    var s: Surface;
    if p.material == NO_HIT {
        s.depth = F32_MAX;
        return s;
    }
    s.position = vec3<f32>(p.position_x, p.position_y, p.position_z);
    s.hit = 1u;
    s.normal = oct_decode(p.normal);
    s.depth = distance(s.position, frame.camera_position.xyz);
    s.geometric_normal = oct_decode(p.geometric_normal);
    s.material = p.material;
    let b_r = unpack2x16unorm(p.albedo_b_roughness);
    s.albedo = vec3<f32>(unpack2x16unorm(p.albedo_rg), b_r.x);
    s.roughness = b_r.y;
    s.metal_spec = p.metal_spec;
    return s;
}

// This iteration's surface of pixel `index`, and the previous iteration's.
fn load_surface(index: u32) -> Surface {
    return unpack_surface(surfaces[index]);
}

fn load_previous_surface(index: u32) -> Surface {
    return unpack_surface(previous_surfaces[index]);
}

fn store_surface(index: u32, s: Surface) {
    surfaces[index] = pack_surface(s);
}

// Whether the camera ray of pixel `index` hit a surface this iteration.
fn surface_hit(index: u32) -> bool {
    return surfaces[index].material != NO_HIT;
}
