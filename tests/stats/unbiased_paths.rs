//! Unbiasedness with indirect light (`--max-depth 3`): ris and restir at the first bounce,
//! the path tracer after it, against a high-spp nee path trace of the same scene (the 4-light
//! Cornell box), by the criteria of tests/stats/unbiased.rs with the errors from 64 independent runs
//! of 4 iterations: the image mean within 0.5%, and 97% (not 99%) of the pixels within 3
//! combined standard errors. Indirect light is heavy-tailed (rare paths that find a light
//! late), so a few runs' mean is more often low than high: nee itself, against its own
//! 8192-iteration reference, puts 98% of the pixels within 3 SE and its mean 0.2% low, and the
//! test shows it. The planted biases below put 25-73% of the pixels within 3 SE.
//! restir is tested with its defaults and with reuse across iterations. A planted Russian
//! roulette that does not divide by the survival probability (from vertex 2), and the biased
//! mode `none` at the first bounce, must fail.

use crate::common;

use std::sync::{Mutex, OnceLock};

use crate::common::estimate::{self, Estimate};
use restir_gpu::{BiasMode, Method, RenderSettings, Renderer, RestirSettings};
use restir_scene::lights::LightTable;

const SIZE: u32 = 32;
const MAX_DEPTH: u32 = 3;
const RUNS: u32 = 64;
const SPP_PER_RUN: u32 = 4;
const REFERENCE_SPP: u32 = 8192;
/// Runs of a configuration that must FAIL (fewer runs weaken the check: a bias caught with
/// these is caught a fortiori with [`RUNS`]).
const PLANT_RUNS: u32 = 16;

fn settings(method: Method) -> RenderSettings {
    RenderSettings {
        width: SIZE,
        height: SIZE,
        method,
        max_depth: MAX_DEPTH,
        // No roulette: its 1/q weights make the few runs' estimates heavy-tailed (the
        // furnace tests of tests/gpu/paths.rs show the roulette unbiased).
        rr_start: MAX_DEPTH + 1,
        ..Default::default()
    }
}

fn renderer() -> &'static Mutex<Renderer> {
    static R: OnceLock<Mutex<Renderer>> = OnceLock::new();
    R.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cornell-box-4.gltf");
        let scene = restir_scene::load_path(std::path::Path::new(path)).unwrap();
        let lights = LightTable::build(&scene);
        Mutex::new(Renderer::new(common::gpu(), &scene, &lights).unwrap())
    })
}

fn reference() -> &'static Estimate {
    static REF: OnceLock<Estimate> = OnceLock::new();
    REF.get_or_init(|| {
        let s = RenderSettings {
            spp: REFERENCE_SPP,
            seed: 1_000_003,
            ..settings(Method::Nee)
        };
        common::committed_estimate(
            "unbiased_paths/lambert",
            "assets/cornell-box-4.gltf",
            &common::estimate_recipe(&s, "the bundled camera; materials as bundled"),
            || estimate::single(&mut renderer().lock().unwrap(), &s),
        )
    })
}

fn passes(name: &str, s: &RenderSettings) -> bool {
    passes_with(name, s, RUNS)
}

fn passes_with(name: &str, s: &RenderSettings, runs: u32) -> bool {
    let test = estimate::runs(&mut renderer().lock().unwrap(), s, runs, SPP_PER_RUN);
    estimate::agrees_within(name, &test, reference(), 0.97)
}

#[test]
fn the_path_traced_reference_is_sharp_and_has_indirect_light() {
    let r = reference();
    let (mut se, mut mean) = (0.0, 0.0);
    for i in 0..r.mean.len() {
        se += r.se[i][1];
        mean += r.mean[i][1];
    }
    assert!(
        se / mean < 0.05,
        "mean relative SE of the reference {}",
        se / mean
    );
    // Indirect light is a visible part of the image (the box's walls light each other).
    let direct = estimate::single(
        &mut renderer().lock().unwrap(),
        &RenderSettings {
            spp: 1024,
            seed: 9,
            max_depth: 1,
            ..settings(Method::Nee)
        },
    );
    let sum = |e: &Estimate| e.mean.iter().map(|m| m[1]).sum::<f64>();
    let gain = sum(r) / sum(&direct);
    eprintln!("max depth {MAX_DEPTH} / direct light: {gain:.3}");
    assert!(gain > 1.1, "indirect light adds only {gain}");
}

#[test]
fn ris_with_indirect_light_is_unbiased() {
    assert!(passes("ris, max depth 3", &settings(Method::ris())));
}

#[test]
fn restir_defaults_with_indirect_light_are_unbiased() {
    assert!(passes(
        "restir defaults, max depth 3",
        &settings(Method::Restir(RestirSettings::default()))
    ));
}

#[test]
fn restir_reusing_across_iterations_with_indirect_light_is_unbiased() {
    let s = settings(Method::Restir(RestirSettings {
        reuse_iterations: true,
        ..common::classic_restir()
    }));
    assert!(passes("restir mis + iterations, max depth 3", &s));
}

#[test]
fn a_planted_roulette_bias_is_caught() {
    let s = RenderSettings {
        rr_start: 2,
        planted_rr_bias: true,
        ..settings(Method::Restir(RestirSettings::default()))
    };
    assert!(!passes_with(
        "restir, planted roulette bias",
        &s,
        PLANT_RUNS
    ));
}

#[test]
fn restir_none_with_indirect_light_is_biased() {
    let s = settings(Method::Restir(RestirSettings {
        bias: BiasMode::None,
        ..common::classic_restir()
    }));
    assert!(!passes_with("restir none, max depth 3", &s, PLANT_RUNS));
}

#[test]
fn nee_runs_with_indirect_light_agree_with_the_reference() {
    assert!(passes("nee, max depth 3", &settings(Method::Nee)));
}
