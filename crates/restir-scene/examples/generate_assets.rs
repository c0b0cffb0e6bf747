//! Writes the bundled scenes into `assets/` (or the folder given as the first argument) and
//! prints what each contains once loaded back. The `restir generate-assets` CLI command does
//! the same through `restir_scene::generate::write_bundled_assets`.
//!
//! `cargo run -p restir-scene --example generate_assets [-- DIR]`

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets"));
    for path in restir_scene::generate::write_bundled_assets(&dir)? {
        let scene = restir_scene::load_path(&path)?;
        let lights = restir_scene::lights::LightTable::build(&scene);
        println!(
            "{}: {} bytes, {} triangles, {} materials, {} lights, {} warnings",
            path.display(),
            std::fs::metadata(&path)?.len(),
            scene.triangles.len(),
            scene.materials.len(),
            lights.len(),
            scene.warnings.len()
        );
        for w in &scene.warnings {
            println!("  warning: {w}");
        }
    }
    Ok(())
}
