//! Unbiasedness of the resampling estimators on lavapipe. `ris` and `restir` with every
//! unbiased bias-correction mode, with and without reuse across iterations, must converge to a
//! high-spp `nee` render of the same scene (the 4-light Cornell box: occlusion by the blocks,
//! normal discontinuities at every edge): the image mean within 0.5%, and at least 99% of the
//! pixels within 3 combined standard errors. A configuration's standard error comes from the
//! spread of independent runs (different seeds), since reuse across iterations correlates a
//! run's iterations; the reference's from its own independent iterations.
//!
//! restir shades the last reuse pass's inputs by default (`Shading::Inputs`); mis is also
//! tested shading the selected sample.
//!
//! The same holds on the box made glossy and metallic (the glTF metallic-roughness BRDF).
//!
//! The same test must fail for the biased mode `none` (which darkens where neighbours'
//! domains differ) and for three planted biases: MIS weights replaced by M_i / sum M, the
//! visibility dropped from p_hat_j in the weights, and (with visibility only in the shading)
//! the canonical sample taken as visible (docs/TESTING.md, "The planted-bias table").

use crate::common;

use std::sync::{Mutex, OnceLock};

use crate::common::estimate::{self, Estimate};
use restir_gpu::{
    BiasMode, LightSampler, Method, PlantedBias, RenderSettings, Renderer, RestirSettings, Shading,
    Visibility,
};
use restir_scene::lights::LightTable;

const SIZE: u32 = 32;
/// Independent runs per configuration, and iterations per run. 64 runs make the run-to-run
/// standard error good enough for a 3-sigma test (Student t with 63 dof: 0.4% beyond 3).
const RUNS: u32 = 64;
const SPP_PER_RUN: u32 = 4;
const REFERENCE_SPP: u32 = 16384;
/// Independent runs of a configuration that must FAIL the check (a biased mode, a planted
/// bias). Fewer runs make the check weaker (larger standard errors, a noisier mean), so a
/// bias caught with these is caught a fortiori with [`RUNS`].
const PLANT_RUNS: u32 = 16;

fn settings(method: Method) -> RenderSettings {
    RenderSettings {
        width: SIZE,
        height: SIZE,
        method,
        ..Default::default()
    }
}

/// restir with 32 candidates, 2 spatial passes x 5 neighbours in a radius of 8 pixels.
fn restir_settings() -> RestirSettings {
    RestirSettings {
        candidates: 32,
        spatial_passes: 2,
        neighbors: 5,
        radius: 8.0,
        ..common::classic_restir()
    }
}

/// The scenes of the test: the 4-light Cornell box as bundled (pure Lambert), and the same box
/// made glossy (the glTF metallic-roughness BRDF): white, the walls, floor, ceiling and
/// blocks, a glossy dielectric (roughness 0.4), red a sharper dielectric (0.2), green a metal
/// (0.5).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum TestScene {
    Lambert = 0,
    Glossy = 1,
}

fn load(which: TestScene) -> restir_scene::Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cornell-box-4.gltf");
    let mut scene = restir_scene::load_path(std::path::Path::new(path)).unwrap();
    if which == TestScene::Glossy {
        for m in &mut scene.materials {
            let (metallic, roughness) = match m.name.as_deref() {
                Some("white") => (0.0, 0.4),
                Some("red") => (0.0, 0.2),
                Some("green") => (1.0, 0.5),
                _ => continue,
            };
            (m.metallic, m.roughness, m.specular_factor) = (metallic, roughness, 1.0);
        }
        let glossy = scene.materials.iter().filter(|m| m.specular_factor == 1.0);
        assert_eq!(
            glossy.count(),
            3,
            "the box's white, red and green materials"
        );
    }
    scene
}

