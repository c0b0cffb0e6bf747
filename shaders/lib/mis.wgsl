// The MIS weights m_i(x) of generalised RIS, one function per bias mode, over numbers only:
// each input's confidence M_j and target value p_hat_j(x) at the sample x in question (input 0
// is the canonical one). The arithmetic of restir_math::gris::mis_weight, sum for sum; the
// GPU-vs-CPU kernel test (tests/gpu/kernels.rs) demands the same values. Formulas and why each
// mode is (un)biased: docs/ESTIMATORS.md, "Bias-correction modes".

// M_j and p_hat_j(x) of every input at one sample x.
struct WeightInputs {
    m: array<f32, MAX_INPUTS>,
    p: array<f32, MAX_INPUTS>,
    count: u32,
}

// none (biased) and the planted uniform weights: M_i / sum_j M_j.
fn weight_uniform(w: ptr<function, WeightInputs>, i: u32) -> f32 {
    var m_total = 0.0;
    for (var j = 0u; j < (*w).count; j++) {
        m_total += (*w).m[j];
    }
    return (*w).m[i] / m_total;
}

// naive (1/Z, with `indicator`) and mis/hmis (the balance heuristic):
// M_i p_i / sum_j M_j p_j, where p_j is [p_hat_j(x) > 0] for naive.
fn weight_balance(w: ptr<function, WeightInputs>, i: u32, indicator: bool) -> f32 {
    var numerator = 0.0;
    var denominator = 0.0;
    for (var j = 0u; j < (*w).count; j++) {
        var p = (*w).p[j];
        if indicator {
            p = select(0.0, 1.0, p > 0.0);
        }
        let mp = (*w).m[j] * p;
        denominator += mp;
        if j == i {
            numerator = mp;
        }
    }
    return select(0.0, numerator / denominator, denominator > 0.0);
}

// Pairwise MIS, neighbour i of k: a = M_i p_i, c = (M_0 / k) p_0, m_i = a / (a + c) / k.
fn weight_pairwise_neighbor(k: f32, m_canonical: f32, m_i: f32, p_canonical: f32, p_i: f32) -> f32 {
    let a = p_i * m_i;
    let c = p_canonical * (m_canonical / k);
    return select(0.0, a / (a + c), a + c > 0.0) / k;
}

// Pairwise MIS, the canonical input: m_0 = (1/k) sum_i c / (M_i p_i + c), c = (M_0 / k) p_0.
fn weight_pairwise_canonical(w: ptr<function, WeightInputs>) -> f32 {
    let k = (*w).count - 1u;
    if k == 0u {
        return 1.0;
    }
    let kf = f32(k);
    let c = (*w).p[0] * ((*w).m[0] / kf);
    var sum = 0.0;
    for (var j = 1u; j <= k; j++) {
        let a = (*w).p[j] * (*w).m[j];
        sum += select(0.0, c / (a + c), a + c > 0.0);
    }
    return sum / kf;
}

// m_i of input i under `bias_mode` (`uniform`: the biased mode none, or a planted 1/M). A
// pairwise neighbour's weight reads only p[0] and p[i].
fn weight_of(bias_mode: u32, uniform: bool, w: ptr<function, WeightInputs>, i: u32) -> f32 {
    if uniform {
        return weight_uniform(w, i);
    }
    if bias_mode == BIAS_PAIRWISE {
        if i != 0u {
            let k = f32((*w).count - 1u);
            return weight_pairwise_neighbor(k, (*w).m[0], (*w).m[i], (*w).p[0], (*w).p[i]);
        }
        return weight_pairwise_canonical(w);
    }
    return weight_balance(w, i, bias_mode == BIAS_NAIVE);
}
