//! CPU-only checks of the host-shader contract: the prelude's constants are Rust's values, no
//! shader redefines one or hard-codes a workgroup size, and every binding a pass's WGSL
//! declares gets, from every schedule, a buffer of its kind and element size. Each check is a
//! function that returns the disagreements, so the tests can plant one and see it caught.

use crate::{
    constants,
    passes::{self, Pass},
    pipeline::check_binding,
    reflect::{self, EntryPoint},
    schedule::Step,
    settings::{Method, RenderSettings, RestirSettings},
    shaders,
};

/// The reflected interface of `main` of a pass source.
pub fn reflect_source(name: &str, source: &str) -> Result<EntryPoint, String> {
    reflect_source_for(name, source, Default::default())
}

/// The reflected interface of `main` of a pass source traversing a BVH of `bvh`.
pub fn reflect_source_for(
    name: &str,
    source: &str,
    bvh: crate::constants::BvhLayout,
) -> Result<EntryPoint, String> {
    let spec = crate::constants::Specialization {
        bvh,
        ..Default::default()
    };
    let wgsl = shaders::compose_specialized(name, source, &spec).map_err(|e| e.to_string())?;
    let (module, info) = shaders::validate(name, &wgsl).map_err(|e| e.to_string())?;
    reflect::reflect(name, &module, &info, passes::ENTRY_POINT).map_err(|e| e.to_string())
}

/// Shared constants that `source` defines itself (`const NAME`).
pub fn redefined_constants(source: &str) -> Vec<String> {
    let shared = constants::shared();
    source
        .lines()
        .filter_map(|l| l.trim().strip_prefix("const "))
        .filter_map(|rest| rest.split([':', ' ', '=']).next())
        .filter(|name| shared.iter().any(|(n, _)| n == name))
        .map(str::to_string)
        .collect()
}

/// Disagreements between a pass's reflected workgroup size and [`constants::WORKGROUP`].
pub fn workgroup_mismatch(pass: &Pass, source: &str) -> Result<(), String> {
    let ep = reflect_source(pass.name, source)?;
    if ep.workgroup_size != constants::WORKGROUP {
        return Err(format!(
            "{}: @workgroup_size {:?}, the host dispatches for {:?}",
            pass.name,
            ep.workgroup_size,
            constants::WORKGROUP
        ));
    }
    Ok(())
}

/// Every binding of `entry` checked against the buffer `step` gives it.
pub fn step_mismatches(entry: &EntryPoint, step: &Step) -> Vec<String> {
    let name = step.pass().map_or("copy", |p| p.name);
    entry
        .bindings
        .iter()
        .filter_map(|b| match step.resource(&b.name) {
            None => Some(format!("{name}: `{}` gets no buffer", b.name)),
            Some(res) => {
                let (kind, size) = res.layout();
                check_binding(b, &format!("{res:?}"), kind, size)
                    .err()
                    .map(|e| format!("{name}: `{}`: {e}", b.name))
            }
        })
        .collect()
}

