//! The scores of a render against the reference: relMSE, the mean-luminance ratio and the
//! reference's own noise floor; and the reference image itself, rendered or read from an EXR.

use std::path::Path;

use anyhow::{Context, Result};
use restir_gpu::{RenderOutput, RenderSettings};
use restir_scene::lights::luminance;
use serde::Serialize;

use super::blocks::BlockImage;

/// The constant in relMSE's denominator, (a - b)^2 / (b^2 + EPSILON).
pub const REL_MSE_EPSILON: f64 = 0.01;

/// relMSE of `test` against `reference`: the mean over pixels and the RGB channels (alpha is
/// ignored) of (a - b)^2 / (b^2 + 0.01).
pub fn rel_mse(test: &[[f32; 4]], reference: &[[f32; 4]]) -> f64 {
    assert_eq!(test.len(), reference.len(), "images of different sizes");
    assert!(!test.is_empty(), "relMSE of an empty image");
    let sum: f64 = test
        .iter()
        .zip(reference)
        .flat_map(|(a, b)| (0..3).map(move |c| (a[c] as f64, b[c] as f64)))
        .map(|(a, b)| (a - b) * (a - b) / (b * b + REL_MSE_EPSILON))
        .sum();
    sum / (3 * test.len()) as f64
}

/// The mean Rec. 709 luminance of an image.
pub fn mean_luminance(image: &[[f32; 4]]) -> f64 {
    assert!(!image.is_empty(), "mean luminance of an empty image");
    let sum: f64 = image
        .iter()
        .map(|p| luminance(glam::Vec3::new(p[0], p[1], p[2])) as f64)
        .sum();
    sum / image.len() as f64
}

/// Mean luminance of `test` over that of `reference`.
pub fn luminance_ratio(test: &[[f32; 4]], reference: &[[f32; 4]]) -> f64 {
    assert_eq!(test.len(), reference.len(), "images of different sizes");
    mean_luminance(test) / mean_luminance(reference)
}

/// The expected contribution of a reference's own noise to every relMSE measured against it:
/// mean over pixels and channels of (s^2 / n) / (b^2 + 0.01), with s^2 the per-pixel sample
/// variance of its `n` iterations and b its mean. (For an independent test image a,
/// E[(a - b)^2] = E[(a - L)^2] + Var\[b\].)
pub fn reference_noise_floor(mean: &[[f32; 4]], variance: &[[f32; 3]], iterations: u32) -> f64 {
    assert_eq!(
        mean.len(),
        variance.len(),
        "mean and variance of different sizes"
    );
    assert!(iterations > 0 && !mean.is_empty());
    let n = iterations as f64;
    let sum: f64 = mean
        .iter()
        .zip(variance)
        .flat_map(|(b, v)| (0..3).map(move |c| (b[c] as f64, v[c] as f64)))
        .map(|(b, v)| v / n / (b * b + REL_MSE_EPSILON))
        .sum();
    sum / (3 * mean.len()) as f64
}

/// The image the renders are scored against; its JSON is its provenance and noise floor.
#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    #[serde(skip)]
    pub width: u32,
    #[serde(skip)]
    pub height: u32,
    #[serde(skip)]
    pub mean: Vec<[f32; 4]>,
    /// Where it came from: `nee, 4096 spp, seed 1592655873` or the EXR's path.
    pub source: String,
    pub spp: Option<u32>,
    pub seed: Option<u32>,
    pub wall_s: Option<f64>,
    /// [`reference_noise_floor`], where the iterations' variance is known.
    #[serde(rename = "noise_floor_rel_mse")]
    pub noise_floor: Option<f64>,
    /// Per-pixel standard error of the RGB channels, where known (a rendered reference's
    /// iterations, or an error image given beside the EXR): the block comparison's z-scores.
    #[serde(skip)]
    pub standard_error: Option<Vec<[f32; 3]>>,
    /// Where the standard errors came from.
    pub standard_error_source: Option<String>,
}

impl Reference {
    /// The mean of a render of `nee` with `seed`, and the noise floor its variance gives.
    pub fn from_output(out: &RenderOutput, seed: u32) -> Self {
        Self {
            width: out.width,
            height: out.height,
            mean: out.mean.clone(),
            source: format!("nee, {} spp, seed {seed}", out.iterations),
            spp: Some(out.iterations),
            seed: Some(seed),
            wall_s: Some(out.render_seconds),
            noise_floor: Some(reference_noise_floor(
                &out.mean,
                &out.variance,
                out.iterations,
            )),
            standard_error: Some(standard_errors(out)),
            standard_error_source: Some("its iterations' variance".into()),
        }
    }

    /// The reference's blocks of `block` pixels (zero variance where no error is known).
    pub fn blocks(&self, block: u32) -> BlockImage {
        BlockImage::from_rgb(self.width, self.height, block, &self.mean, |i| {
            self.standard_error
                .as_ref()
                .map_or([0.0; 3], |se| se[i].map(|e| e as f64))
        })
    }

