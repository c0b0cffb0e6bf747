//! Variance of the estimators on the 400-light stage (`assets/many-lights.gltf`), measured as
//! `restir compare` measures it: relMSE = mean((a - b)^2 / (b^2 + 0.01)) against a high-spp
//! `nee` reference, at equal spp and at equal wall time.
//!
//! What is asserted (measured on lavapipe at 96 x 96, 8 spp):
//! - The reference's own noise, predicted from its per-pixel variance
//!   ([`compare::reference_noise_floor`]), agrees with the relMSE between it and an
//!   independent reference, and is under 10% of every equal-spp relMSE. It adds to every
//!   relMSE alike, so it can only make restir's ratio to nee look worse than it is.
//! - Equal spp, issue 3's thresholds: relMSE(ris) <= relMSE(nee) / 3 (measured 0.23), and
//!   relMSE(restir: mis, 2 passes x 5 neighbours) <= relMSE(nee) / 10, with reuse across
//!   iterations (measured 0.076) and without (0.065). This holds with the default shading,
//!   which shades the last reuse pass's inputs (`Shading::Inputs`); shading the one selected
//!   sample, restir reaches only 0.18 of nee, because the stage's lights are coloured and
//!   a luminance target leaves the colour of the picked light as noise. Shading the inputs
//!   must bring restir's relMSE to at most [`SHADING_GAIN_BOUND`] of the selected sample's
//!   (measured 0.44).
//! - Equal time: every estimator renders for the same budget. On lavapipe restir costs ~60x
//!   nee per iteration, so it loses to nee there (measured ~3x nee's relMSE), and on a GPU it
//!   may not: a speed is not asserted. What is asserted holds on any device: the budget is
//!   honoured, and each equal-time relMSE is what the equal-spp relMSE predicts for the
//!   iterations it got (relMSE x spp is constant), so that the equal-time comparison is the
//!   equal-spp one scaled by the measured cost per iteration.
//!
//! nee's relMSE is heavy-tailed (rare bright samples of close lights), so nee and ris are
//! averaged over several seeds; restir is rendered once (it is ~60x slower on lavapipe).
//! About 50 s on 2 cores with lavapipe.

use crate::common;

use std::{
    sync::{Mutex, OnceLock},
    time::Duration,
};

use restir_gpu::{BiasMode, Method, RenderSettings, Renderer, RestirSettings, Shading};
use restir_lab::compare::{self, Budget, Configuration, Reference, Row};
use restir_scene::lights::LightTable;

const SIZE: u32 = 96;
const SPP: u32 = 8;
const REFERENCE_SPP: u32 = 2048;
/// The independent reference that checks the predicted noise floor.
const CHECK_REFERENCE_SPP: u32 = 256;
/// Seeds over which the (cheap, heavy-tailed) nee and ris relMSEs are averaged.
const SEEDS: [u32; 4] = [1, 2, 3, 4];
/// 30 pixels (the default) is a third of this small image; 10 keeps the neighbours local.
const RADIUS: f32 = 10.0;
const TIME_BUDGET: Duration = Duration::from_secs(2);
/// relMSE(restir, shading the inputs) / relMSE(restir, shading the selected sample) at equal
/// spp must be below this.
const SHADING_GAIN_BOUND: f64 = 0.7;

fn base() -> RenderSettings {
    RenderSettings {
        width: SIZE,
        height: SIZE,
        seed: SEEDS[0],
        method: Method::Restir(RestirSettings {
            radius: RADIUS,
            ..common::classic_restir()
        }),
        ..Default::default()
    }
}

/// One renderer of the stage for the tests of this binary (the GPU renders one at a time),
/// its pipelines compiled before anything is timed.
fn renderer() -> &'static Mutex<Renderer> {
    static R: OnceLock<Mutex<Renderer>> = OnceLock::new();
    R.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/many-lights.gltf");
        let scene = restir_scene::load_path(std::path::Path::new(path)).expect("load the stage");
        let lights = LightTable::build(&scene);
        let mut r = Renderer::new(common::gpu(), &scene, &lights).expect("renderer");
        compare::warm_up(&mut r, &base(), &compare::standard_configurations()).expect("warm-up");
        Mutex::new(r)
    })
}