/// Settings whose schedules cover every step the renderer records.
pub fn covering_settings() -> Vec<RenderSettings> {
    let restir = |reuse_iterations, spatial_passes| {
        Method::Restir(RestirSettings {
            reuse_iterations,
            spatial_passes,
            ..Default::default()
        })
    };
    [
        Method::Nee,
        Method::ris(),
        restir(true, 2),
        restir(false, 3),
        restir(true, 0),
        Method::Restir(RestirSettings {
            light_tiles: true,
            bsdf_candidates: 1,
            ..Default::default()
        }),
    ]
    .into_iter()
    .map(|method| RenderSettings {
        method,
        ..Default::default()
    })
    // Block light tiles from the light BVH, with a BSDF candidate.
    .chain([RenderSettings {
        method: Method::Restir(RestirSettings {
            light_tiles: true,
            bsdf_candidates: 1,
            ..Default::default()
        }),
        light_sampler: crate::LightSampler::Bvh,
        ..Default::default()
    }])
    // The path tracer's steps, after nee and after restir.
    .chain(
        [Method::Nee, Method::Restir(RestirSettings::default())].map(|method| RenderSettings {
            method,
            max_depth: 3,
            ..Default::default()
        }),
    )
    // Reuse across frames, with and without reuse across iterations.
    .chain([true, false].map(|reuse_iterations| RenderSettings {
        method: restir(reuse_iterations, 1),
        temporal: true,
        ..Default::default()
    }))
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{constants::Value, schedule};

    fn prelude_value(module: &naga::Module, name: &str) -> Option<u32> {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))?;
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => Some(v),
            _ => None,
        }
    }

    #[test]
    fn the_prelude_holds_the_rust_values() {
        let wgsl = shaders::compose_source("types", "#import types\n").unwrap();
        let (module, _) = shaders::validate("types", &wgsl).unwrap();
        for (name, Value::U32(v)) in constants::shared() {
            assert_eq!(prelude_value(&module, &name), Some(v), "{name}");
        }
        // The codes the renderer writes are the ones the shaders compare against.
        for mode in restir_math::gris::BiasMode::ALL {
            let name = format!(
                "BIAS_{}",
                mode.name().to_ascii_uppercase().replace('-', "_")
            );
            assert_eq!(
                prelude_value(&module, &name),
                Some(constants::bias_code(mode))
            );
        }
    }

    #[test]
    fn no_shader_redefines_a_shared_constant() {
        let sources = shaders::LIBRARY
            .iter()
            .map(|&(n, s)| (n, s))
            .chain(passes::ALL.iter().map(|p| (p.name, p.source)));
        #[cfg(feature = "testing")]
        let sources = sources.chain(shaders::TEST_KERNELS.iter().map(|&(n, s)| (n, s)));
        for (name, source) in sources {
            assert_eq!(redefined_constants(source), Vec::<String>::new(), "{name}");
        }
        // Planted: a module that keeps its own copy of a shared constant is found, and naga
        // rejects the double definition as well.
        let planted = "#import types\nconst NO_LIGHT: u32 = 0u;\n";
        assert_eq!(redefined_constants(planted), ["NO_LIGHT"]);
        let wgsl = shaders::compose_source("planted", planted).unwrap();
        assert!(shaders::validate("planted", &wgsl).is_err());
    }

    #[test]
    fn every_pass_has_the_shared_workgroup_size() {
        for pass in passes::ALL {
            workgroup_mismatch(pass, pass.source).unwrap();
        }
        // Planted: a pass that hard-codes its workgroup shape.
        let planted = passes::SHADE.source.replace(
            "@workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)",
            "@workgroup_size(8, 4, 1)",
        );
        assert_ne!(planted, passes::SHADE.source);
        let err = workgroup_mismatch(&passes::SHADE, &planted).unwrap_err();
        assert!(err.contains("[8, 4, 1]"), "{err}");
    }

    #[test]
    fn every_binding_of_every_step_gets_a_buffer_of_its_type() {
        let mut checked = 0;
        for bvh in crate::constants::BvhLayout::ALL {
            for s in covering_settings() {
                for iteration in [0, 1] {
                    for step in schedule::schedule(&s, iteration) {
                        let Some(pass) = step.pass() else { continue };
                        let entry = reflect_source_for(pass.name, pass.source, bvh).unwrap();
                        assert_eq!(step_mismatches(&entry, &step), Vec::<String>::new());
                        checked += entry.bindings.len();
                    }
                }
            }
        }
        assert!(checked > 50, "only {checked} bindings checked");
        // Every pass appears in some schedule.
        for pass in passes::ALL {
            let used = covering_settings().iter().any(|s| {
                [0, 1].into_iter().any(|iteration| {
                    schedule::schedule(s, iteration)
                        .iter()
                        .any(|st| st.pass().is_some_and(|p| p.name == pass.name))
                })
            });
            assert!(used, "{} is in no schedule", pass.name);
        }
    }

    #[test]
    fn a_swap_of_two_read_write_buffers_is_caught() {
        // In the schedule: spatial reuse writing into the G-buffer instead of a reservoir.
        let s = &covering_settings()[2];
        let step = schedule::schedule(s, 1)
            .into_iter()
            .find(|st| st.pass() == Some(&passes::SPATIAL_REUSE))
            .unwrap();
        let Step::Dispatch {
            pass,
            mut io,
            indirect,
        } = step
        else {
            unreachable!()
        };
        io[0].1 = schedule::Res::Surfaces;
        let swapped = Step::Dispatch { pass, io, indirect };
        let entry = reflect_source(pass.name, pass.source).unwrap();
        let errors = step_mismatches(&entry, &swapped);
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(errors[0].contains("reservoirs_out"), "{errors:?}");

        // In the WGSL: a shader that declares radiance and accumulators with each other's
        // types (both read-write storage).
        let planted = "#import types
@group(1) @binding(3) var<storage, read_write> radiance: array<Accumulator>;
@group(1) @binding(4) var<storage, read_write> accumulators: array<vec4<f32>>;
@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    radiance[gid.x].mean = vec4<f32>(1.0);
    accumulators[gid.x] = vec4<f32>(1.0);
}
";
        let entry = reflect_source("planted", planted).unwrap();
        let step = Step::Dispatch {
            pass: &passes::ACCUMULATE,
            io: vec![],
            indirect: None,
        };
        let errors = step_mismatches(&entry, &step);
        assert_eq!(errors.len(), 2, "{errors:?}");
    }

    #[test]
    fn reflection_lists_only_what_a_pass_uses() {
        let entry = reflect_source("initial_ris", passes::INITIAL_RIS.source).unwrap();
        let names: Vec<&str> = entry.bindings.iter().map(|b| b.name.as_str()).collect();
        assert!(names.contains(&"reservoirs_out") && names.contains(&"surfaces"));
        // initial_ris reads no neighbour, history or accumulator.
        for unused in ["reservoirs_neighbors", "previous_surfaces", "accumulators"] {
            assert!(!names.contains(&unused), "{unused} in {names:?}");
        }
        let out = entry.binding("reservoirs_out").unwrap();
        assert_eq!(out.kind, reflect::BindingKind::Storage { read_only: false });
        assert_eq!(out.element_size, 32);
    }
}