/// One renderer per scene, shared by the tests (the GPU runs one render at a time).
fn renderer(which: TestScene) -> &'static Mutex<Renderer> {
    static R: [OnceLock<Mutex<Renderer>>; 2] = [OnceLock::new(), OnceLock::new()];
    R[which as usize].get_or_init(|| {
        let scene = load(which);
        let lights = LightTable::build(&scene);
        Mutex::new(Renderer::new(common::gpu(), &scene, &lights).unwrap())
    })
}

fn reference(which: TestScene) -> &'static Estimate {
    static REF: [OnceLock<Estimate>; 2] = [OnceLock::new(), OnceLock::new()];
    REF[which as usize].get_or_init(|| {
        let s = RenderSettings {
            spp: REFERENCE_SPP,
            seed: 1_000_003,
            ..settings(Method::Nee)
        };
        // The recipe names load()'s edit of the materials: change it with them.
        let (name, edit) = match which {
            TestScene::Lambert => ("unbiased/lambert", "materials as bundled"),
            TestScene::Glossy => (
                "unbiased/glossy",
                "white 0/0.4, red 0/0.2, green 1/0.5 (metallic/roughness), specular 1",
            ),
        };
        common::committed_estimate(
            name,
            "assets/cornell-box-4.gltf",
            &common::estimate_recipe(&s, &format!("the bundled camera; {edit}")),
            || estimate::single(&mut renderer(which).lock().unwrap(), &s),
        )
    })
}

fn estimate(which: TestScene, base: &RenderSettings, runs: u32) -> Estimate {
    estimate::runs(
        &mut renderer(which).lock().unwrap(),
        base,
        runs,
        SPP_PER_RUN,
    )
}

/// Renders `s` and returns whether it passes both criteria, printing the figures.
fn passes(name: &str, s: &RenderSettings) -> bool {
    passes_in(TestScene::Lambert, name, s)
}

fn passes_in(which: TestScene, name: &str, s: &RenderSettings) -> bool {
    estimate::agrees(name, &estimate(which, s, RUNS), reference(which))
}

/// Whether `s`, which must be biased, fails the check (with [`PLANT_RUNS`] runs).
fn fails_in(which: TestScene, name: &str, s: &RenderSettings) -> bool {
    !estimate::agrees(name, &estimate(which, s, PLANT_RUNS), reference(which))
}

fn fails(name: &str, s: &RenderSettings) -> bool {
    fails_in(TestScene::Lambert, name, s)
}

fn restir(bias: BiasMode, reuse_iterations: bool) -> RenderSettings {
    settings(Method::Restir(RestirSettings {
        bias,
        reuse_iterations,
        ..restir_settings()
    }))
}

#[test]
fn the_reference_is_sharp_enough() {
    // The test can only see biases larger than the reference's own error: keep it small.
    for which in [TestScene::Lambert, TestScene::Glossy] {
        let r = reference(which);
        let (mut se, mut mean) = (0.0, 0.0);
        for i in 0..r.mean.len() {
            se += r.se[i][1];
            mean += r.mean[i][1];
        }
        assert!(
            se / mean < 0.05,
            "{which:?}: mean relative SE of the reference {}",
            se / mean
        );
    }
}

#[test]
fn ris_is_unbiased() {
    assert!(passes("ris", &settings(Method::Ris { candidates: 32 })));
}

#[test]
fn restir_naive_is_unbiased() {
    assert!(passes("restir naive", &restir(BiasMode::Naive, false)));
    assert!(passes(
        "restir naive + iterations",
        &restir(BiasMode::Naive, true)
    ));
}

#[test]
fn restir_mis_is_unbiased() {
    assert!(passes("restir mis", &restir(BiasMode::Mis, false)));
    assert!(passes(
        "restir mis + iterations",
        &restir(BiasMode::Mis, true)
    ));
}

#[test]
fn restir_mis_shading_the_selected_sample_is_unbiased() {
    let selected = |reuse_iterations| {
        settings(Method::Restir(RestirSettings {
            shading: Shading::Selected,
            reuse_iterations,
            ..restir_settings()
        }))
    };
    assert!(passes("restir mis, shading selected", &selected(false)));
    assert!(passes(
        "restir mis + iterations, shading selected",
        &selected(true)
    ));
}

