//! Cities of a requested emitter count (`restir_lab::scenes::test_city`, `restir
//! generate-test-scene city SEED --emitters N`): within 5% of the count at 3,000, 10,000
//! and 100,000 over seeds of every placement, as exactly Lambertian, one-sided and cleanly
//! loading as the default cities, with no emitter-receiver gap below the float32 floor,
//! deterministic, and not the default city of the seed. Counts out of range are errors.

use crate::common::{emissive_count, gaps_below_floor};
use glam::Vec3;
use restir_lab::scenes::{test_city, test_scene, TestSceneKind, CITY_EMITTERS};
use restir_scene::{load_slice, Scene};

/// The city of `seed` with about `n` emitters, loaded, and its glTF text.
fn city(seed: u64, n: usize) -> (Scene, String) {
    let text = test_city(seed, n).unwrap().to_gltf_embedded();
    let scene = load_slice(text.as_bytes(), None)
        .unwrap_or_else(|e| panic!("city {seed} with {n} emitters does not load: {e}"));
    (scene, text)
}

/// Emissive quads: the emissive triangles over 2 (every city emitter is a quad).
fn quads(scene: &Scene) -> usize {
    emissive_count(scene) / 2
}

fn assert_clean(scene: &Scene, label: &str) {
    assert!(scene.warnings.is_empty(), "{label}: {:?}", scene.warnings);
    assert!(!scene.camera_is_default, "{label}: no camera");
    for m in &scene.materials {
        assert_eq!((m.metallic, m.specular_factor), (0.0, 0.0), "{label}");
        assert!(
            m.emission == Vec3::ZERO || !m.double_sided,
            "{label}: a two-sided emitter"
        );
    }
}

#[test]
fn counts_land_within_5_percent_and_gaps_stay_above_the_floor() {
    // Seeds of every placement (seed mod 4) and several forced features (seed mod 9).
    for seed in [0, 1, 2, 3, 5, 6, 7, 10] {
        for n in [3000, 10_000] {
            let label = format!("city {seed} with {n} emitters");
            let (scene, _) = city(seed, n);
            let got = quads(&scene);
            assert!(got.abs_diff(n) * 20 <= n, "{label}: {got} emissive quads");
            assert_clean(&scene, &label);
            if n == 3000 {
                let bad = gaps_below_floor(&scene);
                assert!(
                    bad.is_empty(),
                    "{label}: {} gaps below the floor, e.g. {}",
                    bad.len(),
                    bad[0].1
                );
            }
        }
    }
}

#[test]
fn a_100k_city_has_100k_emitters() {
    let (scene, _) = city(4, 100_000);
    let got = quads(&scene);
    assert!(got.abs_diff(100_000) <= 5000, "{got} emissive quads");
    assert_clean(&scene, "city 4 with 100000 emitters");
}

#[test]
fn density_cities_are_deterministic_and_differ_by_seed_count_and_from_the_default() {
    let (_, a) = city(9, 2000);
    let (_, b) = city(9, 2000);
    assert_eq!(a, b);
    let (_, other_seed) = city(10, 2000);
    let (_, other_count) = city(9, 2500);
    let default = test_scene(TestSceneKind::City, 9).to_gltf_embedded();
    assert!(a != other_seed && a != other_count && a != default);
}

#[test]
fn counts_out_of_range_are_errors() {
    for n in [0, CITY_EMITTERS.start() - 1, CITY_EMITTERS.end() + 1] {
        let err = test_city(1, n)
            .err()
            .unwrap_or_else(|| panic!("{n} was accepted"));
        assert!(err.to_string().contains("1000 to 1000000"), "{err}");
    }
}
