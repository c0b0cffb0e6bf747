//! Region EXRs and `restir merge`, without a GPU: synthetic `RenderOutput`s (a distinct value
//! in every sample, some of them NaNs with payloads, negative zeros and subnormals) written as
//! regions read back exactly; the parts of uneven strip and grid tilings merge bit for bit
//! into the image `write_exr` writes whole; every kind of bad set of parts is an error that
//! names the problem and leaves no file behind.

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
};

use crate::common::cli::{files_in, read_contents, restir, scratch};
use exr::prelude::*;
use restir::output::write_exr;
use restir_gpu::{RayCounts, RenderOutput};

const W: u32 = 37;
const H: u32 = 29;
const SETTINGS: &str = r#"{"spp":16,"seed":0,"method":"restir","scene":"sc\u00e8ne ü"}"#;

/// Sample `c` of pixel `i`: distinct everywhere, with a few values whose bits a lossy path
/// would change (NaN payloads, -0, subnormals).
fn value(i: usize, c: usize) -> f32 {
    match (i * 11 + c) % 97 {
        3 => f32::from_bits(0x7fc0_1234 + i as u32),
        5 => -0.0,
        7 => f32::from_bits(1 + i as u32),
        _ => i as f32 * 0.37 + c as f32 * 1000.0 - 250.0,
    }
}

/// The full synthetic image, `iterations` iterations.
fn synthetic(width: u32, height: u32, iterations: u32) -> RenderOutput {
    let n = (width * height) as usize;
    RenderOutput {
        width,
        height,
        full_width: width,
        full_height: height,
        origin: [0, 0],
        iterations,
        mean: (0..n)
            .map(|i| [value(i, 0), value(i, 1), value(i, 2), value(i, 3)])
            .collect(),
        variance: (0..n).map(|i| [value(i, 4); 3]).collect(),
        albedo: (0..n)
            .map(|i| [value(i, 5), value(i, 6), value(i, 7)])
            .collect(),
        normal: (0..n)
            .map(|i| [value(i, 8), value(i, 9), value(i, 10)])
            .collect(),
        depth: (0..n).map(|i| value(i, 11)).collect(),
        rays: RayCounts::default(),
        gpu_ms: BTreeMap::new(),
        render_seconds: 0.0,
        compile_seconds: 0.0,
        tiles: None,
        pixel_iterations: 0,
        motion: Vec::new(),
        history_inputs: Vec::new(),
    }
}

/// The region of `full` at (x0, y0), `w` x `h`, as a region render returns it.
fn region(full: &RenderOutput, x0: u32, y0: u32, w: u32, h: u32) -> RenderOutput {
    fn crop<T: Copy>(v: &[T], full_w: u32, x0: u32, y0: u32, w: u32, h: u32) -> Vec<T> {
        (y0..y0 + h)
            .flat_map(|y| (x0..x0 + w).map(move |x| (y * full_w + x) as usize))
            .map(|i| v[i])
            .collect()
    }
    let fw = full.width;
    RenderOutput {
        width: w,
        height: h,
        origin: [x0, y0],
        mean: crop(&full.mean, fw, x0, y0, w, h),
        variance: crop(&full.variance, fw, x0, y0, w, h),
        albedo: crop(&full.albedo, fw, x0, y0, w, h),
        normal: crop(&full.normal, fw, x0, y0, w, h),
        depth: crop(&full.depth, fw, x0, y0, w, h),
        ..full.clone()
    }
}

fn bits(values: impl Iterator<Item = f32>) -> Vec<u32> {
    values.map(f32::to_bits).collect()
}

