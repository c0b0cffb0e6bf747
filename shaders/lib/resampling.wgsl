// Generalised RIS over a canonical reservoir and its neighbours' (Lin et al. 2022), with the
// bias-correction modes of DESIGN.md. A reuse pass fills the inputs (input 0 is the pixel's
// own, canonical, reservoir) and calls `resample_inputs`.
//
// Input i (sample X_i, weight W_i, confidence M_i, surface s_i) enters with resampling weight
//     w_i = m_i(X_i) * p_hat_q(X_i) * W_i,
// the output has W = w_sum / p_hat_q(Y) and M = sum M_i. The modes choose m_i:
//   none (biased, Bitterli et al. Alg. 4): M_i / sum_j M_j, unshadowed p_hat_q;
//   naive (1/Z):  M_i [p_hat_i(x) > 0] / sum_j M_j [p_hat_j(x) > 0];
//   mis, hmis:    M_i p_hat_i(x) / sum_j M_j p_hat_j(x) (generalised balance heuristic;
//                 hmis only differs in which neighbours the pass admits);
//   pairwise:     neighbour i: (1/k) M_i p_i / (M_i p_i + (M_0/k) p_0), at x = X_i;
//                 canonical:   (1/k) sum_i (M_0/k) p_0 / (M_i p_i + (M_0/k) p_0), at x = X_0,
//                 k neighbours; it sums to 1 wherever p_0(x) > 0 and costs O(k) targets.
// In the unbiased modes every p_hat_j(x) includes the visibility from surface j (a shadow
// ray): the reservoirs' samples were filtered by visibility, so V is part of their target.
// The resampling target p_hat_q is then p_hat_q V_q too, and the output sample is visible
// from q whenever W > 0.
// Under Shading::Inputs (FLAG_SHADE_INPUTS) the pass also writes the output's shaded value
// averaged over the selection, sum_i m_i(X_i) W_i f(X_i) V(X_i), for `shade`.
#import types
#import math
#import rng
#import bindings_frame
#import bindings_reservoirs
#import reservoir
#import shading

const MAX_NEIGHBORS: u32 = 16u;
const MAX_INPUTS: u32 = 17u;

// The inputs of one resampling step, filled by the pass with `add_input`. Only the pixel index
// and the (possibly capped) M of each input live in registers; its reservoir and surface are
// read back from the buffers when needed, which keeps the per-thread state small on GPUs.
// Input 0 is the canonical one: reservoirs_canonical and surfaces at the pixel itself.
var<private> input_pixels: array<u32, MAX_INPUTS>;
var<private> input_m: array<f32, MAX_INPUTS>;
var<private> input_count: u32;
// The neighbours' reservoirs and surfaces are the previous iteration's (iteration_reuse).
var<private> neighbors_are_history: bool;

fn add_input(pixel: u32, m: f32) {
    input_pixels[input_count] = pixel;
    input_m[input_count] = m;
    input_count += 1u;
}

// Starts the reuse of pixel `index` with its canonical reservoir as input 0. Returns false,
// after passing the canonical reservoir through, when the pixel sees no surface.
fn begin_reuse(index: u32, history_neighbors: bool) -> bool {
    let canonical = reservoirs_canonical[index];
    if surfaces[index].hit == 0u {
        reservoirs_out[index] = canonical;
        return false;
    }
    neighbors_are_history = history_neighbors;
    input_count = 0u;
    add_input(index, canonical.m);
    return true;
}

fn input_surface(i: u32) -> Surface {
    if i != 0u && neighbors_are_history {
        return previous_surfaces[input_pixels[i]];
    }
    return surfaces[input_pixels[i]];
}

// The input's reservoir, with its M as the pass admitted it.
fn input_reservoir(i: u32) -> Reservoir {
    var r: Reservoir;
    if i == 0u {
        r = reservoirs_canonical[input_pixels[0]];
    } else {
        r = reservoirs_neighbors[input_pixels[i]];
    }
    r.m = input_m[i];
    return r;
}

// hmis similarity heuristic (Bitterli et al. 2020): relative depth difference < 0.1 and
// normals within 25 degrees.
fn similar_surfaces(q: Surface, n: Surface) -> bool {
    return abs(n.depth - q.depth) < 0.1 * q.depth && dot(n.normal, q.normal) > 0.906307787;
}

// Whether neighbour surface `n` may enter the reuse of the pixel whose surface is `q`.
fn admit_neighbor(q: Surface, n: Surface, r: Reservoir) -> bool {
    if n.hit == 0u || r.m <= 0.0 {
        return false;
    }
    if frame.bias_mode == BIAS_HMIS {
        return similar_surfaces(q, n);
    }
    return true;
}

fn weights_use_visibility() -> bool {
    return frame.bias_mode != BIAS_NONE && (frame.flags & FLAG_PLANT_NO_WEIGHT_VISIBILITY) == 0u;
}

// p_hat_j(x) as the MIS weights see it: with visibility in the unbiased modes.
fn weight_target(j: u32, x: Reservoir) -> f32 {
    if weights_use_visibility() {
        return target_pdf_visible(input_surface(j), x.light, x.u, x.v);
    }
    return target_pdf(input_surface(j), x.light, x.u, x.v);
}

