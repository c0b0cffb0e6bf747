//! `restir generate-test-scene`: the randomized test scenes from the command line.

use crate::common::cli::{restir, scratch};

#[test]
fn generate_test_scene_writes_the_generators_scene() {
    let dir = scratch("generate-test-scene");
    let path = dir.join("room.gltf");
    let out = restir()
        .args(["generate-test-scene", "room", "7", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let expected = restir_lab::scenes::test_scene(restir_lab::scenes::TestSceneKind::Room, 7)
        .to_gltf_embedded();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
    // An unknown kind is an error that names the kinds, and writes nothing.
    let bad = dir.join("bad.gltf");
    let out = restir()
        .args(["generate-test-scene", "castle", "1", "-o"])
        .arg(&bad)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("city, room, mixed"), "{err}");
    assert!(!bad.exists());
}
