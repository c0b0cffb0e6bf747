// Which light a shading point samples, and with what probability: the power alias table,
// the same for every point (`--light-sampler power`), or, with FLAG_LIGHT_BVH, the light BVH
// (light_bvh.wgsl) for the point's position and normal (`--light-sampler bvh`). Every light
// sample and every MIS weight that needs a light's pmf goes through these functions, with the
// same context for a point's sample and for the pmf of what its BSDF rays hit.
#import types
#import rng
#import bindings_scene
#import light_bvh

// Where a light is sampled for: a position and the receiver's normal (the zero vector: any
// orientation; the path tracer's vertices, which keep no normal between passes).
struct LightContext {
    position: vec3<f32>,
    normal: vec3<f32>,
}

fn light_sampler_uses_bvh() -> bool {
    return (SPEC_FLAGS & FLAG_LIGHT_BVH) != 0u;
}

// Picks a light from two uniforms (the arithmetic of restir_math::AliasTable::sample).
fn sample_light_index(u_column: f32, u_accept: f32) -> u32 {
    let n = arrayLength(&alias_table);
    let column = min(u32(u_column * f32(n)), n - 1u);
    let entry = alias_table[column];
    if u_accept < entry.prob {
        return column;
    }
    return entry.alias_index;
}

// A light for `ctx` and its probability (pmf 0: none found; the light index is then 0).
// The power sampler draws two uniforms, the BVH one per tree level and one more.
fn sample_light(ctx: LightContext, rng: ptr<function, Rng>) -> LightChoice {
    if light_sampler_uses_bvh() {
        return light_bvh_sample(ctx.position, ctx.normal, rng);
    }
    let light = sample_light_index(rng_next_f32(rng), rng_next_f32(rng));
    return LightChoice(light, lights[light].pmf);
}

// The probability that sample_light picks `light` for `ctx`.
fn light_pmf(ctx: LightContext, light: u32) -> f32 {
    if light_sampler_uses_bvh() {
        return light_bvh_pmf(ctx.position, ctx.normal, light);
    }
    return lights[light].pmf;
}

// The probability of an infinite light (directional or environment), which is the same for
// every context.
fn infinite_light_pmf(light: u32) -> f32 {
    if light_sampler_uses_bvh() {
        let header = light_bvh_lights[0];
        return light_bvh_infinite_probability() / f32(header.y);
    }
    return lights[light].pmf;
}
