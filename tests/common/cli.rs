//! Helpers of the tests that run the `restir` binary and read the EXRs it writes.
#![allow(dead_code)]

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
    process::Command,
};

use exr::prelude::*;

/// The `restir` binary of this build.
pub fn restir() -> Command {
    Command::new(env!("CARGO_BIN_EXE_restir"))
}

/// `restir ARGS`, run to its end.
pub fn run(args: &[&str]) -> std::process::Output {
    restir().args(args).output().expect("running restir")
}

/// `restir render` of the bundled scene at 8 x 8 and 1 spp into `dir/a.exr`, its
/// `--stats-json` in `dir/stats.json` (removed first, so a failed render leaves none).
pub fn tiny_render(dir: &Path) -> (Command, PathBuf) {
    let stats = dir.join("stats.json");
    let _ = std::fs::remove_file(&stats);
    let mut command = restir();
    command
        .args(["render", "-o"])
        .arg(dir.join("a.exr"))
        .args([
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "--stats-json",
        ])
        .arg(&stats);
    (command, stats)
}

/// The JSON file at `path` (a --stats-json or --json output).
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// A fresh, empty folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("restir-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names of the files in `dir`, sorted.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// What a file holds, every sample as bits: display window, data window (position, size),
/// text attributes, and (channel name, sample type, bits) in the file's order.
#[derive(Debug, PartialEq)]
pub struct Contents {
    pub display: IntegerBounds,
    pub data: (Vec2<i32>, Vec2<usize>),
    pub text: BTreeMap<String, String>,
    pub channels: Vec<(String, &'static str, Vec<u32>)>,
}

pub fn read_contents(path: &Path) -> Contents {
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .unwrap();
    assert_eq!(image.layer_data.len(), 1);
    let layer = &image.layer_data[0];
    let text = layer
        .attributes
        .other
        .iter()
        .filter_map(|(k, v)| match v {
            AttributeValue::Text(t) => Some((
                k.to_string(),
                String::from_utf8(t.bytes().to_vec()).unwrap(),
            )),
            _ => None,
        })
        .collect();
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let (kind, bits) = match &c.sample_data {
                FlatSamples::F16(v) => ("f16", v.iter().map(|s| s.to_bits() as u32).collect()),
                FlatSamples::F32(v) => ("f32", v.iter().map(|s| s.to_bits()).collect()),
                FlatSamples::U32(v) => ("u32", v.clone()),
            };
            (c.name.to_string(), kind, bits)
        })
        .collect();
    Contents {
        display: image.attributes.display_window,
        data: (layer.attributes.layer_position, layer.size),
        text,
        channels,
    }
}