// f * Le * G at the canonical surface of input i's sample x, times V except in the biased
// mode (whose target is unshadowed); its luminance is the resampling target p_hat_q. The
// canonical input's own sample needs no shadow ray: with W > 0 it is visible from q (it comes
// from the visibility pass or from a reuse pass whose target included V_q).
fn canonical_contribution(i: u32, x: Reservoir) -> vec3<f32> {
    let s = input_surface(0u);
    let c = unshadowed_contribution(s, x.light, x.u, x.v);
    if frame.bias_mode == BIAS_NONE || i == 0u || luminance(c.value) <= 0.0 {
        return c.value;
    }
    if visible(s, c.wi, c.distance) {
        return c.value;
    }
    return vec3<f32>(0.0);
}

// p_hat_j(X_i) for the weights, reusing the values already known: the canonical target
// (p_q) and an input's own sample, visible from its own surface whenever W_i > 0.
fn known_weight_target(j: u32, i: u32, x: Reservoir, p_q: f32) -> f32 {
    if j == 0u && weights_use_visibility() {
        return p_q;
    }
    if j == i {
        return target_pdf(input_surface(j), x.light, x.u, x.v);
    }
    return weight_target(j, x);
}

// m_i(X_i) for input i whose sample is x; p_q = luminance(canonical_contribution(i, x)).
fn mis_weight(i: u32, x: Reservoir, p_q: f32) -> f32 {
    let mode = frame.bias_mode;
    if mode == BIAS_NONE || (frame.flags & FLAG_PLANT_UNIFORM_WEIGHTS) != 0u {
        var m_total = 0.0;
        for (var j = 0u; j < input_count; j++) {
            m_total += input_m[j];
        }
        return input_m[i] / m_total;
    }
    if mode == BIAS_PAIRWISE {
        let k = input_count - 1u;
        if k == 0u {
            return 1.0;
        }
        let kf = f32(k);
        let m0 = input_m[0] / kf;
        if i != 0u {
            let pi = known_weight_target(i, i, x, p_q) * input_m[i];
            let p0 = known_weight_target(0u, i, x, p_q) * m0;
            return select(0.0, pi / (pi + p0), pi + p0 > 0.0) / kf;
        }
        let p0 = known_weight_target(0u, 0u, x, p_q) * m0;
        var sum = 0.0;
        for (var j = 1u; j <= k; j++) {
            let pj = weight_target(j, x) * input_m[j];
            sum += select(0.0, p0 / (pj + p0), pj + p0 > 0.0);
        }
        return sum / kf;
    }
    // naive, mis, hmis: one target per input.
    var numerator = 0.0;
    var denominator = 0.0;
    for (var j = 0u; j < input_count; j++) {
        var p = known_weight_target(j, i, x, p_q);
        if mode == BIAS_NAIVE {
            p = select(0.0, 1.0, p > 0.0);
        }
        let mp = input_m[j] * p;
        denominator += mp;
        if j == i {
            numerator = mp;
        }
    }
    return select(0.0, numerator / denominator, denominator > 0.0);
}

// Combines the inputs into one reservoir for the canonical surface (input 0). Under
// Shading::Inputs it also writes radiance[pixel] = sum_i m_i(X_i) W_i f(X_i) V(X_i), the
// expectation over the selection of the shaded output f(Y) V(Y) W (each input i is selected
// with probability w_i / w_sum and then shades to f(X_i) V(X_i) w_sum / p_hat_q(X_i)).
fn resample_inputs(rng: ptr<function, Rng>) -> Reservoir {
    var out = reservoir_empty();
    var p_selected = 0.0;
    var estimate = vec3<f32>(0.0);
    for (var i = 0u; i < input_count; i++) {
        let x = input_reservoir(i);
        var weight = 0.0;
        var p_q = 0.0;
        if x.light != NO_LIGHT && x.big_w > 0.0 {
            let f = canonical_contribution(i, x);
            p_q = luminance(f);
            if p_q > 0.0 {
                weight = mis_weight(i, x, p_q) * p_q * x.big_w;
                estimate += f * (weight / p_q);
            }
        }
        if reservoir_merge(&out, x, weight, x.m, rng_next_f32(rng)) {
            p_selected = p_q;
        }
    }
    reservoir_finalize_gris(&out, p_selected);
    if shades_inputs(frame) {
        radiance[input_pixels[0]] = vec4<f32>(estimate, 1.0);
    }
    return out;
}

// A uniformly random pixel offset in the disk of radius `radius` (never (0, 0)).
fn disk_neighbor(p: vec2<u32>, rng: ptr<function, Rng>, radius: f32) -> vec2<i32> {
    let r = radius * sqrt(rng_next_f32(rng));
    let phi = 2.0 * PI * rng_next_f32(rng);
    var offset = vec2<i32>(round(r * vec2<f32>(cos(phi), sin(phi))));
    if offset.x == 0 && offset.y == 0 {
        offset.x = select(-1, 1, rng_next_f32(rng) < 0.5);
    }
    return vec2<i32>(p) + offset;
}

fn inside_image(p: vec2<i32>) -> bool {
    return p.x >= 0 && p.y >= 0 && p.x < i32(frame.width) && p.y < i32(frame.height);
}
