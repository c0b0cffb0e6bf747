//! WGSL composition and validation.
//!
//! Every shader is embedded in the binary at compile time. A pass file pulls shared modules in
//! with `#import NAME` lines (`shaders/lib/NAME.wgsl`); each module is included once, at its
//! first import, dependencies first. This is the small textual preprocessor vello uses: the
//! modules share one namespace, so names stay readable in naga's errors and in reflection
//! (naga_oil would mangle them). [`compose`] + [`validate`] run in a CPU-only test for every
//! pass, so a broken shader fails `cargo test` on a machine without a GPU.

use std::collections::HashSet;

use thiserror::Error;

use crate::constants::Specialization;

macro_rules! wgsl_table {
    ($dir:literal: $($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shaders/", $dir, "/", $name, ".wgsl")))),*]
    };
}

/// Shared modules, `shaders/lib/*.wgsl`.
pub const LIBRARY: &[(&str, &str)] = wgsl_table!("lib":
    "types", "math", "rng", "bindings_scene", "bindings_frame", "bindings_reservoirs", "ray",
    "bvh2", "cwbvh", "hw", "bvh",
    "texture", "material", "brdf", "light_bvh", "light_sampler", "lights", "shading", "bsdf_sampling", "camera", "reservoir", "mis", "resampling", "history",
    "hit_surface", "bindings_path", "path", "environment", "block_tiles",
);

/// Test kernels, `shaders/tests/*.wgsl`: the GPU side of the GPU-vs-CPU kernel tests.
#[cfg(feature = "testing")]
pub const TEST_KERNELS: &[(&str, &str)] =
    wgsl_table!("tests": "traverse", "kernels", "mis_weights", "light_bvh_kernels");

/// The source of pass `name`, `shaders/passes/<name>.wgsl`.
#[macro_export]
macro_rules! pass_source {
    ($name:literal) => {
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shaders/passes/",
            $name,
            ".wgsl"
        ))
    };
}

#[derive(Debug, Error)]
pub enum ShaderError {
    #[error("no shader named `{0}`")]
    Unknown(String),
    #[error("{file}: `#import {module}`: no module shaders/lib/{module}.wgsl")]
    UnknownImport { file: String, module: String },
    #[error("shader `{name}` does not parse:\n{message}")]
    Parse { name: String, message: String },
    #[error("shader `{name}` does not validate:\n{message}")]
    Validate { name: String, message: String },
}

fn library_module(name: &str) -> Option<&'static str> {
    LIBRARY.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// The composed WGSL of test kernel file `name`.
#[cfg(feature = "testing")]
pub fn compose_test_kernel(name: &str) -> Result<String, ShaderError> {
    let source = TEST_KERNELS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
        .ok_or_else(|| ShaderError::Unknown(name.to_string()))?;
    compose_source(name, source)
}

/// Resolves the imports of a WGSL source, after the generated prelude of shared constants
/// ([`crate::constants::prelude`]) and the default specialization.
pub fn compose_source(name: &str, source: &str) -> Result<String, ShaderError> {
    compose_specialized(name, source, &Specialization::default())
}

/// Resolves the imports of a WGSL source, after the prelude of shared constants and of the
/// pipeline's specialization.
pub fn compose_specialized(
    name: &str,
    source: &str,
    spec: &Specialization,
) -> Result<String, ShaderError> {
    // WGSL wants its `enable` directives before every declaration.
    let mut out = String::new();
    if spec.bvh.is_hardware() {
        out.push_str("enable wgpu_ray_query;\n");
    }
    out.push_str(&crate::constants::prelude());
    out.push_str(&spec.prelude());
    let mut included = HashSet::new();
    append(name, source, spec, &mut included, &mut out)?;
    Ok(out)
}

/// The library module an import names: `bvh_layout` is the traversal of the specialization's
/// BVH layout.
fn resolve_import<'a>(module: &'a str, spec: &Specialization) -> &'a str {
    if module == "bvh_layout" {
        spec.bvh.name()
    } else {
        module
    }
}

fn append(
    file: &str,
    source: &str,
    spec: &Specialization,
    included: &mut HashSet<String>,
    out: &mut String,
) -> Result<(), ShaderError> {
    for line in source.lines() {
        if let Some(module) = line.trim().strip_prefix("#import ") {
            let module = resolve_import(module.trim(), spec);
            if included.insert(module.to_string()) {
                let text = library_module(module).ok_or_else(|| ShaderError::UnknownImport {
                    file: file.to_string(),
                    module: module.to_string(),
                })?;
                append(module, text, spec, included, out)?;
            }
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(())
}

/// Parses and validates composed WGSL with naga (the naga wgpu 30 uses): the module and what
/// validation learnt about it (which globals each entry point uses).
pub fn validate(
    name: &str,
    wgsl: &str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    let module = naga::front::wgsl::parse_str(wgsl).map_err(|e| ShaderError::Parse {
        name: name.to_string(),
        message: e.emit_to_string(wgsl),
    })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| ShaderError::Validate {
        name: name.to_string(),
        message: e.emit_to_string(wgsl),
    })?;
    Ok((module, info))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pass_composes_and_validates_with_every_bvh_layout() {
        for bvh in restir_bvh::BvhLayout::ALL {
            for scene in [0, crate::constants::SCENE_ALL] {
                let spec = Specialization {
                    bvh,
                    scene,
                    ..Default::default()
                };
                for pass in crate::passes::ALL {
                    let wgsl = compose_specialized(pass.name, pass.source, &spec).unwrap();
                    if let Err(e) = validate(pass.name, &wgsl) {
                        panic!("{bvh}, scene features {scene}: {e}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_bvh_layout_picks_the_traversal() {
        let source = "#import bvh\n";
        for (bvh, nodes, other) in [
            (restir_bvh::BvhLayout::Bvh2, "bvh_nodes[", "cwbvh_nodes["),
            (
                restir_bvh::BvhLayout::Cwbvh,
                "cwbvh_nodes[",
                "bvh_nodes[current",
            ),
            (
                restir_bvh::BvhLayout::Hw,
                "rayQueryProceed",
                "bvh_nodes[current",
            ),
        ] {
            let spec = Specialization {
                bvh,
                ..Default::default()
            };
            let wgsl = compose_specialized("x", source, &spec).unwrap();
            assert!(wgsl.contains(nodes) && !wgsl.contains(other), "{bvh}");
        }
    }

    #[cfg(feature = "testing")]
    #[test]
    fn every_test_kernel_composes_and_validates() {
        for (name, _) in TEST_KERNELS {
            let wgsl = compose_test_kernel(name).unwrap();
            if let Err(e) = validate(name, &wgsl) {
                panic!("{e}");
            }
        }
    }

    #[test]
    fn unknown_import_is_an_error() {
        let err = compose_source("x", "#import no_such_module\n").unwrap_err();
        assert!(err.to_string().contains("no_such_module"), "{err}");
    }

    #[test]
    fn a_broken_shader_fails_validation() {
        let wgsl =
            compose_source("broken", "#import types\nfn f() -> u32 { return 1.0; }\n").unwrap();
        assert!(validate("broken", &wgsl).is_err());
    }
}