#[test]
fn a_region_exr_reads_back_exactly() {
    let dir = scratch("region");
    let full = synthetic(W, H, 7);
    let part = region(&full, 3, 2, 5, 4);
    let path = dir.join("part.exr");
    write_exr(&path, &part, true, SETTINGS).unwrap();
    let got = read_contents(&path);
    assert_eq!(got.display, IntegerBounds::new((0, 0), (37, 29)));
    assert_eq!(got.data, (Vec2(3, 2), Vec2(5, 4)));
    let text: Vec<(&str, &str)> = got
        .text
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    assert_eq!(
        text,
        [("restir.iterations", "7"), ("restir.settings", SETTINGS)]
    );
    let mut want = vec![
        ("A", bits(part.mean.iter().map(|p| p[3]))),
        ("B", bits(part.mean.iter().map(|p| p[2]))),
        ("G", bits(part.mean.iter().map(|p| p[1]))),
        ("R", bits(part.mean.iter().map(|p| p[0]))),
        ("depth.Z", bits(part.depth.iter().copied())),
    ];
    for (c, name) in ["albedo.R", "albedo.G", "albedo.B"].into_iter().enumerate() {
        want.push((name, bits(part.albedo.iter().map(|p| p[c]))));
    }
    for (c, name) in ["normal.X", "normal.Y", "normal.Z"].into_iter().enumerate() {
        want.push((name, bits(part.normal.iter().map(|p| p[c]))));
    }
    want.sort();
    let got_channels: Vec<(&str, Vec<u32>)> = got
        .channels
        .iter()
        .map(|(n, kind, b)| {
            assert_eq!(*kind, "f32");
            (n.as_str(), b.clone())
        })
        .collect();
    assert_eq!(got_channels, want);

    // The whole image: data window = display window, as before regions.
    write_exr(&dir.join("full.exr"), &full, false, SETTINGS).unwrap();
    let whole = read_contents(&dir.join("full.exr"));
    assert_eq!(whole.data, (Vec2(0, 0), Vec2(37, 29)));
    assert_eq!(whole.display, IntegerBounds::new((0, 0), (37, 29)));
    assert_eq!(whole.channels.len(), 4);

    // A region that does not fit its image is refused, and nothing is written.
    let bad = RenderOutput {
        origin: [33, 0],
        ..part
    };
    let err = write_exr(&dir.join("bad.exr"), &bad, true, SETTINGS).unwrap_err();
    assert!(format!("{err:#}").contains("not inside"), "{err:#}");
    assert_eq!(files_in(&dir), ["full.exr", "part.exr"]);
}

/// Pixel rectangles (x0, y0, w, h).
type Rects = Vec<(u32, u32, u32, u32)>;

/// Full-width strips of these heights, top to bottom.
fn strips(heights: &[u32]) -> Rects {
    let mut y = 0;
    heights
        .iter()
        .map(|&h| {
            y += h;
            (0, y - h, W, h)
        })
        .collect()
}

/// Writes each region of `full` as `dir/part-I.exr`.
fn write_parts(dir: &Path, full: &RenderOutput, rects: &Rects, aovs: bool) -> Vec<PathBuf> {
    rects
        .iter()
        .enumerate()
        .map(|(i, &(x0, y0, w, h))| {
            let path = dir.join(format!("part-{i}.exr"));
            write_exr(&path, &region(full, x0, y0, w, h), aovs, SETTINGS).unwrap();
            path
        })
        .collect()
}

/// `restir merge PARTS -o dir/out.exr`.
fn merge(dir: &Path, parts: &[PathBuf]) -> std::process::Output {
    restir()
        .arg("merge")
        .args(parts)
        .arg("-o")
        .arg(dir.join("out.exr"))
        .output()
        .unwrap()
}

/// Runs a merge that must fail: stderr holds every needle, and the folder is as it was.
fn failing_merge(dir: &Path, parts: &[PathBuf], needles: &[&str]) {
    let before = files_in(dir);
    let out = merge(dir, parts);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(!out.status.success(), "a bad merge must fail: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{needle:?} not in: {err}");
    }
    assert_eq!(files_in(dir), before, "no output or temporary file");
}

