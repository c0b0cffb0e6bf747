//! `restir merge`: region EXRs (`restir render --region` / `--tile`) put together, losslessly,
//! into the full image they are parts of.
//!
//! Every part is one EXR layer whose display window is the full image and whose data window is
//! its region. The parts must share the display window, the [`SETTINGS_ATTRIBUTE`] and the
//! channels (names, sample types, sampling, quantisation); their data windows must lie inside
//! the display window, overlap nowhere and together cover it. Any violation is an error that
//! names the files and writes nothing. The output's display and data windows are the full
//! image; every sample is copied bit for bit (f16, f32 and u32 alike); the header keeps the
//! first part's attributes, [`ITERATIONS_ATTRIBUTE`] only where all parts agree on it.

use std::{
    collections::BTreeSet,
    fmt,
    path::{Path, PathBuf},
};

use anyhow::{bail, Context, Result};
use clap::Args;
use exr::prelude::*;

use crate::output::{write_atomically, ITERATIONS_ATTRIBUTE, SETTINGS_ATTRIBUTE};

/// The arguments of `merge`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The region EXRs, in any order.
    #[arg(required = true, num_args = 1..)]
    pub parts: Vec<PathBuf>,
    /// The full image to write, its name ending in .exr.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// The `merge` subcommand.
pub fn run(args: MergeArgs) -> Result<()> {
    let merged = merge(&args.parts, &args.output)?;
    for warning in &merged.warnings {
        eprintln!("warning: {warning}");
    }
    eprintln!(
        "merged {} part{} into {} ({} x {}, {} channels)",
        args.parts.len(),
        if args.parts.len() == 1 { "" } else { "s" },
        args.output.display(),
        merged.width,
        merged.height,
        merged.channels
    );
    Ok(())
}

/// What [`merge`] wrote.
#[derive(Debug)]
pub struct Merged {
    /// The full image's width in pixels.
    pub width: usize,
    /// The full image's height in pixels.
    pub height: usize,
    /// Channels per pixel.
    pub channels: usize,
    /// What the user should know though the merge succeeded (iteration counts that differ).
    pub warnings: Vec<String>,
}

type FlatLayer = Layer<AnyChannels<FlatSamples>>;

/// One part as read.
struct Part {
    path: PathBuf,
    display: Rect,
    data: Rect,
    layer: FlatLayer,
    shared: ImageAttributes,
}

/// A pixel rectangle, `x0..x1` by `y0..y1` (ends excluded), in i64 so that no EXR header's
/// bounds overflow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Rect {
    x0: i64,
    y0: i64,
    x1: i64,
    y1: i64,
}

impl Rect {
    fn of(bounds: IntegerBounds) -> Self {
        let (x0, y0) = (i64::from(bounds.position.0), i64::from(bounds.position.1));
        Self {
            x0,
            y0,
            x1: x0 + bounds.size.0 as i64,
            y1: y0 + bounds.size.1 as i64,
        }
    }

    fn area(&self) -> u64 {
        ((self.x1 - self.x0).max(0) as u64) * ((self.y1 - self.y0).max(0) as u64)
    }

    fn contains(&self, other: &Rect) -> bool {
        other.x0 >= self.x0 && other.y0 >= self.y0 && other.x1 <= self.x1 && other.y1 <= self.y1
    }

    fn intersection(&self, other: &Rect) -> Option<Rect> {
        let r = Rect {
            x0: self.x0.max(other.x0),
            y0: self.y0.max(other.y0),
            x1: self.x1.min(other.x1),
            y1: self.y1.min(other.y1),
        };
        (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
    }
}

/// OpenEXR's notation: the first and the last pixel, both included.
impl fmt::Display for Rect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "({}, {})-({}, {}) ({} x {})",
            self.x0,
            self.y0,
            self.x1 - 1,
            self.y1 - 1,
            self.x1 - self.x0,
            self.y1 - self.y0
        )
    }
}

