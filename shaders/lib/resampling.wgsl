// Generalised RIS over a canonical reservoir and its neighbours' (Lin et al. 2022), with the
// bias-correction modes of docs/ESTIMATORS.md ("Generalised RIS", "Bias-correction modes"). A
// library with explicit state: the pass gathers a ReuseInputs (input 0 is the pixel's own,
// canonical, reservoir), calls `resample` with the ReuseParams of its frame, and writes the
// ReuseResult itself. The only other state it reads is the frame's: the reservoirs and
// surfaces the inputs name (the bridge functions `input_surface` and `input_reservoir`).
//
// Input i (sample X_i, weight W_i, confidence M_i, surface s_i) enters with resampling weight
//     w_i = m_i(X_i) * p_hat_q(X_i) * W_i,
// the output has W = w_sum / p_hat_q(Y) and M = sum M_i. In the unbiased modes every
// p_hat_j(x) in the weights includes the visibility from surface j (a shadow ray), and the
// resampling target p_hat_q is p_hat_q V_q, so the output sample is visible from q whenever
// W > 0.
#import types
#import math
#import rng
#import bindings_frame
#import bindings_reservoirs
#import reservoir
#import shading
#import mis

// The inputs of one resampling step. Only the pixel index and the (possibly capped) M of each
// input are kept; its reservoir and surface are read from the buffers when needed, which
// keeps the per-thread state small.
struct ReuseInputs {
    pixels: array<u32, MAX_INPUTS>,
    m: array<f32, MAX_INPUTS>,
    count: u32,
    // The neighbours' reservoirs and surfaces are the previous iteration's (iteration_reuse).
    neighbors_are_history: bool,
    // The canonical surface, read once: every input's target is evaluated on it.
    canonical: Surface,
}

// How a step weighs its inputs.
struct ReuseParams {
    bias_mode: u32,
    // The resampling target p_hat_q includes V_q (every unbiased mode unless unshadowed).
    target_uses_visibility: bool,
    // p_hat_j in the weights includes V_j (every unbiased mode, unless a test plants a bias).
    weights_use_visibility: bool,
    // Test only: m_i = M_i / sum M whatever the mode.
    uniform_weights: bool,
}

struct ReuseResult {
    reservoir: Reservoir,
    // sum_i m_i(X_i) W_i f(X_i) V(X_i): the selection's expectation of f(Y) V(Y) W, what
    // Shading::Inputs shades (each input i is selected with probability w_i / w_sum and then
    // shades to f(X_i) V(X_i) w_sum / p_hat_q(X_i)).
    estimate: vec3<f32>,
}

// The pipeline's parameters (compile-time constants: the driver drops the other modes' code).
fn reuse_params() -> ReuseParams {
    var p: ReuseParams;
    p.bias_mode = SPEC_BIAS_MODE;
    let unshadowed = (SPEC_FLAGS & FLAG_UNSHADOWED) != 0u;
    p.target_uses_visibility = SPEC_BIAS_MODE != BIAS_NONE && !unshadowed;
    p.weights_use_visibility = p.target_uses_visibility && (SPEC_FLAGS & FLAG_PLANT_NO_WEIGHT_VISIBILITY) == 0u;
    p.uniform_weights = SPEC_BIAS_MODE == BIAS_NONE || (SPEC_FLAGS & FLAG_PLANT_UNIFORM_WEIGHTS) != 0u;
    return p;
}

// The inputs with only the canonical reservoir of pixel `index`.
fn reuse_inputs(index: u32, m: f32, history_neighbors: bool) -> ReuseInputs {
    var inputs: ReuseInputs;
    inputs.pixels[0] = index;
    inputs.m[0] = m;
    inputs.count = 1u;
    inputs.neighbors_are_history = history_neighbors;
    inputs.canonical = load_surface(index);
    return inputs;
}

fn add_input(inputs: ptr<function, ReuseInputs>, pixel: u32, m: f32) {
    (*inputs).pixels[(*inputs).count] = pixel;
    (*inputs).m[(*inputs).count] = m;
    (*inputs).count += 1u;
}

fn input_surface(inputs: ptr<function, ReuseInputs>, i: u32) -> Surface {
    if i == 0u {
        return (*inputs).canonical;
    }
    if (*inputs).neighbors_are_history {
        return load_previous_surface((*inputs).pixels[i]);
    }
    return load_surface((*inputs).pixels[i]);
}

