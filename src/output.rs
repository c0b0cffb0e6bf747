//! Output files: linear OpenEXR (RGBA radiance, plus albedo/normal/depth layers on request),
//! a tonemapped sRGB PNG preview and JSON reports. All are written atomically: into a
//! temporary file in the destination folder, then renamed, so a failed or interrupted write
//! leaves no partial file.

use std::{
    fs,
    io::{BufWriter, Write},
    path::{Path, PathBuf},
};

use anyhow::{Context, Result};
use exr::prelude::*;
use restir_gpu::RenderOutput;

/// Writes `path` via a temporary sibling that is renamed into place on success and removed on
/// failure.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        anyhow::bail!(
            "cannot write {}: the folder {} does not exist",
            path.display(),
            dir.display()
        );
    }
    let name = path
        .file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> Result<()> {
        let file =
            fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        w.flush()?;
        w.get_ref().sync_all()?;
        fs::rename(&tmp, path)
            .with_context(|| format!("cannot move the output into place at {}", path.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn channel(name: &str, values: Vec<f32>) -> AnyChannel<FlatSamples> {
    AnyChannel::new(name, FlatSamples::F32(values))
}

/// The header attribute (text) holding the JSON of every setting that must agree between the
/// parts of one image that `restir merge` puts together.
pub const SETTINGS_ATTRIBUTE: &str = "restir.settings";
/// The header attribute (text) holding the number of iterations rendered, in decimal.
pub const ITERATIONS_ATTRIBUTE: &str = "restir.iterations";

/// A text header attribute: the string's UTF-8 bytes (OpenEXR's text attributes are byte
/// strings; UTF-8 by convention).
fn text_attribute(value: &str) -> AttributeValue {
    AttributeValue::Text(Text::from_slice_unchecked(value.as_bytes()))
}

/// The linear radiance as RGBA f32 EXR; with `aovs`, the same part also holds the channels
/// `albedo.{R,G,B}`, `normal.{X,Y,Z}` and `depth.Z` (distance from the camera, 0 where the ray
/// escaped), and `motion.{X,Y}` where the render reused the previous frame's (temporal): the
/// single-part layer naming every EXR viewer understands.
///
/// The display window is the full image, (0, 0) to (`full_width` - 1, `full_height` - 1); the
/// data window is the rendered region (at `origin`, `width` x `height`), so a full-image render
/// has both the same. The header also holds [`SETTINGS_ATTRIBUTE`] (`settings_json`, the
/// caller's JSON of every setting the parts of one image must share) and
/// [`ITERATIONS_ATTRIBUTE`].
pub fn write_exr(path: &Path, image: &RenderOutput, aovs: bool, settings_json: &str) -> Result<()> {
    let size = (image.width as usize, image.height as usize);
    let mut channels = Vec::new();
    for (c, name) in ["R", "G", "B", "A"].iter().enumerate() {
        channels.push(channel(name, image.mean.iter().map(|p| p[c]).collect()));
    }
    if aovs {
        for (c, name) in ["albedo.R", "albedo.G", "albedo.B"].iter().enumerate() {
            channels.push(channel(name, image.albedo.iter().map(|p| p[c]).collect()));
        }
        for (c, name) in ["normal.X", "normal.Y", "normal.Z"].iter().enumerate() {
            channels.push(channel(name, image.normal.iter().map(|p| p[c]).collect()));
        }
        channels.push(channel("depth.Z", image.depth.clone()));
        // With reuse across frames: the motion vectors (previous film position minus this
        // one, pixels, x right, y down).
        if !image.motion.is_empty() {
            for (c, name) in ["motion.X", "motion.Y"].iter().enumerate() {
                channels.push(channel(name, image.motion.iter().map(|m| m[c]).collect()));
            }
        }
    }
    if u64::from(image.origin[0]) + u64::from(image.width) > u64::from(image.full_width)
        || u64::from(image.origin[1]) + u64::from(image.height) > u64::from(image.full_height)
    {
        anyhow::bail!(
            "cannot write {}: the region {} x {} at ({}, {}) is not inside the {} x {} image",
            path.display(),
            image.width,
            image.height,
            image.origin[0],
            image.origin[1],
            image.full_width,
            image.full_height
        );
    }
    let position = |v: u32| {
        i32::try_from(v).with_context(|| format!("the region origin {v} is over 2^31 - 1"))
    };
    let mut attributes = LayerAttributes {
        layer_position: Vec2(position(image.origin[0])?, position(image.origin[1])?),
        ..LayerAttributes::default()
    };
    attributes.other.insert(
        Text::from(SETTINGS_ATTRIBUTE),
        text_attribute(settings_json),
    );
    attributes.other.insert(
        Text::from(ITERATIONS_ATTRIBUTE),
        text_attribute(&image.iterations.to_string()),
    );
    let layer = Layer::new(
        size,
        attributes,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    let display_window = IntegerBounds::new(
        (0, 0),
        (image.full_width as usize, image.full_height as usize),
    );
    let exr_image = Image {
        attributes: ImageAttributes::new(display_window),
        layer_data: layer,
    };
    write_atomically(path, |w| {
        exr_image.write().to_buffered(w)?;
        Ok(())
    })
    .with_context(|| format!("writing {}", path.display()))
}

/// A bench's report: its markdown table on stdout, and `report` as JSON at `json` if given.
pub fn print_report(
    markdown: &str,
    json: Option<&Path>,
    report: &impl serde::Serialize,
) -> Result<()> {
    print!("{markdown}");
    if let Some(path) = json {
        write_json(path, report)?;
    }
    Ok(())
}

/// `value` as pretty-printed JSON, written atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    write_atomically(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value)?;
        Ok(())
    })
    .with_context(|| format!("writing {}", path.display()))
}

/// sRGB transfer of a linear value in [0, 1].
fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The ACES filmic curve fitted by Narkowicz (2015): maps [0, inf) to [0, 1), nearly linear
/// in the shadows, rolling highlights off instead of clipping them.
fn aces_filmic(x: f32) -> f32 {
    let x = x.max(0.0);
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// A preview PNG: exposure 1, the ACES filmic tone curve per channel, sRGB-encoded. The EXR
/// holds the radiance; the PNG is only for looking at.
pub fn write_png(path: &Path, image: &RenderOutput) -> Result<()> {
    let mut rgb = Vec::with_capacity(image.mean.len() * 3);
    for p in &image.mean {
        for c in &p[..3] {
            let v = linear_to_srgb(aces_filmic(*c));
            rgb.push((v * 255.0 + 0.5) as u8);
        }
    }
    let buffer = image::RgbImage::from_raw(image.width, image.height, rgb).context("image size")?;
    write_atomically(path, |w| {
        buffer.write_to(w, image::ImageFormat::Png)?;
        Ok(())
    })
    .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints() {
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        assert!((linear_to_srgb(0.18) - 0.4613).abs() < 1e-3);
    }

    #[test]
    fn tone_curve_is_monotone_and_bounded() {
        assert_eq!(aces_filmic(0.0), 0.0);
        assert_eq!(aces_filmic(-1.0), 0.0);
        // Strictly increasing where it has not reached 1 yet, then held at 1 by the clamp.
        let mut last = 0.0;
        for i in 1..1000 {
            let v = aces_filmic(i as f32 * 0.05);
            assert!(
                v <= 1.0 && (v > last || v == 1.0),
                "at {}: {v} after {last}",
                i as f32 * 0.05
            );
            last = v;
        }
        assert!(
            aces_filmic(0.18) > 0.1 && aces_filmic(0.18) < 0.3,
            "mid grey stays mid"
        );
        assert_eq!(aces_filmic(1e6), 1.0);
    }

    #[test]
    fn failed_write_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("restir-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.exr");
        let err = write_atomically(&path, |w| {
            w.write_all(b"partial")?;
            anyhow::bail!("planned failure")
        });
        assert!(err.is_err());
        assert!(!path.exists());
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            0,
            "temporary file left behind"
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
