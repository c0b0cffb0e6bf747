//! Writes one randomised test scene (`restir_lab::scenes::test_scene`) as a
//! self-contained .gltf (buffer embedded) and prints what it contains once loaded back.
//!
//! `cargo run -p restir-lab --example generate_test_scene -- KIND SEED OUT.gltf`
//!
//! KIND is one of `city`, `room`, `mixed`; SEED an unsigned integer.

use std::path::PathBuf;
use std::process::ExitCode;

use restir_lab::scenes::{test_scene, TestSceneKind};
use restir_scene::lights::{LightSource, LightTable};
use restir_scene::PunctualKind;

fn usage() -> String {
    let kinds: Vec<String> = TestSceneKind::ALL
        .iter()
        .map(|k| format!("  {:<6} {}", k.name(), k.description()))
        .collect();
    format!(
        "usage: generate_test_scene KIND SEED OUT.gltf\nkinds:\n{}",
        kinds.join("\n")
    )
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [kind, seed, out] = args.as_slice() else {
        return Err(usage());
    };
    let kind: TestSceneKind = kind.parse().map_err(|e| format!("{e}\n{}", usage()))?;
    let seed: u64 = seed
        .parse()
        .map_err(|e| format!("SEED `{seed}` is not an unsigned integer ({e})"))?;
    let out = PathBuf::from(out);
    let text = test_scene(kind, seed).to_gltf_embedded();
    std::fs::write(&out, &text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;

    let scene = restir_scene::load_path(&out).map_err(|e| e.to_string())?;
    let table = LightTable::build(&scene);
    let emissive = table
        .sources
        .iter()
        .filter(|s| matches!(s, LightSource::Triangle { .. }))
        .count();
    let count = |kind: fn(&PunctualKind) -> bool| {
        scene
            .punctual_lights
            .iter()
            .filter(|l| kind(&l.kind))
            .count()
    };
    let bounds = scene.bounds();
    let camera = &scene.camera;
    println!(
        "{} ({kind} seed {seed}): {} bytes",
        out.display(),
        text.len()
    );
    println!(
        "  {} triangles, {emissive} emissive, {} materials, {} textures",
        scene.triangles.len(),
        scene.materials.len(),
        scene.textures.len()
    );
    println!(
        "  punctual lights: {} point, {} spot, {} directional",
        count(|k| matches!(k, PunctualKind::Point)),
        count(|k| matches!(k, PunctualKind::Spot { .. })),
        count(|k| matches!(k, PunctualKind::Directional))
    );
    println!(
        "  bounds {:?} .. {:?} (centre {:?}, extent {:?})",
        bounds.min.to_array(),
        bounds.max.to_array(),
        bounds.center().to_array(),
        (bounds.max - bounds.min).to_array()
    );
    println!(
        "  camera at {:?} looking along {:?}, yfov {:.1} degrees",
        camera.position().to_array(),
        camera.forward().to_array(),
        camera.yfov.to_degrees()
    );
    println!("  {} warnings", scene.warnings.len());
    for w in &scene.warnings {
        println!("  warning: {w}");
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
