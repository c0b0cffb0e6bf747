//! `restir bench-animation` end to end at a tiny size: the bundled 400-light stage at 32 x 32,
//! a 6-frame orbit scored at frames 3 and 5 against 256-spp nee references, restir with reuse
//! across frames and a planted bad method (nee's BSDF sample alone, 1 iteration per frame).
//! The JSON has both methods with a finite relMSE per scored frame, the planted method ranks
//! worse by a wide margin, and a rerun reads the references from the cache.

use crate::common::cli::run as restir;

#[test]
fn the_animation_bench_scores_frames_ranks_a_planted_method_worse_and_caches() {
    let dir = std::env::temp_dir().join(format!("restir-bench-animation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stage = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/many-lights.gltf");
    let (cache, json) = (dir.join("cache"), dir.join("bench.json"));
    let s = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    let bench = || {
        let out = restir(&[
            "bench-animation",
            "--scene",
            stage,
            "--width",
            "32",
            "--height",
            "32",
            "--frames",
            "6",
            "--first-scored",
            "3",
            "--score-every",
            "2",
            "--frame-seconds",
            "0.05",
            "--reference-spp",
            "256",
            "--cache",
            &s(&cache),
            "--json",
            &s(&json),
            "--method",
            "restir-temporal=--method restir --temporal",
            "--method",
            "planted=--method nee --nee-strategy bsdf --spp 1",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let table = String::from_utf8_lossy(&out.stdout).into_owned();
        (table, String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (table, _) = bench();
    assert!(
        table.contains("| restir-temporal |") && table.contains("| planted |"),
        "{table}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["scored_frames"], serde_json::json!([3, 5]));
    let methods = report["scenes"][0]["methods"].as_array().unwrap();
    let mean = |i: usize| {
        let errors = methods[i]["rel_mse"].as_array().unwrap();
        assert_eq!(errors.len(), 2);
        assert!(errors.iter().all(|e| e.as_f64().unwrap().is_finite()));
        methods[i]["mean_rel_mse"].as_f64().unwrap()
    };
    let (good, bad) = (mean(0), mean(1));
    assert!(bad > 3.0 * good, "planted {bad:.3e} vs restir {good:.3e}");
    assert_eq!(methods[1]["iterations_per_frame"].as_f64(), Some(1.0));
    for m in methods {
        let s = m["seconds_per_frame"].as_f64().unwrap();
        assert!(s > 0.0 && s.is_finite(), "{m}");
    }
    // The rerun renders no reference.
    let cached = std::fs::read_dir(&cache).unwrap().count();
    assert_eq!(cached, 4, "two frames' EXR and JSON");
    let (_, log) = bench();
    assert!(!log.contains("reference of frame"), "{log}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_temporal_method_other_than_restir_is_refused() {
    let out = restir(&[
        "bench-animation",
        "--method",
        "n=--method nee --temporal",
        "--frames",
        "4",
        "--first-scored",
        "2",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("restir"), "{err}");
}