/// Reads `path`: one flat layer, every channel and attribute.
fn read_part(path: &Path) -> Result<Part> {
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .with_context(|| {
            format!(
                "cannot read {} as an OpenEXR image; merge the EXRs that `restir render \
                 --region` or `--tile` wrote",
                path.display()
            )
        })?;
    let layers = image.layer_data.len();
    let Some(layer) = image.layer_data.into_iter().next() else {
        bail!("{} holds no image layer", path.display());
    };
    if layers > 1 {
        bail!(
            "{} holds {layers} layers (parts); restir merge expects single-layer EXRs as \
             `restir render` writes them",
            path.display()
        );
    }
    if let Some(c) = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.sampling != Vec2(1, 1))
    {
        bail!(
            "{}: the channel {} is subsampled ({} x {}), which restir merge does not support",
            path.display(),
            c.name,
            c.sampling.0,
            c.sampling.1
        );
    }
    let data = Rect::of(IntegerBounds::new(
        layer.attributes.layer_position,
        layer.size,
    ));
    Ok(Part {
        path: path.to_path_buf(),
        display: Rect::of(image.attributes.display_window),
        data,
        layer,
        shared: image.attributes,
    })
}

/// A text attribute of `part`'s header, as a string (UTF-8, or Latin-1 where it is not).
fn text(part: &Part, name: &str) -> Option<String> {
    match part.layer.attributes.other.get(&Text::from(name))? {
        AttributeValue::Text(t) => Some(match std::str::from_utf8(t.bytes()) {
            Ok(s) => s.to_owned(),
            Err(_) => t.to_string(),
        }),
        _ => None,
    }
}

/// The dotted paths at which two JSON values differ, with both values.
fn json_differences(
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => json_differences(&p, u, v, out),
                    (u, v) => out.push(format!(
                        "{p}: {} vs {}",
                        u.map_or("(missing)".into(), Value::to_string),
                        v.map_or("(missing)".into(), Value::to_string)
                    )),
                }
            }
        }
        _ if a != b => out.push(format!(
            "{}: {a} vs {b}",
            if path.is_empty() {
                "(the whole value)"
            } else {
                path
            }
        )),
        _ => {}
    }
}

/// Checks that `part`'s settings are `first`'s: equal as JSON where both parse, else as text.
fn check_settings(first: &Part, first_settings: &str, part: &Part, settings: &str) -> Result<()> {
    let parsed = (
        serde_json::from_str::<serde_json::Value>(first_settings),
        serde_json::from_str::<serde_json::Value>(settings),
    );
    let differences = match parsed {
        (Ok(a), Ok(b)) => {
            let mut out = Vec::new();
            json_differences("", &a, &b, &mut out);
            out
        }
        _ if first_settings != settings => vec![format!(
            "{first_settings:?} vs {settings:?} (not both JSON)"
        )],
        _ => Vec::new(),
    };
    if !differences.is_empty() {
        bail!(
            "{} and {} were rendered with different settings ({SETTINGS_ATTRIBUTE}), so they are \
             not parts of one image: {}; render every part with the same settings",
            first.path.display(),
            part.path.display(),
            differences.join(", ")
        );
    }
    Ok(())
}

/// A channel's description as the parts must share it.
fn channel_signature(layer: &FlatLayer) -> Vec<String> {
    layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let kind = match c.sample_data {
                FlatSamples::F16(_) => "f16",
                FlatSamples::F32(_) => "f32",
                FlatSamples::U32(_) => "u32",
            };
            let linear = if c.quantize_linearly {
                ", quantised linearly"
            } else {
                ""
            };
            format!("{} ({kind}{linear})", c.name)
        })
        .collect()
}

/// The first run of pixels of `display` that no rectangle of `covered` holds (they must not
/// overlap): rows `y0..y1` of columns `x0..x1`, the rows being a band over which the coverage
/// does not change. Looks only at the rows where a rectangle starts or ends, so a header with
/// an enormous display window costs no more than a small one.
fn first_gap(display: &Rect, covered: &[Rect]) -> Option<Rect> {
    let mut rows: Vec<i64> = covered
        .iter()
        .flat_map(|r| [r.y0, r.y1])
        .chain([display.y0, display.y1])
        .filter(|y| (display.y0..=display.y1).contains(y))
        .collect();
    rows.sort_unstable();
    rows.dedup();
    for band in rows.windows(2) {
        let (y0, y1) = (band[0], band[1]);
        let mut spans: Vec<(i64, i64)> = covered
            .iter()
            .filter(|r| r.y0 <= y0 && r.y1 >= y1)
            .map(|r| (r.x0, r.x1))
            .collect();
        spans.sort_unstable();
        let mut x = display.x0;
        for (x0, x1) in spans.into_iter().chain([(display.x1, display.x1)]) {
            if x0 > x {
                return Some(Rect {
                    x0: x,
                    y0,
                    x1: x0,
                    y1,
                });
            }
            x = x.max(x1);
        }
    }
    None
}

