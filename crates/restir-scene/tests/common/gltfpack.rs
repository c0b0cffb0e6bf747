//! meshoptimizer's `gltfpack` (Debian package gltfpack, installed by .ci/run): the tests
//! that need compressed files make them from the bundled scenes and sample models with it.
//! A missing gltfpack fails those tests loudly; they never skip.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root (the folder above the test's crate that holds assets/; this file
/// is shared by the scene crate's tests and the workspace root's).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|p| p.join("assets/cornell-box.gltf").exists())
        .expect("the repository's assets/ folder")
        .to_path_buf()
}

/// The bundled scenes and sample models the compression tests pack, by name.
pub fn sources() -> Vec<(&'static str, PathBuf)> {
    let root = repo_root();
    let sample =
        |name: &str, file: &str| root.join("tests/data/gltf-samples").join(name).join(file);
    vec![
        ("cornell-box", root.join("assets/cornell-box.gltf")),
        ("cornell-box-13", root.join("assets/cornell-box-13.gltf")),
        ("sphere-grid", root.join("assets/sphere-grid.gltf")),
        ("many-lights", root.join("assets/many-lights.gltf")),
        ("BoxTextured", sample("BoxTextured", "BoxTextured.glb")),
        (
            "NormalTangentTest",
            sample("NormalTangentTest", "NormalTangentTest.glb"),
        ),
        (
            "NormalTangentMirrorTest",
            sample("NormalTangentMirrorTest", "NormalTangentMirrorTest.glb"),
        ),
        (
            "OrientationTest",
            sample("OrientationTest", "OrientationTest.glb"),
        ),
        (
            "TextureCoordinateTest",
            sample("TextureCoordinateTest", "TextureCoordinateTest.glb"),
        ),
        (
            "TextureTransformTest",
            sample("TextureTransformTest", "TextureTransformTest.gltf"),
        ),
        ("WaterBottle", sample("WaterBottle", "WaterBottle.gltf")),
    ]
}

/// Runs `gltfpack -i input -o dir/name.glb flags...` and returns the output's path. Panics
/// (with how to install it) when gltfpack is missing, and with its output when it fails.
pub fn pack(input: &Path, dir: &Path, name: &str, flags: &[&str]) -> PathBuf {
    let output = dir.join(format!("{name}.glb"));
    let result = Command::new("gltfpack")
        .arg("-i")
        .arg(input)
        .arg("-o")
        .arg(&output)
        .args(flags)
        .output();
    let result = match result {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => panic!(
            "gltfpack is not installed, and the compressed-glTF tests need it: install it with \
             `apt-get install -y gltfpack` (Debian/Ubuntu; .ci/run does)"
        ),
        Err(e) => panic!("cannot run gltfpack: {e}"),
    };
    assert!(
        result.status.success() && output.exists(),
        "gltfpack {flags:?} on {} failed: {}{}",
        input.display(),
        String::from_utf8_lossy(&result.stdout),
        String::from_utf8_lossy(&result.stderr)
    );
    output
}
