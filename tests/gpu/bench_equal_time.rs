//! `restir bench-equal-time` end to end at a tiny size: the bundled 400-light stage and a
//! generated 1000-emitter city at 32 x 32, Mitsuba 3 `direct` at 128 spp (its render time the
//! budget: enough for several nee iterations also where Mitsuba is fast, 6 ms for 16 spp on
//! a CI machine) against a 4096-spp Mitsuba reference, `nee` at that time and a planted bad method,
//! nee capped at 1 iteration. The table has a row per method (Mitsuba's first), a column per
//! scene, the time and noise-floor rows; Mitsuba's relMSE is finite on both; on the stage the
//! planted method ranks worse than nee and Mitsuba by a wide margin (not on the city, whose
//! near-emitter fireflies make a low-spp relMSE erratic); a rerun reads the references from
//! the cache. Needs Mitsuba 3 (scripts/ensure-mitsuba.sh): a missing one is a failure, never
//! a skip.

use crate::common::cli::run as restir;

#[test]
fn the_bench_ranks_a_planted_bad_method_worse_and_caches_its_reference() {
    let dir = std::env::temp_dir().join(format!("restir-bench-equal-time-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("city.gltf");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    let out = restir(&[
        "generate-test-scene",
        "city",
        "3",
        "--emitters",
        "1000",
        "-o",
        &s(&scene),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stage = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/many-lights.gltf");
    let (cache, json) = (dir.join("cache"), dir.join("bench.json"));
    let bench = || {
        let out = restir(&[
            "bench-equal-time",
            "--scene",
            stage,
            "--scene",
            &s(&scene),
            "--width",
            "32",
            "--height",
            "32",
            "--mitsuba-spp",
            "128",
            "--reference-spp",
            "4096",
            "--reference-passes",
            "4",
            "--cache",
            &s(&cache),
            "--method",
            "nee=--method nee",
            "--method",
            "one-iteration=--method nee --spp 1",
            "--json",
            &s(&json),
        ]);
        let log = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "the bench failed:\n{log}");
        let table = String::from_utf8(out.stdout).unwrap();
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        (table, report, log)
    };
    let (table, report, _) = bench();

    // The relMSE table: header, separator, 3 method rows, time and floor rows.
    let lines: Vec<&str> = table
        .lines()
        .skip_while(|l| !l.starts_with("| method |"))
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert_eq!(lines.len(), 7, "{table}");
    assert_eq!(lines[0], "| method | many-lights | city |");
    let rows: Vec<&str> = lines[2..]
        .iter()
        .map(|l| l.split('|').nth(1).unwrap().trim())
        .collect();
    assert_eq!(
        rows,
        [
            "mitsuba-direct-128spp",
            "nee",
            "one-iteration",
            "time T (s)",
            "reference noise floor"
        ],
        "{table}"
    );
    for l in &lines {
        assert_eq!(l.matches('|').count(), 4, "{l}");
    }
    assert!(table.contains("nee s/iteration"), "{table}");

    for scene in report["scenes"].as_array().unwrap() {
        let rel = |i: usize| scene["methods"][i]["rel_mse"].as_f64().unwrap();
        let t = scene["mitsuba_seconds"].as_f64().unwrap();
        assert!(rel(0).is_finite() && rel(0) > 0.0, "{scene}");
        assert!(t > 0.0 && t.is_finite(), "{t}");
        assert_eq!(scene["methods"][2]["iterations"], 1);
        assert!(
            scene["methods"][1]["iterations"].as_u64().unwrap() >= 4,
            "nee rendered too few iterations in T = {t} s: {scene}"
        );
        assert_eq!(scene["reference"]["cached"], false);
    }
    let stage = &report["scenes"][0];
    let rel = |i: usize| stage["methods"][i]["rel_mse"].as_f64().unwrap();
    let (mitsuba, nee, bad) = (rel(0), rel(1), rel(2));
    // 1 sample per pixel against 4 or more: relMSE several times larger.
    assert!(bad > 3.0 * nee && bad > 3.0 * mitsuba, "{stage}");
    // The reference's own noise is well below what it judges.
    let floor = stage["reference"]["noise_floor"].as_f64().unwrap();
    assert!(floor > 0.0 && floor < 0.1 * mitsuba, "{stage}");

    let (_, again, log) = bench();
    for scene in again["scenes"].as_array().unwrap() {
        assert_eq!(scene["reference"]["cached"], true, "{log}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
