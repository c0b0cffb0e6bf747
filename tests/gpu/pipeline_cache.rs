//! The persistent pipeline cache (`restir_gpu::pipeline_cache`) as a user meets it: a render
//! writes the file under RESTIR_CACHE_DIR, the next one loads it, and a corrupt file or a
//! directory that cannot be written never fails a render (one warning, then on without it).

use std::path::{Path, PathBuf};

use crate::common::cli::{files_in, scratch, tiny_render};

struct Run {
    ok: bool,
    stderr: String,
    stats: serde_json::Value,
}

/// A tiny render with its pipeline cache in `cache_dir`, and its `--stats-json`.
fn render(dir: &Path, cache_dir: &std::ffi::OsStr) -> Run {
    let (mut command, stats) = tiny_render(dir);
    let out = command.env("RESTIR_CACHE_DIR", cache_dir).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let stats = std::fs::read_to_string(&stats)
        .map(|s| serde_json::from_str(&s).unwrap())
        .unwrap_or(serde_json::Value::Null);
    Run {
        ok: out.status.success(),
        stderr,
        stats,
    }
}

fn cache_files(dir: &Path) -> Vec<PathBuf> {
    files_in(dir).into_iter().map(|f| dir.join(f)).collect()
}

/// The first render writes one cache file (whole: no temporary is left), the second loads what
/// the first saved; garbage in the file is ignored with a warning and the file written anew.
#[test]
fn the_cache_file_is_written_reused_and_survives_corruption() {
    let dir = scratch("pipeline-cache");
    let cache = dir.join("cache");
    let first = render(&dir, cache.as_os_str());
    assert!(first.ok, "{}", first.stderr);
    let report = &first.stats["pipeline_cache"];
    assert_eq!(report["state"], "empty", "{report}");
    let saved = report["saved_bytes"].as_u64().unwrap();
    assert!(saved > 0, "{report}");
    assert!(first.stats["seconds"]["compile"].as_f64().unwrap() > 0.0);
    let files = cache_files(&cache);
    assert_eq!(files.len(), 1, "{files:?}");
    let file = &files[0];
    assert_eq!(report["file"], file.to_str().unwrap());
    // Our 24-byte header, then the driver's data.
    assert_eq!(std::fs::metadata(file).unwrap().len(), saved + 24);

    let second = render(&dir, cache.as_os_str());
    assert!(second.ok, "{}", second.stderr);
    let report = &second.stats["pipeline_cache"];
    assert_eq!(report["state"], "loaded", "{report}");
    assert_eq!(report["loaded_bytes"].as_u64(), Some(saved));
    assert_eq!(cache_files(&cache), files);

    for garbage in [&b"not a cache at all"[..], &[0xff; 4096][..], b""] {
        std::fs::write(file, garbage).unwrap();
        let run = render(&dir, cache.as_os_str());
        assert!(run.ok, "{}", run.stderr);
        assert_eq!(run.stats["pipeline_cache"]["state"], "ignored");
        assert_eq!(run.stderr.matches("ignoring the pipeline cache").count(), 1);
        assert_eq!(std::fs::metadata(file).unwrap().len(), saved + 24);
        assert_eq!(cache_files(&cache), files);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A cache directory that cannot be made (its parent is a file: root too is refused) costs one
/// warning; RESTIR_CACHE_DIR=off turns the cache off without a word.
#[test]
fn an_unwritable_cache_dir_or_off_does_not_fail_a_render() {
    let dir = scratch("pipeline-cache-unwritable");
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, b"x").unwrap();
    let run = render(&dir, blocker.join("cache").as_os_str());
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(
        run.stderr
            .matches("cannot write the pipeline cache")
            .count(),
        1,
        "{}",
        run.stderr
    );
    assert_eq!(run.stats["pipeline_cache"]["state"], "empty");
    assert_eq!(run.stats["pipeline_cache"]["saved_bytes"], 0);

    let off = render(&dir, "off".as_ref());
    assert!(off.ok, "{}", off.stderr);
    assert!(!off.stderr.contains("pipeline cache"), "{}", off.stderr);
    assert_eq!(off.stats["pipeline_cache"], serde_json::Value::Null);
    assert_eq!(files_in(&dir), ["a-file", "a.exr", "stats.json"]);
    std::fs::remove_dir_all(&dir).unwrap();
}