// The input's reservoir, with its M as the pass admitted it.
fn input_reservoir(inputs: ptr<function, ReuseInputs>, i: u32) -> Reservoir {
    var r: Reservoir;
    if i == 0u {
        r = reservoirs_canonical[(*inputs).pixels[0]];
    } else {
        r = reservoirs_neighbors[(*inputs).pixels[i]];
    }
    r.m = (*inputs).m[i];
    return r;
}

// hmis similarity heuristic (Bitterli et al. 2020): relative depth difference < 0.1 and
// normals within 25 degrees.
fn similar_surfaces(q: Surface, n: Surface) -> bool {
    return abs(n.depth - q.depth) < 0.1 * q.depth && dot(n.normal, q.normal) > 0.906307787;
}

// Whether neighbour surface `n` with reservoir `r` may enter the reuse of surface `q`.
fn admit_neighbor(params: ReuseParams, q: Surface, n: Surface, r: Reservoir) -> bool {
    if n.hit == 0u || r.m <= 0.0 {
        return false;
    }
    if params.bias_mode == BIAS_HMIS {
        return similar_surfaces(q, n);
    }
    return true;
}

// p_hat_j(x) as the weights see it: with visibility in the unbiased modes.
fn weight_target(inputs: ptr<function, ReuseInputs>, params: ReuseParams, j: u32, x: Reservoir, lp: LightPoint) -> f32 {
    return weight_target_at(params, input_surface(inputs, j), x, lp);
}

fn weight_target_at(params: ReuseParams, s: Surface, x: Reservoir, lp: LightPoint) -> f32 {
    if params.weights_use_visibility {
        return target_pdf_visible_at(s, x.light, lp);
    }
    return target_pdf_at(s, x.light, lp);
}

// p_hat_j(X_i) for the weights, reusing the values already known: the canonical target
// (p_q) and an input's own sample (its reservoir's p_hat), visible from its own surface
// whenever W_i > 0.
fn known_weight_target(inputs: ptr<function, ReuseInputs>, params: ReuseParams, j: u32, i: u32, x: Reservoir, lp: LightPoint, p_q: f32) -> f32 {
    if j == 0u && params.weights_use_visibility {
        return p_q;
    }
    if j == i {
        return x.p_hat;
    }
    return weight_target(inputs, params, j, x, lp);
}

// f * Le * G at the canonical surface of input i's sample x, times V except in the biased
// mode (whose target is unshadowed); its luminance is the resampling target p_hat_q. The
// canonical input's own sample needs no shadow ray: with W > 0 it is visible from q.
// Returned with the direction and distance, for a visibility test of the estimate.
fn canonical_contribution(inputs: ptr<function, ReuseInputs>, params: ReuseParams, i: u32, x: Reservoir, lp: LightPoint) -> Contribution {
    let s = input_surface(inputs, 0u);
    var c = contribution_at(s, x.light, lp);
    if !params.target_uses_visibility || i == 0u || luminance(c.value) <= 0.0 {
        return c;
    }
    if !visible(s, c) {
        c.value = vec3<f32>(0.0);
    }
    return c;
}

// m_i(X_i) for input i whose sample is x; p_q = luminance(canonical_contribution(i, x).value).
// Evaluates only the targets the mode needs: none for the uniform weights, two for a pairwise
// neighbour, every input's for the canonical pairwise weight and the balance modes.
fn mis_weight(inputs: ptr<function, ReuseInputs>, params: ReuseParams, i: u32, x: Reservoir, lp: LightPoint, p_q: f32) -> f32 {
    var w: WeightInputs;
    w.count = (*inputs).count;
    for (var j = 0u; j < w.count; j++) {
        w.m[j] = (*inputs).m[j];
    }
    if !params.uniform_weights {
        if params.bias_mode == BIAS_PAIRWISE && i != 0u {
            w.p[i] = known_weight_target(inputs, params, i, i, x, lp, p_q);
            w.p[0] = known_weight_target(inputs, params, 0u, i, x, lp, p_q);
        } else {
            for (var j = 0u; j < w.count; j++) {
                w.p[j] = known_weight_target(inputs, params, j, i, x, lp, p_q);
            }
        }
    }
    return weight_of(params.bias_mode, params.uniform_weights, &w, i);
}