#[test]
fn strips_and_tiles_merge_bit_for_bit() {
    let full = synthetic(W, H, 16);
    let dir = scratch("tilings");
    let whole = dir.join("whole.exr");
    write_exr(&whole, &full, true, SETTINGS).unwrap();
    let want = read_contents(&whole);
    let mut grid = Rects::new();
    for (y0, h) in [(0, 12), (12, 17)] {
        for (x0, w) in [(0, 10), (10, 1), (11, 26)] {
            grid.push((x0, y0, w, h));
        }
    }
    for (name, rects) in [
        ("strips-4", strips(&[1, 13, 7, 8])),
        ("strips-7", strips(&[2, 5, 1, 9, 3, 4, 5])),
        ("grid-3x2", grid),
    ] {
        let dir = scratch(name);
        let mut parts = write_parts(&dir, &full, &rects, true);
        parts.reverse();
        let out = merge(&dir, &parts);
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(out.status.success(), "{name}: {err}");
        let line = format!(
            "merged {} parts into {} (37 x 29, 11 channels)",
            rects.len(),
            dir.join("out.exr").display()
        );
        assert!(err.contains(&line), "{name}: {err}");
        assert!(!err.contains("warning"), "{name}: {err}");
        assert_eq!(read_contents(&dir.join("out.exr")), want, "{name}");
        let mut files: Vec<String> = (0..rects.len()).map(|i| format!("part-{i}.exr")).collect();
        files.push("out.exr".into());
        files.sort();
        assert_eq!(files_in(&dir), files, "{name}: no temporary file left");
    }
}

#[test]
fn parts_with_different_iterations_merge_with_a_warning() {
    let full = synthetic(W, H, 16);
    let dir = scratch("iterations");
    let a = dir.join("a.exr");
    let b = dir.join("b.exr");
    write_exr(&a, &region(&full, 0, 0, W, 20), false, SETTINGS).unwrap();
    let b_part = RenderOutput {
        iterations: 12,
        ..region(&full, 0, 20, W, 9)
    };
    write_exr(&b, &b_part, false, SETTINGS).unwrap();
    let out = merge(&dir, &[a, b]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: the parts rendered different numbers of iterations (12, 16)"),
        "{err}"
    );
    let got = read_contents(&dir.join("out.exr"));
    assert_eq!(got.text.keys().collect::<Vec<_>>(), ["restir.settings"]);
    let whole = dir.join("whole.exr");
    write_exr(&whole, &full, false, SETTINGS).unwrap();
    assert_eq!(got.channels, read_contents(&whole).channels);
}

