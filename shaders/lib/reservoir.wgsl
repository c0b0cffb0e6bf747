// Weighted reservoir sampling, the arithmetic of restir_math::Reservoir (the GPU-vs-CPU
// kernel test runs both on the same streams).
#import types

fn reservoir_empty() -> Reservoir {
    return Reservoir(NO_LIGHT, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0u);
}

// Streaming RIS step: candidate (light, u, v) with weight w = p_hat / p, selection uniform `xi`.
// Returns true when the candidate replaced the reservoir's sample.
fn reservoir_update(r: ptr<function, Reservoir>, light: u32, u: f32, v: f32, w: f32, xi: f32) -> bool {
    (*r).w_sum += w;
    (*r).m += 1.0;
    if w > 0.0 && xi * (*r).w_sum < w {
        (*r).light = light;
        (*r).u = u;
        (*r).v = v;
        return true;
    }
    return false;
}

// Generalised RIS step: input reservoir `s` enters with resampling weight `weight` and its
// confidence M = `m`.
fn reservoir_merge(r: ptr<function, Reservoir>, s: Reservoir, weight: f32, m: f32, xi: f32) -> bool {
    (*r).w_sum += weight;
    (*r).m += m;
    if weight > 0.0 && xi * (*r).w_sum < weight {
        (*r).light = s.light;
        (*r).u = s.u;
        (*r).v = s.v;
        return true;
    }
    return false;
}

// RIS: W = w_sum / (M p_hat(y)); p_hat(y) is kept.
fn reservoir_finalize_ris(r: ptr<function, Reservoir>, p_hat_y: f32) {
    (*r).p_hat = p_hat_y;
    if (*r).light != NO_LIGHT && p_hat_y > 0.0 && (*r).m > 0.0 {
        (*r).big_w = (*r).w_sum / ((*r).m * p_hat_y);
    } else {
        (*r).big_w = 0.0;
    }
}

// Generalised RIS (the MIS weights are inside the resampling weights): W = w_sum / p_hat(y);
// p_hat(y) is kept.
fn reservoir_finalize_gris(r: ptr<function, Reservoir>, p_hat_y: f32) {
    (*r).p_hat = p_hat_y;
    if (*r).light != NO_LIGHT && p_hat_y > 0.0 {
        (*r).big_w = (*r).w_sum / p_hat_y;
    } else {
        (*r).big_w = 0.0;
    }
}