// post-mis (Bitterli et al. 2020's unbiased algorithm with the balance heuristic): select
// with w_i = M_i p_hat_q(X_i) W_i, p_hat_q unshadowed, then evaluate only the selected
// Y = X_s at every input, one shadow ray each (none for s itself, visible from s since
// W_s > 0): W = w_sum m_s(Y) V_q(Y) / (M_s p_hat_q(Y)) with
// m_s(Y) = M_s p_hat_s(Y) V_s(Y) / sum_j M_j p_hat_j(Y) V_j(Y). K rays for K neighbours.
fn resample_post_selection(inputs: ptr<function, ReuseInputs>, params: ReuseParams, rng: ptr<function, Rng>) -> ReuseResult {
    var out = reservoir_empty();
    var p_selected = 0.0;
    var selected = 0u;
    for (var i = 0u; i < (*inputs).count; i++) {
        let x = input_reservoir(inputs, i);
        var weight = 0.0;
        var p_q = 0.0;
        if x.light != NO_LIGHT && x.big_w > 0.0 {
            p_q = target_pdf_at(input_surface(inputs, 0u), x.light, light_point(x.light, x.u, x.v));
            weight = x.m * p_q * x.big_w;
        }
        if reservoir_merge(&out, x, weight, x.m, rng_next_f32(rng)) {
            p_selected = p_q;
            selected = i;
        }
    }
    var result: ReuseResult;
    out.big_w = 0.0;
    out.p_hat = p_selected;
    result.estimate = vec3<f32>(0.0);
    if out.light != NO_LIGHT && p_selected > 0.0 {
        let lp = light_point(out.light, out.u, out.v);
        var w: WeightInputs;
        w.count = (*inputs).count;
        for (var j = 0u; j < w.count; j++) {
            w.m[j] = (*inputs).m[j];
            // Known without evaluating: p_hat_s(Y), the selected reservoir's own p_hat, and
            // the unshadowed p_hat_q(Y), the selection's.
            if j == selected {
                w.p[j] = input_reservoir(inputs, j).p_hat;
            } else if j == 0u && !params.weights_use_visibility {
                w.p[j] = p_selected;
            } else if !params.weights_use_visibility {
                w.p[j] = target_pdf_at(input_surface(inputs, j), out.light, lp);
            } else {
                w.p[j] = target_pdf_visible_at(input_surface(inputs, j), out.light, lp);
            }
        }
        // V_q(Y): known for the canonical's own sample, traced (in w.p[0]) otherwise.
        let visible_q = selected == 0u || !params.target_uses_visibility || w.p[0] > 0.0;
        if visible_q {
            let m_s = weight_balance(&w, selected, false);
            out.big_w = out.w_sum * m_s / (w.m[selected] * p_selected);
            let c = contribution_at(input_surface(inputs, 0u), out.light, lp);
            result.estimate = c.value * out.big_w;
        }
    }
    result.reservoir = out;
    return result;
}

// The share of input i's sample in the inputs' estimate of f V_q: f = f(X_i) at q, with
// V_q(X_i) traced where no target has (unshadowed targets, Shading::Inputs; see resample).
fn shaded_input(inputs: ptr<function, ReuseInputs>, params: ReuseParams, i: u32, c: Contribution) -> vec3<f32> {
    let planted = i == 0u && (SPEC_FLAGS & FLAG_PLANT_CANONICAL_VISIBLE) != 0u;
    if shades_inputs() && !params.target_uses_visibility && !planted {
        if !visible(input_surface(inputs, 0u), c) {
            return vec3<f32>(0.0);
        }
    }
    return c.value;
}