/// An EXR written with the exr crate directly: one layer of `channels` at `position`, `size`
/// pixels, in the display window `display`, with `settings` unless `None`.
fn write_custom(
    path: &Path,
    display: (usize, usize),
    position: (i32, i32),
    size: (usize, usize),
    channels: Vec<AnyChannel<FlatSamples>>,
    settings: Option<&str>,
) {
    let mut attributes = LayerAttributes {
        layer_position: Vec2(position.0, position.1),
        ..LayerAttributes::default()
    };
    if let Some(s) = settings {
        attributes.other.insert(
            Text::from("restir.settings"),
            AttributeValue::Text(Text::from_slice_unchecked(s.as_bytes())),
        );
    }
    let layer = Layer::new(
        size,
        attributes,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    Image {
        attributes: ImageAttributes::new(IntegerBounds::new((0, 0), display)),
        layer_data: layer,
    }
    .write()
    .to_file(path)
    .unwrap();
}

/// f16, f32 and u32 channels of `n` pixels starting at pixel number `first`.
fn mixed_channels(first: usize, n: usize) -> Vec<AnyChannel<FlatSamples>> {
    let f16s = (first..first + n)
        .map(|i| f16::from_bits(i as u16 * 3 + 1))
        .collect();
    let u32s = (first..first + n).map(|i| i as u32 * 7 + 5).collect();
    let f32s = (first..first + n).map(|i| value(i, 0)).collect();
    vec![
        AnyChannel::new("h", FlatSamples::F16(f16s)),
        AnyChannel::new("id", FlatSamples::U32(u32s)),
        AnyChannel::new("R", FlatSamples::F32(f32s)),
    ]
}

#[test]
fn f16_and_u32_channels_merge_bit_for_bit() {
    let dir = scratch("types");
    let (w, h) = (W as usize, H as usize);
    let a = dir.join("a.exr");
    let b = dir.join("b.exr");
    write_custom(
        &a,
        (w, h),
        (0, 0),
        (w, 10),
        mixed_channels(0, w * 10),
        Some("{}"),
    );
    let rest = w * (h - 10);
    write_custom(
        &b,
        (w, h),
        (0, 10),
        (w, h - 10),
        mixed_channels(w * 10, rest),
        Some("{}"),
    );
    let whole = dir.join("whole.exr");
    write_custom(
        &whole,
        (w, h),
        (0, 0),
        (w, h),
        mixed_channels(0, w * h),
        Some("{}"),
    );
    let out = merge(&dir, &[b, a]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    let got = read_contents(&dir.join("out.exr"));
    assert_eq!(got, read_contents(&whole));
    let kinds: Vec<&str> = got.channels.iter().map(|c| c.1).collect();
    assert_eq!(kinds, ["f32", "f16", "u32"]);
}

/// The strips `rows` (y0, y1) of `full`, as `dir/a.exr`, `dir/b.exr`, ...
fn strip_parts(dir: &Path, full: &RenderOutput, rows: &[(u32, u32)]) -> Vec<PathBuf> {
    rows.iter()
        .zip('a'..)
        .map(|(&(y0, y1), name)| {
            let path = dir.join(format!("{name}.exr"));
            let part = region(full, 0, y0, full.width, y1 - y0);
            write_exr(&path, &part, false, SETTINGS).unwrap();
            path
        })
        .collect()
}

#[test]
fn unreadable_parts_are_errors() {
    let full = synthetic(W, H, 16);
    let dir = scratch("unreadable");
    let mut parts = strip_parts(&dir, &full, &[(0, 20)]);
    std::fs::write(dir.join("garbage.exr"), b"not an image at all").unwrap();
    parts.push(dir.join("garbage.exr"));
    failing_merge(&dir, &parts, &["garbage.exr", "cannot read", "OpenEXR"]);
    parts[1] = dir.join("nowhere.exr");
    failing_merge(&dir, &parts, &["nowhere.exr", "cannot read"]);
}

#[test]
fn parts_of_different_images_are_errors() {
    let full = synthetic(W, H, 16);
    let taller = synthetic(W, H + 1, 16);
    let dir = scratch("display");
    let a = strip_parts(&dir, &full, &[(0, 15)]).remove(0);
    let b = dir.join("b.exr");
    write_exr(&b, &region(&taller, 0, 15, W, 15), false, SETTINGS).unwrap();
    failing_merge(
        &dir,
        &[a, b],
        &[
            "a.exr and ",
            "b.exr are parts of different images",
            "(37 x 30)",
        ],
    );
}

#[test]
fn different_or_missing_settings_are_errors() {
    let full = synthetic(W, H, 16);
    let dir = scratch("settings");
    let mut parts = strip_parts(&dir, &full, &[(0, 15)]);
    let b = dir.join("b.exr");
    let other = SETTINGS.replace("\"spp\":16", "\"spp\":32");
    write_exr(&b, &region(&full, 0, 15, W, 14), false, &other).unwrap();
    parts.push(b);
    failing_merge(
        &dir,
        &parts,
        &[
            "a.exr and ",
            "b.exr were rendered with different settings",
            "spp: 16 vs 32",
        ],
    );
    assert!(
        !failing_message(&dir, &parts).contains("seed"),
        "only the differing keys"
    );

    // No settings at all: not a part restir rendered.
    let c = dir.join("c.exr");
    let rows = (W * 14) as usize;
    let rgba = ["A", "B", "G", "R"]
        .map(|n| AnyChannel::new(n, FlatSamples::F32(vec![0.5; rows])))
        .to_vec();
    write_custom(&c, (37, 29), (0, 15), (37, 14), rgba, None);
    parts[1] = c;
    failing_merge(&dir, &parts, &["c.exr has no restir.settings"]);
}

/// The stderr of a merge that fails.
fn failing_message(dir: &Path, parts: &[PathBuf]) -> String {
    let out = merge(dir, parts);
    assert!(!out.status.success());
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn different_channels_are_errors() {
    let full = synthetic(W, H, 16);
    let dir = scratch("channels");
    let mut parts = strip_parts(&dir, &full, &[(0, 15)]);
    let b = dir.join("b.exr");
    write_exr(&b, &region(&full, 0, 15, W, 14), true, SETTINGS).unwrap();
    parts.push(b);
    failing_merge(
        &dir,
        &parts,
        &[
            "a.exr and ",
            "b.exr have different channels: only in the first none, only in the second \
             albedo.B (f32, quantised linearly), albedo.G",
            "--aovs",
        ],
    );

    // The same names, one of another sample type.
    let c = dir.join("c.exr");
    let rows = (W * 14) as usize;
    let mut rgba = ["A", "B", "G"]
        .map(|n| AnyChannel::new(n, FlatSamples::F32(vec![0.5; rows])))
        .to_vec();
    rgba.push(AnyChannel::new("R", FlatSamples::F16(vec![f16::ONE; rows])));
    write_custom(&c, (37, 29), (0, 15), (37, 14), rgba, Some(SETTINGS));
    parts[1] = c;
    failing_merge(
        &dir,
        &parts,
        &[
            "c.exr have different channels: only in the first R (f32), only in the second \
             R (f16);",
        ],
    );
}

#[test]
fn overlapping_parts_are_errors() {
    let full = synthetic(W, H, 16);
    let dir = scratch("overlap");
    // Together as many pixels as the image, one row twice and the last row in none: counting
    // pixels alone would not notice.
    let parts = strip_parts(&dir, &full, &[(0, 15), (14, 28)]);
    failing_merge(
        &dir,
        &parts,
        &["a.exr and ", "b.exr overlap in (0, 14)-(36, 14) (37 x 1)"],
    );
    // And where the parts cover it all as well.
    let dir = scratch("overlap-covered");
    let parts = strip_parts(&dir, &full, &[(0, 15), (10, 29), (3, 4)]);
    failing_merge(
        &dir,
        &parts,
        &["a.exr and ", "b.exr overlap in (0, 10)-(36, 14)"],
    );
}

#[test]
fn missing_pixels_are_errors() {
    let full = synthetic(W, H, 16);
    let dir = scratch("rows");
    let parts = strip_parts(&dir, &full, &[(0, 10), (12, 29)]);
    failing_merge(
        &dir,
        &parts,
        &[
            "cover 999 of the 1073 pixels",
            "74 are missing, the first in (0, 10)-(36, 11) (37 x 2)",
        ],
    );

    let dir = scratch("column");
    let a = dir.join("a.exr");
    let b = dir.join("b.exr");
    write_exr(&a, &region(&full, 0, 0, 10, H), false, SETTINGS).unwrap();
    write_exr(&b, &region(&full, 11, 0, 26, H), false, SETTINGS).unwrap();
    failing_merge(
        &dir,
        &[a, b],
        &["29 are missing, the first in (10, 0)-(10, 28) (1 x 29)"],
    );
}

#[test]
fn a_data_window_outside_the_display_window_is_an_error() {
    let dir = scratch("outside");
    let a = dir.join("a.exr");
    let b = dir.join("b.exr");
    let (w, h) = (W as usize, H as usize);
    write_custom(
        &a,
        (w, h),
        (0, 0),
        (30, h),
        mixed_channels(0, 30 * h),
        Some("{}"),
    );
    write_custom(
        &b,
        (w, h),
        (30, 0),
        (10, h),
        mixed_channels(0, 10 * h),
        Some("{}"),
    );
    failing_merge(
        &dir,
        &[a, b],
        &["b.exr: its data window (30, 0)-(39, 28) (10 x 29) is not inside its display window"],
    );
}
