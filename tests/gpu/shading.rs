//! `Shading::Inputs` is the expectation of `Shading::Selected` over the last reuse pass's
//! selection. Both run the same reservoir chain (shading the inputs draws no random number),
//! so at the same seed:
//! - every pixel's luminance agrees to float precision: the target is the luminance and
//!   includes visibility, so luminance(f(Y) V(Y) W) = w_sum = sum_i m_i W_i luminance(f(X_i)),
//!   whichever input Y is; a dropped MIS weight, W or visibility in the inputs' sum breaks it;
//! - the colours differ, and the per-pixel variance over iterations falls (the colour of the
//!   one picked light is the noise that shading the inputs removes);
//! - the biased mode `none`, whose target has no visibility, shades the selected sample
//!   either way: the images are identical.
//!
//! On the 400-light stage (coloured lights, boxes and pillars that cast shadows), with the last
//! reuse pass a spatial one, and with it the pass of reuse across iterations.

use crate::common;

use restir_gpu::{
    BiasMode, Method, RenderOutput, RenderSettings, Renderer, RestirSettings, Shading,
};
use restir_scene::lights::{luminance, LightTable};

fn renderer() -> Renderer {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/many-lights.gltf");
    let scene = restir_scene::load_path(std::path::Path::new(path)).expect("load the stage");
    Renderer::new(common::gpu(), &scene, &LightTable::build(&scene)).expect("renderer")
}

fn base() -> RenderSettings {
    RenderSettings {
        width: 48,
        height: 48,
        spp: 4,
        seed: 11,
        method: Method::Restir(RestirSettings {
            radius: 8.0,
            ..common::classic_restir()
        }),
        ..Default::default()
    }
}

fn lum(p: &[f32; 4]) -> f64 {
    luminance(glam::Vec3::new(p[0], p[1], p[2])) as f64
}

fn variance_sum(o: &RenderOutput) -> f64 {
    o.variance.iter().flatten().map(|&v| v as f64).sum()
}

/// Renders `s` with both shadings and checks the identity; returns the ratio of the summed
/// per-pixel variances, inputs / selected.
fn check(r: &mut Renderer, name: &str, s: &RenderSettings) -> f64 {
    let mut render = |shading| {
        let mut settings = s.clone();
        settings.restir_mut().unwrap().shading = shading;
        r.render(&settings, &mut |_| {}).expect("render")
    };
    let inputs = render(Shading::Inputs);
    let selected = render(Shading::Selected);
    let (mut lit, mut coloured) = (0usize, 0usize);
    for (i, (a, b)) in inputs.mean.iter().zip(&selected.mean).enumerate() {
        let (la, lb) = (lum(a), lum(b));
        assert!(
            (la - lb).abs() <= 1e-4 * la.max(lb) + 1e-6,
            "{name}: pixel {i} has luminance {la} shading the inputs, {lb} the selected sample"
        );
        if lb > 1e-3 {
            lit += 1;
            let differs = (0..3).any(|c| (a[c] - b[c]).abs() as f64 > 1e-3 * lb);
            coloured += differs as usize;
        }
    }
    let variance_ratio = variance_sum(&inputs) / variance_sum(&selected);
    eprintln!(
        "{name}: {lit} lit pixels, {coloured} differ in colour; variance inputs / selected \
         {variance_ratio:.3}"
    );
    assert!(
        lit > inputs.mean.len() / 2 && coloured > lit * 9 / 10,
        "{name}: only {coloured} of {lit} lit pixels differ in colour between the shadings"
    );
    variance_ratio
}

#[test]
fn shading_the_inputs_is_the_selection_expectation() {
    let mut r = renderer();
    let spatial = check(&mut r, "mis, 2 spatial passes", &base());
    assert!(spatial < 0.7, "variance ratio {spatial}");
    let mut iterations_only = base();
    let restir = iterations_only.restir_mut().unwrap();
    restir.spatial_passes = 0;
    restir.bias = BiasMode::Pairwise;
    let temporal = check(
        &mut r,
        "pairwise, reuse across iterations only",
        &iterations_only,
    );
    assert!(temporal < 0.9, "variance ratio {temporal}");
}

#[test]
fn the_biased_mode_shades_the_selected_sample_either_way() {
    let mut r = renderer();
    let mut s = base();
    s.restir_mut().unwrap().bias = BiasMode::None;
    let a = r.render(&s, &mut |_| {}).expect("render");
    let mut selected = s.clone();
    selected.restir_mut().unwrap().shading = Shading::Selected;
    let b = r.render(&selected, &mut |_| {}).expect("render");
    assert!(a.mean == b.mean, "bias none: the shadings differ");
}