/// `src`, a `data` rectangle of samples, copied into `dst`, the `display` rectangle's.
fn place<T: Copy>(dst: &mut [T], display: &Rect, src: &[T], data: &Rect) {
    let (dw, w) = (
        (display.x1 - display.x0) as usize,
        (data.x1 - data.x0) as usize,
    );
    if w == 0 {
        return;
    }
    for (row, line) in src.chunks_exact(w).enumerate() {
        let y = (data.y0 - display.y0) as usize + row;
        let at = y * dw + (data.x0 - display.x0) as usize;
        dst[at..at + w].copy_from_slice(line);
    }
}

/// Merges the region EXRs `parts` into the full image at `output`, written atomically; on
/// any error nothing is written. See the module documentation for the checks.
pub fn merge(parts: &[PathBuf], output: &Path) -> Result<Merged> {
    crate::output_path::check_merge_output(output)?;
    let parts: Vec<Part> = parts.iter().map(|p| read_part(p)).collect::<Result<_>>()?;
    let Some(first) = parts.first() else {
        bail!("no parts to merge: name the region EXRs to put together");
    };
    let first_settings = text(first, SETTINGS_ATTRIBUTE);
    let first_channels = channel_signature(&first.layer);
    for part in &parts {
        if !part.display.contains(&part.data) {
            bail!(
                "{}: its data window {} is not inside its display window {}; it is not a \
                 region of the image it claims to be part of",
                part.path.display(),
                part.data,
                part.display
            );
        }
        if part.display != first.display {
            bail!(
                "{} and {} are parts of different images: display windows (full images) {} \
                 and {}; merge only the parts of one render",
                first.path.display(),
                part.path.display(),
                first.display,
                part.display
            );
        }
        let (Some(a), Some(b)) = (&first_settings, text(part, SETTINGS_ATTRIBUTE)) else {
            let missing = if first_settings.is_none() {
                first
            } else {
                part
            };
            bail!(
                "{} has no {SETTINGS_ATTRIBUTE} attribute, so it cannot be checked against the \
                 other parts; merge the EXRs that `restir render --region` or `--tile` wrote",
                missing.path.display()
            );
        };
        check_settings(first, a, part, &b)?;
        let channels = channel_signature(&part.layer);
        if channels != first_channels {
            let only = |x: &[String], y: &[String]| {
                let only: Vec<&str> = x
                    .iter()
                    .filter(|c| !y.contains(c))
                    .map(String::as_str)
                    .collect();
                if only.is_empty() {
                    "none".to_owned()
                } else {
                    only.join(", ")
                }
            };
            bail!(
                "{} and {} have different channels: only in the first {}, only in the second \
                 {}; render every part with the same options (--aovs)",
                first.path.display(),
                part.path.display(),
                only(&first_channels, &channels),
                only(&channels, &first_channels)
            );
        }
    }
    for (i, a) in parts.iter().enumerate() {
        for b in &parts[i + 1..] {
            if let Some(overlap) = a.data.intersection(&b.data) {
                bail!(
                    "{} and {} overlap in {overlap}; each pixel must come from one part \
                     (is one of them a duplicate, or from another tiling?)",
                    a.path.display(),
                    b.path.display()
                );
            }
        }
    }
    let display = first.display;
    let covered: u64 = parts.iter().map(|p| p.data.area()).sum();
    if covered < display.area() {
        let gap = first_gap(&display, &parts.iter().map(|p| p.data).collect::<Vec<_>>());
        bail!(
            "the {} parts cover {covered} of the {} pixels of the full image {display}: {} are \
             missing, the first in {}; add the missing parts",
            parts.len(),
            display.area(),
            display.area() - covered,
            gap.map_or("(unknown)".into(), |g| g.to_string())
        );
    }

    let iterations: BTreeSet<String> = parts
        .iter()
        .map(|p| text(p, ITERATIONS_ATTRIBUTE).unwrap_or_else(|| "none".into()))
        .collect();
    let mut warnings = Vec::new();
    let mut attributes = first.layer.attributes.clone();
    // The display window's corner, which came from an i32.
    attributes.layer_position = Vec2(display.x0 as i32, display.y0 as i32);
    if iterations.len() > 1 {
        attributes.other.remove(&Text::from(ITERATIONS_ATTRIBUTE));
        warnings.push(format!(
            "the parts rendered different numbers of iterations ({}), so {} has no \
             {ITERATIONS_ATTRIBUTE}",
            iterations.into_iter().collect::<Vec<_>>().join(", "),
            output.display()
        ));
    }

    let (width, height) = (
        (display.x1 - display.x0) as usize,
        (display.y1 - display.y0) as usize,
    );
    let pixels = width * height;
    let channels = first
        .layer
        .channel_data
        .list
        .iter()
        .enumerate()
        .map(|(c, desc)| {
            let mut samples = match desc.sample_data {
                FlatSamples::F16(_) => FlatSamples::F16(vec![f16::ZERO; pixels]),
                FlatSamples::F32(_) => FlatSamples::F32(vec![0.0; pixels]),
                FlatSamples::U32(_) => FlatSamples::U32(vec![0; pixels]),
            };
            for part in &parts {
                let src = &part.layer.channel_data.list[c].sample_data;
                match (&mut samples, src) {
                    (FlatSamples::F16(d), FlatSamples::F16(s)) => place(d, &display, s, &part.data),
                    (FlatSamples::F32(d), FlatSamples::F32(s)) => place(d, &display, s, &part.data),
                    (FlatSamples::U32(d), FlatSamples::U32(s)) => place(d, &display, s, &part.data),
                    _ => bail!(
                        "the channel {} of {} has another sample type than in {}",
                        desc.name,
                        part.path.display(),
                        first.path.display()
                    ),
                }
            }
            Ok(AnyChannel {
                name: desc.name.clone(),
                sample_data: samples,
                quantize_linearly: desc.quantize_linearly,
                sampling: Vec2(1, 1),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let channel_count = channels.len();
    let layer = Layer::new(
        (width, height),
        attributes,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    let image = Image {
        attributes: first.shared.clone(),
        layer_data: layer,
    };
    write_atomically(output, |w| {
        image.write().to_buffered(w)?;
        Ok(())
    })
    .with_context(|| format!("writing {}", output.display()))?;
    Ok(Merged {
        width,
        height,
        channels: channel_count,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: i64, y0: i64, x1: i64, y1: i64) -> Rect {
        Rect { x0, y0, x1, y1 }
    }

    #[test]
    fn the_first_gap_is_the_first_uncovered_band() {
        let display = rect(0, 0, 10, 6);
        // A 2 x 2 grid without its bottom-right tile, the top row split in two.
        let tiles = [
            rect(0, 0, 4, 1),
            rect(0, 1, 4, 3),
            rect(4, 0, 10, 3),
            rect(0, 3, 4, 6),
        ];
        assert_eq!(first_gap(&display, &tiles), Some(rect(4, 3, 10, 6)));
        assert_eq!(
            first_gap(&display, &[&tiles[..], &[rect(4, 3, 10, 6)]].concat()),
            None
        );
        // A gap at the left edge, and none from parts outside the window.
        assert_eq!(
            first_gap(&display, &[rect(1, 0, 10, 6)]),
            Some(rect(0, 0, 1, 6))
        );
        assert_eq!(first_gap(&display, &[]), Some(display));
    }

    #[test]
    fn an_enormous_display_window_is_no_harder() {
        let display = rect(0, 0, i32::MAX as i64, i32::MAX as i64);
        let gap = first_gap(&display, &[rect(0, 0, i32::MAX as i64, 5)]);
        assert_eq!(gap, Some(rect(0, 5, i32::MAX as i64, i32::MAX as i64)));
    }

    #[test]
    fn json_differences_name_the_keys() {
        let a = serde_json::json!({"spp": 16, "restir": {"m_cap": 20, "radius": 30}, "x": 1});
        let b = serde_json::json!({"spp": 16, "restir": {"m_cap": 10, "radius": 30}, "y": 1});
        let mut out = Vec::new();
        json_differences("", &a, &b, &mut out);
        assert_eq!(
            out,
            [
                "restir.m_cap: 20 vs 10",
                "x: 1 vs (missing)",
                "y: (missing) vs 1"
            ]
        );
    }
}
