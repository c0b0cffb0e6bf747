// Lookups of the RGBA8 textures packed in one storage buffer, with their mip levels stored one
// after the other (each half the last, rounded down, at least 1 texel), glTF's default REPEAT
// wrapping, bilinear within a level and linear between two levels (trilinear). Colour
// textures are sRGB-encoded and decoded per texel before filtering; data textures
// (metallic-roughness, normals) are read as stored.
#import types
#import bindings_scene

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// One mip level of a texture: where its texels start and its size.
struct MipLevel {
    offset: u32,
    width: u32,
    height: u32,
}

fn mip_level(info: TextureInfo, level: u32) -> MipLevel {
    var m = MipLevel(info.offset, info.width, info.height);
    for (var l = 0u; l < level; l++) {
        m.offset += m.width * m.height;
        m.width = max(m.width / 2u, 1u);
        m.height = max(m.height / 2u, 1u);
    }
    return m;
}

fn texel_at(m: MipLevel, x: i32, y: i32, srgb: bool) -> vec4<f32> {
    let w = i32(m.width);
    let h = i32(m.height);
    let xi = ((x % w) + w) % w;
    let yi = ((y % h) + h) % h;
    let c = unpack4x8unorm(texels[m.offset + u32(yi * w + xi)]);
    if srgb {
        return vec4<f32>(srgb_to_linear(c.rgb), c.a);
    }
    return c;
}

// Bilinear lookup of one level (texel centres at half-integers).
fn sample_level(m: MipLevel, uv: vec2<f32>, srgb: bool) -> vec4<f32> {
    let st = uv * vec2<f32>(f32(m.width), f32(m.height)) - 0.5;
    let base = floor(st);
    let f = st - base;
    let x = i32(base.x);
    let y = i32(base.y);
    let a = texel_at(m, x, y, srgb);
    let b = texel_at(m, x + 1, y, srgb);
    let c = texel_at(m, x, y + 1, srgb);
    let d = texel_at(m, x + 1, y + 1, srgb);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// Texture `index` at uv and level of detail `lod` (0: the full-size level; clamped to the
// chain), RGBA (colour decoded to linear when `srgb`).
fn sample_texture_lod(index: u32, uv: vec2<f32>, lod: f32, srgb: bool) -> vec4<f32> {
    let info = texture_infos[index];
    let top = f32(max(info.levels, 1u) - 1u);
    let l = clamp(lod, 0.0, top);
    let l0 = u32(floor(l));
    let f = l - f32(l0);
    let m0 = mip_level(info, l0);
    let a = sample_level(m0, uv, srgb);
    if f <= 0.0 {
        return a;
    }
    var m1 = m0;
    m1.offset += m0.width * m0.height;
    m1.width = max(m0.width / 2u, 1u);
    m1.height = max(m0.height / 2u, 1u);
    return mix(a, sample_level(m1, uv, srgb), f);
}

// Linear RGBA of colour texture `index` at uv, full resolution (bilinear).
fn sample_texture(index: u32, uv: vec2<f32>) -> vec4<f32> {
    return sample_texture_lod(index, uv, 0.0, true);
}
