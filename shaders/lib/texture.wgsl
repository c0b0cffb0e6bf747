// Bilinear lookup of RGBA8 sRGB-encoded textures packed in one storage buffer, with glTF's
// default REPEAT wrapping; returns linear colour.
#import types
#import bindings_scene

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

fn texel_linear(info: TextureInfo, x: i32, y: i32) -> vec4<f32> {
    let w = i32(info.width);
    let h = i32(info.height);
    let xi = ((x % w) + w) % w;
    let yi = ((y % h) + h) % h;
    let packed = texels[info.offset + u32(yi * w + xi)];
    let c = unpack4x8unorm(packed);
    return vec4<f32>(srgb_to_linear(c.rgb), c.a);
}

// Linear RGBA of texture `index` at uv (bilinear, texel centres at half-integers).
fn sample_texture(index: u32, uv: vec2<f32>) -> vec4<f32> {
    let info = texture_infos[index];
    let st = uv * vec2<f32>(f32(info.width), f32(info.height)) - 0.5;
    let base = floor(st);
    let f = st - base;
    let x = i32(base.x);
    let y = i32(base.y);
    let a = texel_linear(info, x, y);
    let b = texel_linear(info, x + 1, y);
    let c = texel_linear(info, x, y + 1);
    let d = texel_linear(info, x + 1, y + 1);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}
