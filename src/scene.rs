//! The scene a command renders: a glTF file, or the bundled Cornell box.

use std::path::Path;

use anyhow::{Context, Result};
use restir_scene::{LoadTimes, Scene};

/// The Cornell box that `restir render` draws when given no scene.
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../assets/cornell-box.gltf");

/// Loads a scene file, or the bundled Cornell box, and prints the loader's warnings.
pub fn load_scene(path: Option<&Path>) -> Result<Scene> {
    load_scene_timed(path).map(|(scene, _)| scene)
}

/// [`load_scene`], with the time each stage of the loader took.
pub fn load_scene_timed(path: Option<&Path>) -> Result<(Scene, LoadTimes)> {
    let (scene, times) = match path {
        Some(p) => {
            restir_scene::load_path_timed(p).with_context(|| format!("loading {}", p.display()))?
        }
        None => restir_scene::load_slice_timed(DEFAULT_SCENE, None)
            .context("loading the bundled Cornell box")?,
    };
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Ok((scene, times))
}

/// The scene's name in reports: its path, or `bundled cornell-box`.
pub fn scene_name(path: Option<&Path>) -> String {
    path.map_or_else(|| "bundled cornell-box".into(), |p| p.display().to_string())
}