    /// Reads the per-pixel standard errors from an EXR of the reference's size (RGB: e.g.
    /// the `*.stderr.exr` that `scripts/mitsuba_reference.py` writes).
    pub fn with_standard_error_exr(mut self, path: &Path) -> Result<Self> {
        let image = read_rgba_exr(path).with_context(|| {
            format!("reading the reference's standard errors {}", path.display())
        })?;
        anyhow::ensure!(
            (image.0, image.1) == (self.width, self.height),
            "the standard-error image {} is {} x {}, the reference {} x {}",
            path.display(),
            image.0,
            image.1,
            self.width,
            self.height
        );
        self.standard_error = Some(image.2.iter().map(|p| [p[0], p[1], p[2]]).collect());
        self.standard_error_source = Some(path.display().to_string());
        Ok(self)
    }

    /// Reads the RGBA layer of an EXR written by `restir render` (or RGB, by another
    /// renderer).
    pub fn read_exr(path: &Path) -> Result<Self> {
        let (width, height, mean) = read_rgba_exr(path)
            .with_context(|| format!("reading the reference {}", path.display()))?;
        Ok(Self {
            width,
            height,
            mean,
            source: path.display().to_string(),
            spp: None,
            seed: None,
            wall_s: None,
            noise_floor: None,
            standard_error: None,
            standard_error_source: None,
        })
    }

    /// An error unless the reference has `base`'s image size.
    pub fn check_size(&self, base: &RenderSettings) -> Result<()> {
        anyhow::ensure!(
            (self.width, self.height) == (base.width, base.height),
            "the reference {} is {} x {}, the renders {} x {}: give --width {} --height {}",
            self.source,
            self.width,
            self.height,
            base.width,
            base.height,
            self.width,
            self.height
        );
        Ok(())
    }
}

/// Per-pixel standard errors of a render's mean: sqrt(variance / iterations).
pub fn standard_errors(out: &RenderOutput) -> Vec<[f32; 3]> {
    let n = out.iterations.max(1) as f32;
    out.variance
        .iter()
        .map(|v| v.map(|c| (c.max(0.0) / n).sqrt()))
        .collect()
}

/// The first RGB(A) layer of an EXR: width, height and the pixels row by row (alpha 1 where
/// the file has none).
pub fn read_rgba_exr(path: &Path) -> Result<(u32, u32, Vec<[f32; 4]>)> {
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |size, _| {
            (
                size.width(),
                vec![[0.0f32; 4]; size.width() * size.height()],
            )
        },
        |(width, pixels): &mut (usize, Vec<[f32; 4]>), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            pixels[pos.y() * *width + pos.x()] = [r, g, b, a];
        },
    )?;
    let size = image.layer_data.size;
    let (_, pixels) = image.layer_data.channel_data.pixels;
    Ok((size.width() as u32, size.height() as u32, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(value: f32, n: usize) -> Vec<[f32; 4]> {
        vec![[value, value, value, 1.0]; n]
    }

    #[test]
    fn rel_mse_of_a_planted_error() {
        // Reference 1 everywhere, the test 1.1 in every channel: 0.01 / 1.01.
        let r = rel_mse(&flat(1.1, 16), &flat(1.0, 16));
        assert!((r - 0.01 / 1.01).abs() < 1e-7, "{r}");
        // One wrong channel of one pixel out of 4: reference 2, test 2.5 in red only.
        let reference = flat(2.0, 4);
        let mut test = reference.clone();
        test[3][0] = 2.5;
        let expected = 0.25 / 4.01 / 12.0;
        let r = rel_mse(&test, &reference);
        assert!((r - expected).abs() < 1e-9, "{r} vs {expected}");
        // A black reference: the epsilon alone. Alpha never counts.
        let mut test = flat(0.1, 2);
        test[0][3] = 7.0;
        let r = rel_mse(&test, &flat(0.0, 2));
        assert!((r - 1.0).abs() < 1e-6, "{r}");
        assert_eq!(rel_mse(&reference, &reference), 0.0);
    }

    #[test]
    fn luminance_ratio_of_a_planted_scale() {
        let reference: Vec<[f32; 4]> = (0..10)
            .map(|i| [i as f32, 0.5 * i as f32, 2.0, 1.0])
            .collect();
        let darker: Vec<[f32; 4]> = reference
            .iter()
            .map(|p| [0.8 * p[0], 0.8 * p[1], 0.8 * p[2], p[3]])
            .collect();
        assert!((luminance_ratio(&darker, &reference) - 0.8).abs() < 1e-6);
        // Rec. 709 weights: pure green has luminance 0.7152.
        assert!((mean_luminance(&[[0.0, 1.0, 0.0, 1.0]]) - 0.7152).abs() < 1e-6);
    }

    #[test]
    fn noise_floor_is_variance_over_n() {
        let mean = flat(1.0, 3);
        let variance = vec![[2.02, 2.02, 2.02]; 3];
        let f = reference_noise_floor(&mean, &variance, 100);
        assert!((f - 0.02).abs() < 1e-9, "{f}");
    }
}