// resample for pairwise MIS, with every input's surface and sample read once and every
// target evaluated once: for neighbour i, p_hat_q(X_i) (which is also p_hat_0(X_i) in the
// weights) and p_hat_i(X_0) for the canonical weight; p_hat_i(X_i) is its reservoir's.
// The same numbers in the same order as the general path (mis_weight with
// weight_pairwise_*), so the same images bit for bit; the general path evaluates
// p_hat_0(X_i) twice and reads each neighbour's surface for every weight it enters.
fn resample_pairwise(inputs: ptr<function, ReuseInputs>, params: ReuseParams, rng: ptr<function, Rng>) -> ReuseResult {
    let count = (*inputs).count;
    let kf = f32(count - 1u);
    let s0 = (*inputs).canonical;
    let x0 = input_reservoir(inputs, 0u);
    var lp0: LightPoint;
    var p_q0 = 0.0;
    var c0: Contribution;
    if x0.light != NO_LIGHT && x0.big_w > 0.0 {
        lp0 = light_point(x0.light, x0.u, x0.v);
        c0 = canonical_contribution(inputs, params, 0u, x0, lp0);
        p_q0 = luminance(c0.value);
    }
    // The canonical's pairwise terms c / (M_j p_hat_j(X_0) + c), c = (M_0 / k) p_hat_q(X_0).
    let c_canonical = p_q0 * ((*inputs).m[0] / kf);
    var canonical_sum = 0.0;
    // Each neighbour's resampling weight, p_hat_q(X_i) and share of the estimate.
    var weight: array<f32, MAX_INPUTS>;
    var p_q: array<f32, MAX_INPUTS>;
    var share: array<vec3<f32>, MAX_INPUTS>;
    for (var i = 1u; i < count; i++) {
        let x = input_reservoir(inputs, i);
        let s = input_surface(inputs, i);
        weight[i] = 0.0;
        p_q[i] = 0.0;
        if p_q0 > 0.0 {
            let p_j = weight_target_at(params, s, x0, lp0);
            let a = p_j * (*inputs).m[i];
            canonical_sum += select(0.0, c_canonical / (a + c_canonical), a + c_canonical > 0.0);
        }
        if x.light != NO_LIGHT && x.big_w > 0.0 {
            let lp = light_point(x.light, x.u, x.v);
            let c = canonical_contribution(inputs, params, i, x, lp);
            p_q[i] = luminance(c.value);
            if p_q[i] > 0.0 {
                // p_hat_0(X_i) in the weights: p_hat_q(X_i) itself, unless a test leaves the
                // visibility out of the weights but not of the target.
                var p_0 = p_q[i];
                if params.target_uses_visibility && !params.weights_use_visibility {
                    p_0 = target_pdf_at(s0, x.light, lp);
                }
                let p_i = x.p_hat;
                let m_i = weight_pairwise_neighbor(kf, (*inputs).m[0], (*inputs).m[i], p_0, p_i);
                weight[i] = m_i * p_q[i] * x.big_w;
                share[i] = shaded_input(inputs, params, i, c) * (weight[i] / p_q[i]);
            }
        }
    }
    var out = reservoir_empty();
    var p_selected = 0.0;
    var estimate = vec3<f32>(0.0);
    weight[0] = 0.0;
    if p_q0 > 0.0 {
        let m_0 = select(1.0, canonical_sum / kf, count > 1u);
        weight[0] = m_0 * p_q0 * x0.big_w;
        estimate += shaded_input(inputs, params, 0u, c0) * (weight[0] / p_q0);
    }
    if reservoir_merge(&out, x0, weight[0], x0.m, rng_next_f32(rng)) {
        p_selected = p_q0;
    }
    for (var i = 1u; i < count; i++) {
        if p_q[i] > 0.0 {
            estimate += share[i];
        }
        let x = input_reservoir(inputs, i);
        if reservoir_merge(&out, x, weight[i], x.m, rng_next_f32(rng)) {
            p_selected = p_q[i];
        }
    }
    reservoir_finalize_gris(&out, p_selected);
    return ReuseResult(out, estimate);
}

// Combines the inputs into one reservoir for the canonical surface (input 0), and the
// selection-averaged estimate of its shading.
fn resample(inputs: ptr<function, ReuseInputs>, params: ReuseParams, rng: ptr<function, Rng>) -> ReuseResult {
    if params.bias_mode == BIAS_POST_MIS {
        return resample_post_selection(inputs, params, rng);
    }
    if params.bias_mode == BIAS_PAIRWISE && !params.uniform_weights {
        return resample_pairwise(inputs, params, rng);
    }
    var out = reservoir_empty();
    var p_selected = 0.0;
    var estimate = vec3<f32>(0.0);
    for (var i = 0u; i < (*inputs).count; i++) {
        let x = input_reservoir(inputs, i);
        var weight = 0.0;
        var p_q = 0.0;
        if x.light != NO_LIGHT && x.big_w > 0.0 {
            let lp = light_point(x.light, x.u, x.v);
            let c = canonical_contribution(inputs, params, i, x, lp);
            let f = c.value;
            p_q = luminance(f);
            if p_q > 0.0 {
                weight = mis_weight(inputs, params, i, x, lp, p_q) * p_q * x.big_w;
                // Unshadowed targets: the estimate of f V_q needs V_q(X_i) itself, for every
                // input of the last pass (no visibility pass has filtered even the canonical).
                estimate += shaded_input(inputs, params, i, c) * (weight / p_q);
            }
        }
        if reservoir_merge(&out, x, weight, x.m, rng_next_f32(rng)) {
            p_selected = p_q;
        }
    }
    reservoir_finalize_gris(&out, p_selected);
    return ReuseResult(out, estimate);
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