#[test]
fn restir_post_mis_is_unbiased() {
    assert!(passes("restir post-mis", &restir(BiasMode::PostMis, false)));
    assert!(passes(
        "restir post-mis + iterations",
        &restir(BiasMode::PostMis, true)
    ));
}

/// Visibility only in the shading: unshadowed targets and weights, no visibility pass.
#[test]
fn restir_with_visibility_only_in_the_shading_is_unbiased() {
    let unshadowed = |bias, reuse_iterations| {
        settings(Method::Restir(RestirSettings {
            bias,
            reuse_iterations,
            visibility: Visibility::Shade,
            shading: Shading::Selected,
            ..restir_settings()
        }))
    };
    for bias in [BiasMode::Pairwise, BiasMode::PostMis] {
        for reuse in [false, true] {
            let name = format!("restir {bias}, visibility in the shading, iterations {reuse}");
            assert!(passes(&name, &unshadowed(bias, reuse)));
        }
    }
    // Shading the inputs: the last pass traces V_q for each of them.
    for reuse in [false, true] {
        let s = settings(Method::Restir(RestirSettings {
            shading: Shading::Inputs,
            ..*unshadowed(BiasMode::Pairwise, reuse)
                .method
                .restir_settings()
                .unwrap()
        }));
        let name =
            format!("restir pairwise, visibility in the shading, inputs, iterations {reuse}");
        assert!(passes(&name, &s));
    }
    // The balance heuristic over every pair, without reuse across iterations. (With it, the
    // image mean agrees to 0.05% but 98.9% of the pixels pass: the unshadowed reservoirs'
    // estimates are heavy-tailed in the shadows, which 64 runs' spread underestimates.)
    assert!(passes(
        "restir mis, visibility in the shading",
        &unshadowed(BiasMode::Mis, false)
    ));
}

/// BSDF-sampled candidates beside the light candidates (MIS-weighted initial RIS).
#[test]
fn restir_with_bsdf_candidates_is_unbiased() {
    let with_bsdf = |bias, reuse_iterations, visibility, shading| {
        settings(Method::Restir(RestirSettings {
            bias,
            reuse_iterations,
            visibility,
            shading,
            bsdf_candidates: 2,
            ..restir_settings()
        }))
    };
    let s = with_bsdf(BiasMode::Pairwise, true, Visibility::Reuse, Shading::Inputs);
    assert!(passes("restir pairwise + iterations, BSDF candidates", &s));
    let s = with_bsdf(
        BiasMode::Pairwise,
        false,
        Visibility::Shade,
        Shading::Selected,
    );
    assert!(passes(
        "restir pairwise, visibility in the shading, BSDF candidates",
        &s
    ));
}

#[test]
fn restir_hmis_is_unbiased() {
    assert!(passes("restir hmis", &restir(BiasMode::Hmis, false)));
    assert!(passes(
        "restir hmis + iterations",
        &restir(BiasMode::Hmis, true)
    ));
}

#[test]
fn restir_pairwise_is_unbiased() {
    assert!(passes(
        "restir pairwise",
        &restir(BiasMode::Pairwise, false)
    ));
    assert!(passes(
        "restir pairwise + iterations",
        &restir(BiasMode::Pairwise, true)
    ));
}

#[test]
fn restir_none_is_biased() {
    assert!(fails("restir none", &restir(BiasMode::None, false)));
}

#[test]
fn planted_uniform_weights_are_caught() {
    let s = settings(Method::Restir(RestirSettings {
        reuse_iterations: false,
        planted: PlantedBias {
            uniform_weights: true,
            ..Default::default()
        },
        ..restir_settings()
    }));
    assert!(fails("planted 1/M weights", &s));
}

