//! What each iteration's pipelines are compiled for, as a function of the settings alone: the
//! bias-correction mode and the FLAG_* bits of [`Specialization`] (constants.rs), and the
//! steps of an iteration each with its pipeline's specialization. Apart from the frame loop so
//! that which setting turns on which flag is checked without a GPU.

use crate::{
    constants::{self, bias_code, BvhLayout, Specialization},
    passes::{self, Pass},
    schedule::{self, Step},
    settings::{LightSampler, Method, NeeStrategy, RenderSettings, Shading, Visibility},
};

/// A step of an iteration with, for a dispatch, its pass and the specialization its pipeline
/// is compiled for.
pub type SpecializedStep = (Step, Option<(&'static Pass, Specialization)>);

/// Whether iteration `iteration`'s reuse passes write the selection-averaged estimate that
/// `shade` then uses ([`Shading::Inputs`]): only when a reuse pass runs and the resampling
/// target includes visibility.
pub fn shades_inputs(s: &RenderSettings, iteration: u32) -> bool {
    let Method::Restir(r) = &s.method else {
        return false;
    };
    let reuses = r.spatial_passes > 0
        || (s.reuses_iterations() && iteration > 0)
        || (s.temporal && iteration == 0);
    reuses && r.shading == Shading::Inputs && r.shades_inputs()
}

/// The flags of the planted biases the settings ask for (none without the `testing`
/// feature, which alone has them).
#[cfg(feature = "testing")]
fn planted_flags(s: &RenderSettings) -> u32 {
    let restir = s.method.restir_settings().copied().unwrap_or_default();
    let p = restir.planted;
    [
        (p.uniform_weights, constants::FLAG_PLANT_UNIFORM_WEIGHTS),
        (
            p.no_weight_visibility,
            constants::FLAG_PLANT_NO_WEIGHT_VISIBILITY,
        ),
        (p.canonical_visible, constants::FLAG_PLANT_CANONICAL_VISIBLE),
        (
            p.no_temporal_rejection,
            constants::FLAG_PLANT_NO_TEMPORAL_REJECTION,
        ),
        (
            p.static_reprojection,
            constants::FLAG_PLANT_STATIC_REPROJECTION,
        ),
        (
            p.temporal_current_surfaces,
            constants::FLAG_PLANT_TEMPORAL_CURRENT_SURFACES,
        ),
        (
            p.block_tiles_pixel_pmf,
            constants::FLAG_PLANT_BLOCK_TILES_PIXEL_PMF,
        ),
        (s.planted_rr_bias, constants::FLAG_PLANT_RR_BIAS),
        (
            s.planted_short_shadow_rays,
            constants::FLAG_PLANT_SHORT_SHADOW_RAYS,
        ),
    ]
    .into_iter()
    .filter(|(on, _)| *on)
    .fold(0, |flags, (_, flag)| flags | flag)
}

#[cfg(not(feature = "testing"))]
fn planted_flags(_: &RenderSettings) -> u32 {
    0
}

/// What iteration `iteration`'s pipelines are compiled for (only whether it is the first
/// matters), before the scene's part: the BVH layout and the scene's feature bits are left
/// at their defaults for [`specialized_steps`] to fill in.
pub fn specialization(s: &RenderSettings, iteration: u32) -> Specialization {
    let restir = s.method.restir_settings().copied().unwrap_or_default();
    let mut flags = planted_flags(s);
    if s.pixel_centers {
        flags |= constants::FLAG_PIXEL_CENTERS;
    }
    flags |= match s.nee_strategy {
        NeeStrategy::Mis => 0,
        NeeStrategy::Light => constants::FLAG_NEE_LIGHT_ONLY,
        NeeStrategy::Bsdf => constants::FLAG_NEE_BSDF_ONLY,
    };
    if shades_inputs(s, iteration) {
        flags |= constants::FLAG_SHADE_INPUTS;
    }
    if let Some(r) = s.method.restir_settings() {
        if r.visibility == Visibility::Shade {
            flags |= constants::FLAG_UNSHADOWED;
        }
        if r.bsdf_candidates > 0 {
            flags |= constants::FLAG_BSDF_CANDIDATES;
        }
    }
    if s.uses_light_tiles() {
        flags |= constants::FLAG_LIGHT_TILES;
    }
    if s.light_sampler == LightSampler::Bvh {
        flags |= constants::FLAG_LIGHT_BVH;
    }
    Specialization {
        bias_mode: bias_code(restir.bias),
        flags,
        bvh: BvhLayout::default(),
        scene: 0,
    }
}

/// Whether `step` is a reuse pass: one that may write the estimate `Shading::Inputs` shades.
fn is_reuse(step: &Step) -> bool {
    step.pass().is_some_and(|p| {
        p == &passes::SPATIAL_REUSE || p == &passes::ITERATION_REUSE || p == &passes::TEMPORAL_REUSE
    })
}

/// The steps of iteration `iteration` ([`schedule::schedule`]), each dispatch with its
/// pipeline's specialization for a scene traced through a BVH of layout `bvh`, with feature
/// bits `scene`. Only the last reuse pass writes the estimate that `Shading::Inputs` shades,
/// so the earlier ones are compiled without FLAG_SHADE_INPUTS.
pub fn specialized_steps(
    s: &RenderSettings,
    iteration: u32,
    bvh: BvhLayout,
    scene: u32,
) -> Vec<SpecializedStep> {
    let spec = Specialization {
        bvh,
        scene,
        ..specialization(s, iteration)
    };
    let steps = schedule::schedule(s, iteration);
    let last_reuse = steps.iter().rposition(is_reuse);
    steps
        .into_iter()
        .enumerate()
        .map(|(i, step)| {
            let key = match &step {
                Step::Dispatch { pass, .. } => {
                    let mut spec = spec;
                    if is_reuse(&step) && Some(i) != last_reuse {
                        spec.flags &= !constants::FLAG_SHADE_INPUTS;
                    }
                    Some((*pass, spec))
                }
                _ => None,
            };
            (step, key)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{settings::RestirSettings, BiasMode};
    use constants::*;

    fn restir(r: RestirSettings) -> RenderSettings {
        RenderSettings {
            method: Method::Restir(r),
            ..Default::default()
        }
    }

    fn flags(s: &RenderSettings, iteration: u32) -> u32 {
        specialization(s, iteration).flags
    }

    #[test]
    fn the_defaults_compile_restirs_default_flags() {
        let s = RenderSettings::default();
        let spec = specialization(&s, 0);
        assert_eq!(
            spec.flags,
            FLAG_UNSHADOWED | FLAG_BSDF_CANDIDATES | FLAG_LIGHT_TILES
        );
        assert_eq!(spec.bias_mode, bias_code(BiasMode::Pairwise));
        assert_eq!((spec.bvh, spec.scene), (BvhLayout::default(), 0));
        assert_eq!(specialization(&s, 1), spec);
        // nee and ris have none of restir's flags.
        for method in [Method::Nee, Method::ris()] {
            let s = RenderSettings {
                method,
                ..Default::default()
            };
            assert_eq!(flags(&s, 0), 0, "{}", s.method.name());
        }
    }

    #[test]
    fn each_setting_sets_its_flag() {
        let base = RenderSettings {
            method: Method::Nee,
            ..Default::default()
        };
        let cases: Vec<(RenderSettings, u32)> = vec![
            (
                RenderSettings {
                    pixel_centers: true,
                    ..base.clone()
                },
                FLAG_PIXEL_CENTERS,
            ),
            (
                RenderSettings {
                    nee_strategy: NeeStrategy::Light,
                    ..base.clone()
                },
                FLAG_NEE_LIGHT_ONLY,
            ),
            (
                RenderSettings {
                    nee_strategy: NeeStrategy::Bsdf,
                    ..base.clone()
                },
                FLAG_NEE_BSDF_ONLY,
            ),
            (
                RenderSettings {
                    light_sampler: LightSampler::Bvh,
                    ..base.clone()
                },
                FLAG_LIGHT_BVH,
            ),
        ];
        for (s, flag) in cases {
            assert_eq!(flags(&s, 0), flag, "{s:?}");
        }
        let plain = RestirSettings {
            visibility: Visibility::Reuse,
            bsdf_candidates: 0,
            light_tiles: false,
            shading: Shading::Selected,
            ..Default::default()
        };
        assert_eq!(flags(&restir(plain), 0), 0);
        let cases = [
            (
                RestirSettings {
                    visibility: Visibility::Shade,
                    ..plain
                },
                FLAG_UNSHADOWED,
            ),
            (
                RestirSettings {
                    bsdf_candidates: 2,
                    ..plain
                },
                FLAG_BSDF_CANDIDATES,
            ),
            (
                RestirSettings {
                    light_tiles: true,
                    ..plain
                },
                FLAG_LIGHT_TILES,
            ),
            (
                RestirSettings {
                    shading: Shading::Inputs,
                    ..plain
                },
                FLAG_SHADE_INPUTS,
            ),
        ];
        for (r, flag) in cases {
            assert_eq!(flags(&restir(r), 0), flag, "{r:?}");
        }
        // With the light BVH, light tiles are the block tiles: both flags.
        let s = RenderSettings {
            light_sampler: LightSampler::Bvh,
            ..restir(RestirSettings {
                light_tiles: true,
                ..plain
            })
        };
        assert_eq!(flags(&s, 0), FLAG_LIGHT_BVH | FLAG_LIGHT_TILES);
        let s = restir(RestirSettings {
            bias: BiasMode::Naive,
            ..plain
        });
        assert_eq!(specialization(&s, 0).bias_mode, bias_code(BiasMode::Naive));
    }

    #[test]
    fn shading_the_inputs_needs_a_reuse_pass_in_the_iteration_and_a_mode_that_knows_the_weights() {
        let inputs = RestirSettings {
            shading: Shading::Inputs,
            spatial_passes: 0,
            ..Default::default()
        };
        // No reuse pass at all: shade the selected sample.
        let s = restir(inputs);
        assert!(!shades_inputs(&s, 0) && !shades_inputs(&s, 1));
        // Reuse across iterations: from the second iteration on, the first has no history.
        let s = restir(RestirSettings {
            reuse_iterations: true,
            ..inputs
        });
        assert!(!shades_inputs(&s, 0) && shades_inputs(&s, 1));
        assert_eq!(flags(&s, 0) | FLAG_SHADE_INPUTS, flags(&s, 1));
        // Reuse across frames: temporal_reuse in the first, iteration_reuse in the others.
        let s = RenderSettings {
            temporal: true,
            ..restir(inputs)
        };
        assert!(shades_inputs(&s, 0) && shades_inputs(&s, 1));
        // A spatial pass in every iteration.
        let s = restir(RestirSettings {
            spatial_passes: 1,
            ..inputs
        });
        assert!(shades_inputs(&s, 0) && shades_inputs(&s, 1));
        // The modes whose weights are unknown or do not sum to one.
        for bias in [BiasMode::None, BiasMode::PostMis] {
            let s = restir(RestirSettings {
                spatial_passes: 1,
                bias,
                ..inputs
            });
            assert!(!shades_inputs(&s, 0), "{bias:?}");
        }
        // Not restir's at all.
        let s = RenderSettings {
            method: Method::Nee,
            ..Default::default()
        };
        assert!(!shades_inputs(&s, 0));
    }

    #[test]
    fn only_the_last_reuse_pass_is_compiled_to_shade_the_inputs() {
        let s = RenderSettings {
            temporal: true,
            ..restir(RestirSettings {
                shading: Shading::Inputs,
                spatial_passes: 3,
                ..Default::default()
            })
        };
        for iteration in [0, 1] {
            let steps = specialized_steps(&s, iteration, BvhLayout::default(), SCENE_ALL);
            let reuse: Vec<u32> = steps
                .iter()
                .filter(|(step, _)| is_reuse(step))
                .map(|(_, key)| key.expect("a dispatch").1.flags & FLAG_SHADE_INPUTS)
                .collect();
            // temporal_reuse or iteration_reuse, then three spatial passes.
            assert_eq!(reuse, [0, 0, 0, FLAG_SHADE_INPUTS], "iteration {iteration}");
            for (step, key) in &steps {
                match (step, key) {
                    (Step::Dispatch { .. }, Some((pass, spec))) => {
                        assert_eq!(spec.scene, SCENE_ALL);
                        if !is_reuse(step) {
                            assert_ne!(spec.flags & FLAG_SHADE_INPUTS, 0, "{}", pass.name);
                        }
                    }
                    (Step::Dispatch { .. }, None) => panic!("a dispatch without a pipeline"),
                    (_, key) => assert!(key.is_none()),
                }
            }
        }
    }

    #[cfg(feature = "testing")]
    #[test]
    fn each_planted_bias_sets_its_flag() {
        use crate::settings::PlantedBias;
        let none = PlantedBias::default();
        let cases = [
            (
                PlantedBias {
                    uniform_weights: true,
                    ..none
                },
                FLAG_PLANT_UNIFORM_WEIGHTS,
            ),
            (
                PlantedBias {
                    no_weight_visibility: true,
                    ..none
                },
                FLAG_PLANT_NO_WEIGHT_VISIBILITY,
            ),
            (
                PlantedBias {
                    canonical_visible: true,
                    ..none
                },
                FLAG_PLANT_CANONICAL_VISIBLE,
            ),
            (
                PlantedBias {
                    no_temporal_rejection: true,
                    ..none
                },
                FLAG_PLANT_NO_TEMPORAL_REJECTION,
            ),
            (
                PlantedBias {
                    static_reprojection: true,
                    ..none
                },
                FLAG_PLANT_STATIC_REPROJECTION,
            ),
            (
                PlantedBias {
                    temporal_current_surfaces: true,
                    ..none
                },
                FLAG_PLANT_TEMPORAL_CURRENT_SURFACES,
            ),
            // Tiles without an apron change the tile plan, not the shaders.
            (
                PlantedBias {
                    no_apron: true,
                    ..none
                },
                0,
            ),
        ];
        let base = flags(&RenderSettings::default(), 0);
        for (planted, flag) in cases {
            let s = restir(RestirSettings {
                planted,
                ..Default::default()
            });
            assert_eq!(flags(&s, 0), base | flag, "{planted:?}");
        }
        let s = RenderSettings {
            planted_rr_bias: true,
            ..Default::default()
        };
        assert_eq!(flags(&s, 0), base | FLAG_PLANT_RR_BIAS);
        let s = RenderSettings {
            planted_short_shadow_rays: true,
            ..Default::default()
        };
        assert_eq!(flags(&s, 0), base | FLAG_PLANT_SHORT_SHADOW_RAYS);
    }
}