fn reference() -> &'static Reference {
    static REF: OnceLock<Reference> = OnceLock::new();
    REF.get_or_init(|| {
        Reference::render(&mut lock(), &base(), REFERENCE_SPP)
            .expect("reference")
            .0
    })
}

/// The renderer, still usable after another test panicked while holding it.
fn lock() -> std::sync::MutexGuard<'static, Renderer> {
    renderer().lock().unwrap_or_else(|e| e.into_inner())
}

fn measure(config: Configuration, budget: Budget, seed: u32) -> Row {
    // The reference first: its first use renders it, which takes the renderer.
    let reference = reference();
    let base = RenderSettings { seed, ..base() };
    compare::measure(&mut lock(), &base, config, budget, reference, 32)
        .expect("render")
        .0
}

/// relMSE averaged over [`SEEDS`].
fn mean_rel_mse(config: Configuration, spp: u32) -> f64 {
    SEEDS
        .iter()
        .map(|&s| measure(config, Budget::EqualSpp(spp), s).rel_mse)
        .sum::<f64>()
        / SEEDS.len() as f64
}

struct EqualSpp {
    nee: f64,
    ris: f64,
    /// restir mis, 2 passes x 5 neighbours, reuse across iterations, shading the inputs (the
    /// defaults).
    restir: Row,
    /// The same without reuse across iterations.
    restir_no_reuse: Row,
    /// The same as `restir`, shading the selected sample.
    restir_selected: Row,
}

fn equal_spp() -> &'static EqualSpp {
    static E: OnceLock<EqualSpp> = OnceLock::new();
    E.get_or_init(|| {
        let restir = |reuse, shading| {
            let config = Configuration::restir(BiasMode::Mis, reuse).with_shading(shading);
            measure(config, Budget::EqualSpp(SPP), SEEDS[0])
        };
        let e = EqualSpp {
            nee: mean_rel_mse(Configuration::nee(), SPP),
            ris: mean_rel_mse(Configuration::ris(), SPP),
            restir: restir(true, Shading::Inputs),
            restir_no_reuse: restir(false, Shading::Inputs),
            restir_selected: restir(true, Shading::Selected),
        };
        eprintln!(
            "equal spp ({SPP}): relMSE nee {:.4e}, ris {:.4e} ({:.3} of nee), reference noise \
             {:.2e}",
            e.nee,
            e.ris,
            e.ris / e.nee,
            reference().noise_floor.unwrap()
        );
        for row in [&e.restir, &e.restir_no_reuse, &e.restir_selected] {
            eprintln!(
                "  {:28} relMSE {:.4e} ({:.3} of nee, {:.2} s)",
                row.config.label(),
                row.rel_mse,
                row.rel_mse / e.nee,
                row.wall_s
            );
        }
        e
    })
}

#[test]
fn reference_noise_is_predicted_and_negligible() {
    let floor = reference()
        .noise_floor
        .expect("a rendered reference knows its variance");
    let base = RenderSettings {
        seed: 0xC0FF_EE00,
        ..base()
    };
    let (check, _) =
        Reference::render(&mut lock(), &base, CHECK_REFERENCE_SPP).expect("second reference");
    // Independent images: E[relMSE] = the sum of their noise floors.
    let predicted = floor + check.noise_floor.unwrap();
    let measured = compare::rel_mse(&check.mean, &reference().mean);
    eprintln!("reference noise: predicted {predicted:.4e}, measured {measured:.4e}");
    assert!(
        (0.6..1.6).contains(&(measured / predicted)),
        "two independent references differ by relMSE {measured:.4e}, their variances predict \
         {predicted:.4e}"
    );
    let e = equal_spp();
    let smallest = e
        .nee
        .min(e.ris)
        .min(e.restir.rel_mse)
        .min(e.restir_no_reuse.rel_mse);
    assert!(
        floor < 0.1 * smallest,
        "the reference's noise ({floor:.3e}) is not negligible against relMSE {smallest:.3e}: \
         raise REFERENCE_SPP"
    );
}