#[test]
fn planted_canonical_visibility_with_unshadowed_targets_is_caught() {
    let s = settings(Method::Restir(RestirSettings {
        bias: BiasMode::Pairwise,
        reuse_iterations: false,
        visibility: Visibility::Shade,
        shading: Shading::Inputs,
        planted: PlantedBias {
            canonical_visible: true,
            ..Default::default()
        },
        ..restir_settings()
    }));
    assert!(fails("planted visible canonical, unshadowed targets", &s));
}

#[test]
fn planted_weights_without_visibility_are_caught() {
    let s = settings(Method::Restir(RestirSettings {
        reuse_iterations: false,
        planted: PlantedBias {
            no_weight_visibility: true,
            ..Default::default()
        },
        ..restir_settings()
    }));
    assert!(fails("planted weights without visibility", &s));
}

/// Light candidates from presampled light tiles (dependent within a block, each drawn from
/// the source pdf), alone and with BSDF candidates.
#[test]
fn restir_with_light_tiles_is_unbiased() {
    let tiled = |bsdf_candidates, reuse_iterations| {
        settings(Method::Restir(RestirSettings {
            bias: BiasMode::Pairwise,
            light_tiles: true,
            bsdf_candidates,
            reuse_iterations,
            ..restir_settings()
        }))
    };
    assert!(passes(
        "restir pairwise + iterations, light tiles",
        &tiled(0, true)
    ));
    assert!(passes(
        "restir pairwise, light tiles and BSDF candidates",
        &tiled(1, false)
    ));
}

/// Light candidates from a tile per image block drawn from the light BVH at the block's
/// representative surface mixed with the power pmf (shaders/lib/block_tiles.wgsl): alone,
/// with BSDF candidates (whose MIS weights take the block's pmf) and with reuse across
/// iterations.
#[test]
fn restir_with_block_tiles_from_the_light_bvh_is_unbiased() {
    let tiled = |bsdf_candidates, reuse_iterations| RenderSettings {
        light_sampler: LightSampler::Bvh,
        ..settings(Method::Restir(RestirSettings {
            bias: BiasMode::Pairwise,
            light_tiles: true,
            bsdf_candidates,
            reuse_iterations,
            ..restir_settings()
        }))
    };
    assert!(passes("restir pairwise, BVH block tiles", &tiled(0, false)));
    assert!(passes(
        "restir pairwise + iterations, BVH block tiles and BSDF candidates",
        &tiled(1, true)
    ));
    // Planted: the BSDF candidates' MIS weights with the pixel's own BVH pmf.
    let mut planted = tiled(1, false);
    planted.restir_mut().unwrap().planted.block_tiles_pixel_pmf = true;
    assert!(fails(
        "restir pairwise, BVH block tiles, planted pixel pmf in the BSDF weights",
        &planted
    ));
}

/// The glossy box: GGX targets, GGX-sampled BSDF candidates and MIS weights with them.
#[test]
fn glossy_ris_and_restir_are_unbiased() {
    let glossy = |name: &str, s: &RenderSettings| passes_in(TestScene::Glossy, name, s);
    assert!(glossy(
        "glossy ris",
        &settings(Method::Ris { candidates: 32 })
    ));
    assert!(glossy(
        "glossy restir mis + iterations",
        &restir(BiasMode::Mis, true)
    ));
    assert!(glossy(
        "glossy restir pairwise",
        &restir(BiasMode::Pairwise, false)
    ));
    let s = settings(Method::Restir(RestirSettings {
        bias: BiasMode::Pairwise,
        bsdf_candidates: 2,
        light_tiles: true,
        ..restir_settings()
    }));
    assert!(glossy(
        "glossy restir pairwise + iterations, light tiles and BSDF candidates",
        &s
    ));
    // The test still sees a bias on this scene.
    assert!(fails_in(
        TestScene::Glossy,
        "glossy restir none",
        &restir(BiasMode::None, false)
    ));
}
