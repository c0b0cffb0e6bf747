// initial_ris: M = frame.candidates light samples per pixel from the light sampler's source
// pdf p_l(y) = pmf(light) * (1/area or 1) (light_sampler.wgsl), streamed through a weighted reservoir with
// w = p_hat(y) / p_l(y), p_hat = luminance(f * Le * G) unshadowed (Talbot et al. 2005).
// Output W = w_sum / (M p_hat(y)).
// With frame.bsdf_candidates = B > 0, B cosine-sampled BSDF rays add the emitter points they
// hit as candidates, and every candidate's weight is the multi-sample MIS one,
// w = p_hat(y) / (M p_l(y) + B p_b(y)) in the area measure (p_b of a punctual light is 0);
// then W = w_sum / p_hat(y) and the reservoir's M is M + B.
//
// With FLAG_LIGHT_TILES the light candidates of an 8 x 8 block come from one presampled tile
// (light_tiles), each drawn uniformly from it (one uniform instead of four, no scene lookup).
// With the power pmf, the block takes one of the iteration's shared tiles (light_tiles.wgsl);
// with the light BVH too (FLAG_LIGHT_BVH), its own tile, drawn from the BVH at the block's
// representative mixed with the power pmf (light_block_tiles.wgsl, block_tiles.wgsl), whose
// pmf p_block is then also the light pdf in the BSDF candidates' MIS weights.
//
// Reads: the scene, surfaces, light_tiles. Writes: reservoirs_out[pixel] (a pixel without a surface gets an
// empty reservoir with M = 0). Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
#import types
#import rng
#import bindings_scene
#import bindings_frame
#import bindings_reservoirs
#import lights
#import shading
#import reservoir
#import math
#import bsdf_sampling
#import brdf
#import block_tiles

const STREAM_INITIAL_RIS: u32 = 2u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    let s = load_surface(index);
    var r = reservoir_empty();
    if s.hit == 0u || frame.light_count == 0u {
        reservoirs_out[index] = r;
        return;
    }
    var rng = rng_for_pixel(pixel_key(p), frame.iteration, frame.seed, STREAM_INITIAL_RIS);
    var p_hat_selected = 0.0;
    let m_l = f32(frame.candidates);
    let m_b = f32(frame.bsdf_candidates);
    // The block's light tile (FLAG_LIGHT_TILES).
    let blocks_x = (frame.image.z + WORKGROUP_X - 1u) / WORKGROUP_X;
    let q = image_pixel(p);
    let block = (q.y / WORKGROUP_Y) * blocks_x + q.x / WORKGROUP_X;
    let tile = pcg_hash(block ^ pcg_hash(frame.iteration ^ frame.seed)) % LIGHT_TILE_COUNT;
    let block_tiles = (SPEC_FLAGS & FLAG_LIGHT_TILES) != 0u && light_sampler_uses_bvh();
    let block_tile = block_tile_of_pixel(p);
    let ctx = LightContext(s.position, s.geometric_normal);
    for (var c = 0u; c < frame.candidates; c++) {
        var light: u32;
        var u: f32;
        var v: f32;
        var lp: LightPoint;
        var pdf: f32;
        if block_tiles {
            let k = min(u32(rng_next_f32(&rng) * f32(BLOCK_TILE_ENTRIES)), BLOCK_TILE_ENTRIES - 1u);
            let t = light_tiles[block_tile + 1u + k];
            light = t.light;
            u = t.u;
            v = t.v;
            lp = tile_light_point(t);
            pdf = t.pdf;
        } else if (SPEC_FLAGS & FLAG_LIGHT_TILES) != 0u {
            let k = min(u32(rng_next_f32(&rng) * f32(LIGHT_TILE_SIZE)), LIGHT_TILE_SIZE - 1u);
            let t = light_tiles[tile * LIGHT_TILE_SIZE + k];
            light = t.light;
            u = t.u;
            v = t.v;
            lp = tile_light_point(t);
            pdf = t.pdf;
        } else {
            let choice = sample_light(ctx, &rng);
            light = choice.light;
            u = rng_next_f32(&rng);
            v = rng_next_f32(&rng);
            lp = light_point(light, u, v);
            pdf = light_source_pdf(choice.pmf, lp);
        }
        var w = 0.0;
        var p_hat = 0.0;
        if (SPEC_FLAGS & (FLAG_BSDF_CANDIDATES | FLAG_LIGHT_TILES)) == 0u {
            // Light candidates alone: the original arithmetic, operation for operation.
            p_hat = target_pdf(s, light, u, v);
            w = select(0.0, p_hat / pdf, pdf > 0.0);
        } else {
            let contribution = contribution_at(s, light, lp);
            p_hat = luminance(contribution.value);
            var den = pdf;
            if (SPEC_FLAGS & FLAG_BSDF_CANDIDATES) != 0u {
                let p_b = bsdf_pdf_of_light_point(s, lp, contribution.wi, contribution.distance);
                den = m_l * pdf + m_b * p_b;
            }
            // A light sample that found no light (pdf 0) is no candidate.
            w = select(0.0, p_hat / den, den > 0.0 && pdf > 0.0);
        }
        if reservoir_update(&r, light, u, v, w, rng_next_f32(&rng)) {
            p_hat_selected = p_hat;
        }
    }
    let m = surface_material(s);
    let wo = view_direction(s);
    for (var c = 0u; c < frame.bsdf_candidates; c++) {
        let wi = bsdf_sample(m, s.normal, wo, rng_next_f32(&rng), rng_next_f32(&rng));
        var w = 0.0;
        var p_hat = 0.0;
        var e: EmitterHit;
        e.found = false;
        if dot(wi, s.geometric_normal) > 0.0 && dot(wi, s.normal) > 0.0 {
            let origin = offset_ray_origin(s.position, s.geometric_normal);
            e = find_emitter(ctx, Ray(origin, wi, 0.0, F32_MAX));
        }
        if e.found {
            let lp = light_point(e.light, e.u, e.v);
            let contribution = contribution_at(s, e.light, lp);
            p_hat = luminance(contribution.value);
            let p_b = bsdf_pdf_of_light_point(s, lp, contribution.wi, contribution.distance);
            var light_pmf = e.light_pmf;
            if block_tiles && (SPEC_FLAGS & FLAG_PLANT_BLOCK_TILES_PIXEL_PMF) == 0u {
                light_pmf = block_tile_pmf(block_tile_header(block_tile), e.light);
            }
            let den = m_l * light_source_pdf(light_pmf, lp) + m_b * p_b;
            w = select(0.0, p_hat / den, den > 0.0);
        }
        if reservoir_update(&r, e.light, e.u, e.v, w, rng_next_f32(&rng)) {
            p_hat_selected = p_hat;
        }
    }
    if (SPEC_FLAGS & FLAG_BSDF_CANDIDATES) == 0u {
        reservoir_finalize_ris(&r, p_hat_selected);
    } else {
        reservoir_finalize_gris(&r, p_hat_selected);
    }
    reservoirs_out[index] = r;
}