#[test]
fn equal_spp_resampling_beats_nee() {
    let e = equal_spp();
    assert!(
        e.ris <= e.nee / 3.0,
        "relMSE(ris) = {:.4e} is above relMSE(nee) / 3 = {:.4e}",
        e.ris,
        e.nee / 3.0
    );
    for row in [&e.restir, &e.restir_no_reuse] {
        assert!(
            row.rel_mse <= e.nee / 10.0,
            "relMSE({}) = {:.4e} is {:.3} of nee's {:.4e}",
            row.config.label(),
            row.rel_mse,
            row.rel_mse / e.nee,
            e.nee
        );
    }
    // Shading the inputs removes the colour noise of the selection, the bulk of the selected
    // sample's error on this stage of coloured lights.
    assert!(
        e.restir.rel_mse <= SHADING_GAIN_BOUND * e.restir_selected.rel_mse,
        "relMSE shading the inputs {:.4e}, the selected sample {:.4e}",
        e.restir.rel_mse,
        e.restir_selected.rel_mse
    );
    // Unbiased estimators: the image mean within a few percent of the reference's (nee's
    // own heavy tail makes its mean at 8 spp the loosest of the three).
    for (name, ratio) in [
        (
            "nee",
            measure(Configuration::nee(), Budget::EqualSpp(SPP), 9).luminance_ratio,
        ),
        (
            "ris",
            measure(Configuration::ris(), Budget::EqualSpp(SPP), 9).luminance_ratio,
        ),
        ("restir mis", e.restir.luminance_ratio),
    ] {
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "{name}: mean luminance {ratio:.4} of the reference's"
        );
    }
}

#[test]
fn equal_time_is_equal_spp_scaled_by_cost() {
    let e = equal_spp();
    let floor = reference().noise_floor.unwrap();
    let b = Budget::EqualTime(TIME_BUDGET);
    let nee = measure(Configuration::nee(), b, SEEDS[1]);
    let ris = measure(Configuration::ris(), b, SEEDS[1]);
    let restir = measure(Configuration::restir(BiasMode::Mis, true), b, SEEDS[1]);
    let budget = TIME_BUDGET.as_secs_f64();
    for row in [&nee, &ris, &restir] {
        eprintln!(
            "equal time ({budget} s): {:12} {:5} spp, {:.2} s, relMSE {:.4e} ({:.3} of nee)",
            row.config.label(),
            row.spp,
            row.wall_s,
            row.rel_mse,
            row.rel_mse / nee.rel_mse
        );
        // The loop stops before an iteration that, at the pace so far, would end past the
        // budget: it ends within about an iteration of the budget, on either side where the
        // pace varies.
        let per_iteration = row.wall_s / row.spp as f64;
        assert!(
            row.wall_s >= budget - 2.0 * per_iteration - 0.1
                && row.wall_s <= budget + per_iteration + 0.25,
            "{} ran {:.2} s for a {budget} s budget ({} iterations)",
            row.config.label(),
            row.wall_s,
            row.spp
        );
    }
    assert!(
        nee.spp > 4 * SPP && ris.spp > SPP,
        "nee and ris rendered only {} and {} iterations in {budget} s",
        nee.spp,
        ris.spp
    );
    // (relMSE - reference noise) x spp is the same at any budget: exactly for nee and ris,
    // whose iterations are independent, and nearly for restir (reuse across iterations
    // correlates them, with its M capped). Where the prediction is within a few times the
    // reference's own noise (a fast GPU renders thousands of iterations in the budget), the
    // reference cannot tell.
    for (row, at_equal_spp) in [(&nee, e.nee), (&ris, e.ris), (&restir, e.restir.rel_mse)] {
        let predicted = (at_equal_spp - floor) * SPP as f64 / row.spp as f64;
        let measured = row.rel_mse - floor;
        if predicted < 3.0 * floor {
            eprintln!(
                "{}: not checked, relMSE {predicted:.2e} predicted is below the reference's \
                 precision",
                row.config.label()
            );
            continue;
        }
        assert!(
            (0.5..2.0).contains(&(measured / predicted)),
            "{}: relMSE {measured:.4e} after {} iterations, the equal-spp measurement predicts \
             {predicted:.4e}",
            row.config.label(),
            row.spp
        );
    }
}
