//! Every estimator against an independent renderer, block by block, on two scenes nobody here
//! wrote the renderer for (`tests/data/scenes/`: a city block with 40,000 emissive
//! triangles 8 cm in front of its facades, far from the origin, and a room lit by a thin
//! emissive box 0.27 under the ceiling), each with a Mitsuba 3 `direct` reference of 4096 spp
//! and its per-pixel standard error.
//!
//! The renders are made at half the references' 256 x 256 (a box-filtered pixel then covers
//! 2 x 2 of theirs exactly) and compared in blocks of 16 x 16 pixels (the references' 32 x 32):
//! each block's mean luminance must lie within z SE + 1% of the reference's, z the
//! Bonferroni threshold over every block the test compares (a correct renderer fails the test
//! with probability 1%), and the image means within z SE + 1%. nee's standard errors come from its
//! pixels' iterations (its pixels are independent), restir's from 32 independent runs (its
//! spatial reuse correlates neighbouring pixels).
//!
//! The shadow ray that ended a fraction of the distance short of the unmoved light point
//! (planted back with `planted_short_shadow_rays`) self-occluded near the emitters: it must fail
//! here, though the image mean of the room stays within a few per cent.

use crate::common;

use std::path::PathBuf;

use crate::common::estimate::{blocks_agree, blocks_of};
use restir_gpu::{LightSampler, Method, NeeStrategy, RenderSettings, Renderer};
use restir_lab::compare::{blocks::bonferroni_z, BlockImage, Reference};
use restir_scene::lights::LightTable;

/// The references' size, and the renders' (half of it).
const REFERENCE_SIZE: u32 = 256;
const SIZE: u32 = 128;
/// Blocks of the renders (the references' 32 x 32).
const BLOCK: u32 = 16;
const SPP: u32 = 256;
/// restir's runs (for its standard errors) and iterations per run: SPP in all.
const RESTIR_RUNS: u32 = 32;
/// Tolerances: relative, of each block and of the image mean.
const RELATIVE: f64 = 0.01;
const MEAN_TOLERANCE: f64 = 0.01;
/// The chance that a correct renderer fails a test.
const FAMILY_ALPHA: f64 = 0.01;

fn data(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenes")
        .join(file)
}

/// The Mitsuba reference of `name` as blocks of the renders' size.
fn mitsuba(name: &str) -> BlockImage {
    let reference = Reference::read_exr(&data(&format!("{name}.mitsuba.exr")))
        .unwrap()
        .with_standard_error_exr(&data(&format!("{name}.mitsuba.stderr.exr")))
        .unwrap();
    let k = REFERENCE_SIZE / SIZE;
    reference.blocks(BLOCK * k).at_resolution(SIZE, SIZE, BLOCK)
}

fn renderer(name: &str) -> Renderer {
    let scene = restir_scene::load_path(&data(&format!("{name}.gltf"))).unwrap();
    let lights = LightTable::build(&scene);
    Renderer::new(common::gpu(), &scene, &lights).unwrap()
}

fn settings(method: Method, nee_strategy: NeeStrategy) -> RenderSettings {
    RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: SPP,
        seed: 3,
        method,
        nee_strategy,
        ..Default::default()
    }
}

/// The estimators a scene must agree on: nee with each strategy, ris, the default restir, and
/// nee and restir with the light BVH.
/// Without nee's light sample alone where `light_alone` is false: on the city, whose shop
/// fronts hang a few cm above the sidewalk, G = cos cos / d^2 of a light sample near their
/// lower edge is unbounded and the light sample alone has a near-infinite variance (its
/// blocks' errors are underestimated at any affordable spp: at 128 x 128 and 4096 spp a block
/// is still 6.7% off). The MIS of nee, ris and restir bound it; the light half is tested on
/// the room here and against the BSDF half on the generated scenes (tests/stats/generated.rs).
fn estimators(light_alone: bool) -> Vec<(&'static str, RenderSettings)> {
    let mut e = vec![
        ("nee", settings(Method::Nee, NeeStrategy::Mis)),
        ("nee bsdf", settings(Method::Nee, NeeStrategy::Bsdf)),
        ("ris", settings(Method::ris(), NeeStrategy::Mis)),
        ("restir", settings(Method::restir(), NeeStrategy::Mis)),
    ];
    if light_alone {
        e.insert(1, ("nee light", settings(Method::Nee, NeeStrategy::Light)));
        e.push((
            "nee light bvh",
            bvh(settings(Method::Nee, NeeStrategy::Light)),
        ));
    }
    // The light BVH's samples and pmf (nee's MIS weights, restir's candidates).
    e.push(("nee bvh", bvh(settings(Method::Nee, NeeStrategy::Mis))));
    e.push((
        "restir bvh",
        bvh(settings(Method::restir(), NeeStrategy::Mis)),
    ));
    e
}

/// `s` with the light BVH's samples.
fn bvh(s: RenderSettings) -> RenderSettings {
    RenderSettings {
        light_sampler: LightSampler::Bvh,
        ..s
    }
}

/// The blocks of `s` (restir's from independent runs).
fn render_blocks(renderer: &mut Renderer, s: &RenderSettings) -> BlockImage {
    blocks_of(renderer, s, RESTIR_RUNS, BLOCK)
}

/// Every estimator against the Mitsuba reference of `name`.
fn agrees_with_mitsuba(name: &str, light_alone: bool) {
    let reference = mitsuba(name);
    let mut renderer = renderer(name);
    let configs = estimators(light_alone);
    let blocks = configs.len() * reference.mean.len();
    let z = bonferroni_z(blocks, FAMILY_ALPHA);
    let failed: Vec<&str> = configs
        .iter()
        .filter(|(label, s)| {
            let test = render_blocks(&mut renderer, s);
            !blocks_agree(
                &format!("{name}, {label}"),
                &test,
                &reference,
                z,
                RELATIVE,
                MEAN_TOLERANCE,
            )
        })
        .map(|(label, _)| *label)
        .collect();
    assert!(
        failed.is_empty(),
        "{name}: {failed:?} disagree with Mitsuba block by block"
    );
}

#[test]
fn thin_light_room_agrees_with_mitsuba_block_by_block() {
    agrees_with_mitsuba("thin-light-room", true);
}

#[test]
fn city_agrees_with_mitsuba_block_by_block() {
    agrees_with_mitsuba("city-debug", false);
}

#[test]
fn the_old_shadow_ray_fails_block_by_block() {
    for name in ["thin-light-room", "city-debug"] {
        let reference = mitsuba(name);
        let mut renderer = renderer(name);
        let s = RenderSettings {
            planted_short_shadow_rays: true,
            ..settings(Method::ris(), NeeStrategy::Mis)
        };
        let test = render_blocks(&mut renderer, &s);
        let z = bonferroni_z(reference.mean.len(), FAMILY_ALPHA);
        assert!(
            !blocks_agree(
                &format!("{name}, ris with the planted shadow ray"),
                &test,
                &reference,
                z,
                RELATIVE,
                MEAN_TOLERANCE
            ),
            "{name}: the planted shadow ray went unnoticed"
        );
    }
}
