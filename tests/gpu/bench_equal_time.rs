//! `restir bench-equal-time` end to end at a tiny size: the bundled 400-light stage and a
//! generated 1000-emitter city at 32 x 32, Mitsuba 3 `direct` at 128 spp (its render time the
//! budget: enough for several nee iterations also where Mitsuba is fast, 6 ms for 16 spp on
//! a CI machine) against a 4096-spp Mitsuba reference, `nee` at that time and a planted bad method,
//! nee capped at 1 iteration. The table has a row per method (Mitsuba's first), a column per
//! scene, the time, T's variant, every variant's time and the noise-floor rows; Mitsuba's
//! relMSE is finite on both; on the stage the planted method ranks worse than nee and Mitsuba
//! by a wide margin (not on the city, whose near-emitter fireflies make a low-spp relMSE
//! erratic); every restir method has its GPU ms per iteration and per pass in the JSON and the
//! text. The first run plants a failing llvm_ad_rgb (`DRJIT_LIBLLVM_PATH` at no file: Dr.Jit
//! finds no libLLVM, as on a machine without one), so the bench must say so and fall back to
//! scalar_rgb; the rerun, with whatever libLLVM the machine has, reads the references from the
//! cache and takes T from the fastest variant that rendered (scalar_rgb at least: llvm_ad_rgb
//! is not required). Needs Mitsuba 3 (scripts/ensure-mitsuba.sh): a missing one is a failure,
//! never a skip.

use crate::common::cli::{restir as restir_command, run as restir};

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
    let bench = |no_llvm: bool| {
        let mut command = restir_command();
        if no_llvm {
            command.env("DRJIT_LIBLLVM_PATH", dir.join("no-libLLVM.so"));
        }
        let out = command
            .args([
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
            ])
            .output()
            .expect("running restir");
        let log = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "the bench failed:\n{log}");
        let table = String::from_utf8(out.stdout).unwrap();
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        (table, report, log)
    };
    let (table, report, log) = bench(true);

    // The relMSE table: header, separator, 3 method rows, the time, its variant, the
    // variants' times and the floor.
    let lines: Vec<&str> = table
        .lines()
        .skip_while(|l| !l.starts_with("| method |"))
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert_eq!(lines.len(), 10, "{table}");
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
            "T's variant",
            "llvm_ad_rgb mi.render (s)",
            "scalar_rgb mi.render (s)",
            "reference noise floor"
        ],
        "{table}"
    );
    for l in &lines {
        assert_eq!(l.matches('|').count(), 4, "{l}");
    }
    assert!(table.contains("nee s/iteration"), "{table}");
    // The planted failure: said in the table, the log and the JSON, and T is scalar_rgb's.
    assert_eq!(
        lines[6], "| T's variant | scalar_rgb | scalar_rgb |",
        "{table}"
    );
    assert_eq!(
        lines[7], "| llvm_ad_rgb mi.render (s) | failed | failed |",
        "{table}"
    );
    assert!(
        table.contains("**Mitsuba's llvm_ad_rgb failed on many-lights: T is scalar_rgb's time.**"),
        "{table}"
    );
    assert!(
        log.contains("llvm_ad_rgb: FAILED") && log.contains("so T is scalar_rgb's time"),
        "{log}"
    );
    // The GPU ms: a table with a cell per method (Mitsuba's "-"), then each method's passes.
    let gpu: Vec<&str> = table
        .lines()
        .skip_while(|l| !l.starts_with("GPU ms per iteration"))
        .filter(|l| l.starts_with('|'))
        .take(5)
        .collect();
    assert_eq!(gpu.len(), 5, "{table}");
    assert!(
        gpu[2].starts_with("| mitsuba-direct-128spp | - | - |"),
        "{table}"
    );
    for l in &gpu[3..] {
        let cells: Vec<&str> = l.split('|').map(str::trim).collect();
        for c in &cells[2..4] {
            assert!(c.parse::<f64>().unwrap() > 0.0, "{l}");
        }
    }
    assert!(table.contains("- many-lights / nee: "), "{table}");

    for scene in report["scenes"].as_array().unwrap() {
        let rel = |i: usize| scene["methods"][i]["rel_mse"].as_f64().unwrap();
        let t = scene["mitsuba_seconds"].as_f64().unwrap();
        assert_eq!(scene["mitsuba_variant"], "scalar_rgb", "{scene}");
        let variants = &scene["mitsuba_variants"];
        assert_eq!(variants[0]["variant"], "llvm_ad_rgb");
        assert!(variants[0]["render_s"].is_null() && variants[0]["used"] == false);
        let why = variants[0]["error"].as_str().unwrap();
        assert!(why.contains("llvm_ad_rgb") && why.contains("LLVM"), "{why}");
        assert_eq!(variants[1]["render_s"].as_f64(), Some(t), "{scene}");
        assert_eq!(variants[1]["used"], true);
        assert!(scene["methods"][0]["gpu_ms_per_iteration"].is_null());
        for m in &scene["methods"].as_array().unwrap()[1..] {
            let total = m["gpu_ms_per_iteration"].as_f64().unwrap();
            let passes = m["gpu_ms_per_pass_per_iteration"].as_object().unwrap();
            let sum: f64 = passes.values().map(|v| v.as_f64().unwrap()).sum();
            assert!(total > 0.0 && (sum - total).abs() <= 1e-9 * total, "{m}");
            assert_eq!(
                passes.len(),
                m["gpu_ms_per_pass_total"].as_object().unwrap().len(),
                "{m}"
            );
        }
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

    let (_, again, log) = bench(false);
    for scene in again["scenes"].as_array().unwrap() {
        assert_eq!(scene["reference"]["cached"], true, "{log}");
        // T is the fastest time of the variants that rendered, scalar_rgb at least.
        let t = scene["mitsuba_seconds"].as_f64().unwrap();
        let variants = scene["mitsuba_variants"].as_array().unwrap();
        let times: Vec<f64> = variants
            .iter()
            .filter_map(|v| v["render_s"].as_f64())
            .collect();
        assert!(variants[1]["render_s"].as_f64().is_some(), "{scene}");
        assert_eq!(
            times.iter().copied().fold(f64::INFINITY, f64::min),
            t,
            "{scene}"
        );
        let used: Vec<&serde_json::Value> = variants.iter().filter(|v| v["used"] == true).collect();
        assert_eq!(used.len(), 1, "{scene}");
        assert_eq!(used[0]["variant"], scene["mitsuba_variant"]);
        assert_eq!(used[0]["render_s"].as_f64(), Some(t));
    }
    std::fs::remove_dir_all(&dir).ok();
}
