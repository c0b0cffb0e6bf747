//! Block-by-block comparison of two images: a region can be wrong while the image mean is
//! right (a light that self-occludes near an emitter darkens the receivers beside it, a few
//! per cent of the image), so every correctness check compares the mean luminance of each
//! block of B x B pixels, as a ratio and as a z-score against both images' standard errors.
//!
//! A block's standard error comes from its pixels' variances where the pixels are
//! independent ([`BlockImage::from_pixels`]: nee, ris, a reference's own passes), or from the
//! spread of independent runs where they are not ([`BlockImage::from_runs`]: spatial reuse
//! correlates neighbouring pixels, so their variances understate the block's).

use restir_scene::lights::luminance;
use serde::Serialize;

/// The per-block mean luminance of an image and the variance of each block's mean.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockImage {
    pub width: u32,
    pub height: u32,
    /// Block side in pixels (the last row and column of blocks may be smaller).
    pub block: u32,
    /// Mean luminance of each block, row by row.
    pub mean: Vec<f64>,
    /// Variance of each block's mean (its standard error squared).
    pub variance: Vec<f64>,
}

/// The Rec. 709 luminance of an RGB(A) pixel, in f64.
pub fn pixel_luminance(p: &[f32]) -> f64 {
    luminance(glam::Vec3::new(p[0], p[1], p[2])) as f64
}

impl BlockImage {
    /// Blocks along x and y.
    pub fn blocks_xy(width: u32, height: u32, block: u32) -> (u32, u32) {
        (width.div_ceil(block), height.div_ceil(block))
    }

    /// The block of pixel (x, y).
    fn block_of(width: u32, block: u32, x: u32, y: u32) -> usize {
        let (bx, _) = Self::blocks_xy(width, 1, block);
        ((y / block) * bx + x / block) as usize
    }

    /// Pixels in each block.
    fn pixel_counts(width: u32, height: u32, block: u32) -> Vec<f64> {
        let (bx, by) = Self::blocks_xy(width, height, block);
        let mut counts = vec![0.0; (bx * by) as usize];
        for y in 0..height {
            for x in 0..width {
                counts[Self::block_of(width, block, x, y)] += 1.0;
            }
        }
        counts
    }

    /// Blocks of an image whose pixels are independent estimates: `luminance` per pixel and
    /// `pixel_variance`, the variance of each pixel's estimate (its standard error squared),
    /// summed over the block / n^2.
    pub fn from_pixels(
        width: u32,
        height: u32,
        block: u32,
        luminance: &[f64],
        pixel_variance: &[f64],
    ) -> Self {
        assert!(block > 0, "blocks of 0 pixels");
        let n = (width * height) as usize;
        assert_eq!(luminance.len(), n, "luminance of another image size");
        assert_eq!(pixel_variance.len(), n, "variance of another image size");
        let counts = Self::pixel_counts(width, height, block);
        let mut mean = vec![0.0; counts.len()];
        let mut variance = vec![0.0; counts.len()];
        for y in 0..height {
            for x in 0..width {
                let b = Self::block_of(width, block, x, y);
                let i = (y * width + x) as usize;
                mean[b] += luminance[i];
                variance[b] += pixel_variance[i];
            }
        }
        for (b, &c) in counts.iter().enumerate() {
            mean[b] /= c;
            variance[b] /= c * c;
        }
        Self {
            width,
            height,
            block,
            mean,
            variance,
        }
    }

    /// Blocks of the mean of independent runs, each a luminance image: the blocks' means over
    /// the runs and the variance of that mean from the runs' spread (correct whatever the
    /// correlation between a run's pixels). Needs at least two runs.
    pub fn from_runs(width: u32, height: u32, block: u32, runs: &[Vec<f64>]) -> Self {
        assert!(runs.len() >= 2, "a spread needs at least two runs");
        let zero = vec![0.0; (width * height) as usize];
        let per_run: Vec<Vec<f64>> = runs
            .iter()
            .map(|lum| Self::from_pixels(width, height, block, lum, &zero).mean)
            .collect();
        let r = runs.len() as f64;
        let blocks = per_run[0].len();
        let mut mean = vec![0.0; blocks];
        let mut variance = vec![0.0; blocks];
        for b in 0..blocks {
            let m = per_run.iter().map(|run| run[b]).sum::<f64>() / r;
            let ss = per_run.iter().map(|run| (run[b] - m).powi(2)).sum::<f64>();
            mean[b] = m;
            variance[b] = ss / (r - 1.0) / r;
        }
        Self {
            width,
            height,
            block,
            mean,
            variance,
        }
    }

    /// Blocks of an RGB(A) image with per-pixel variances of its RGB channels (as a render's
    /// accumulators give them, per iteration: divided by `iterations`) or standard errors.
    /// The luminance's variance treats the channels as fully correlated (one light sample
    /// lights all three), an upper bound: sqrt(var) of the luminance = sum w_c sd_c.
    pub fn from_rgb(
        width: u32,
        height: u32,
        block: u32,
        pixels: &[[f32; 4]],
        standard_error: impl Fn(usize) -> [f64; 3],
    ) -> Self {
        let lum: Vec<f64> = pixels.iter().map(|p| pixel_luminance(p)).collect();
        let var: Vec<f64> = (0..pixels.len())
            .map(|i| {
                let se = standard_error(i);
                (0.2126 * se[0] + 0.7152 * se[1] + 0.0722 * se[2]).powi(2)
            })
            .collect();
        Self::from_pixels(width, height, block, &lum, &var)
    }

    /// The same blocks, labelled as those of a `width` x `height` image in blocks of `block`:
    /// a render at 1/k of a reference's resolution (a box-filtered pixel covers k x k of the
    /// reference's) compared with it, blocks of b/k pixels against blocks of b.
    pub fn at_resolution(mut self, width: u32, height: u32, block: u32) -> Self {
        assert!(
            width * self.block == self.width * block && height * self.block == self.height * block,
            "{} x {} in blocks of {} is not {width} x {height} in blocks of {block} rescaled",
            self.width,
            self.height,
            self.block
        );
        (self.width, self.height, self.block) = (width, height, block);
        self
    }

    /// The pixel rectangle [x0, x1) x [y0, y1) of block `b`.
    pub fn rect(&self, b: usize) -> [u32; 4] {
        let (bx, _) = Self::blocks_xy(self.width, self.height, self.block);
        let (x, y) = (b as u32 % bx, b as u32 / bx);
        let x0 = x * self.block;
        let y0 = y * self.block;
        [
            x0,
            y0,
            (x0 + self.block).min(self.width),
            (y0 + self.block).min(self.height),
        ]
    }

    /// The image's mean luminance (the blocks weighted by their pixels).
    pub fn image_mean(&self) -> f64 {
        let counts = Self::pixel_counts(self.width, self.height, self.block);
        let total: f64 = counts.iter().sum();
        self.mean
            .iter()
            .zip(&counts)
            .map(|(m, c)| m * c)
            .sum::<f64>()
            / total
    }

    /// The variance of the image's mean luminance (the blocks taken as independent).
    pub fn image_mean_variance(&self) -> f64 {
        let counts = Self::pixel_counts(self.width, self.height, self.block);
        let total: f64 = counts.iter().sum();
        self.variance
            .iter()
            .zip(&counts)
            .map(|(v, c)| v * (c / total).powi(2))
            .sum()
    }
}

/// One block of a comparison.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Block {
    /// Pixels [x0, x1) x [y0, y1).
    pub rect: [u32; 4],
    pub test: f64,
    pub reference: f64,
    /// sqrt of the two blocks' variances added.
    pub standard_error: f64,
}

impl Block {
    /// test / reference.
    pub fn ratio(&self) -> f64 {
        self.test / self.reference
    }

    /// (test - reference) / standard error (infinite for a difference without any noise).
    pub fn z(&self) -> f64 {
        let d = self.test - self.reference;
        if d == 0.0 {
            0.0
        } else {
            d / self.standard_error
        }
    }

    /// Whether the block agrees: |test - reference| <= z_max SE + relative x max(reference,
    /// `floor`) (a floor for the dark blocks, whose noise a few runs may not show).
    pub fn agrees(&self, z_max: f64, relative: f64, floor: f64) -> bool {
        (self.test - self.reference).abs()
            <= z_max * self.standard_error + relative * self.reference.abs().max(floor)
    }
}

/// Two images compared block by block.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BlockComparison {
    /// Block side in pixels.
    pub block: u32,
    /// Image mean luminance, test over reference.
    pub mean_ratio: f64,
    /// The standard error of `mean_ratio` (first order, from both images' variances).
    pub mean_ratio_standard_error: f64,
    /// The reference's image mean luminance.
    pub reference_mean: f64,
    /// Blocks whose reference is bright enough for a ratio to mean something (at least
    /// [`DARK_BLOCK`] of the image mean); the darker ones are still held to their z-score.
    pub blocks: Vec<Block>,
    /// The blocks too dark for a ratio.
    pub dark_blocks: Vec<Block>,
}

/// A block darker than this fraction of the image mean has no meaningful ratio.
pub const DARK_BLOCK: f64 = 0.01;

impl BlockComparison {
    /// Compares `test` with `reference` (the same image and block sizes).
    pub fn new(test: &BlockImage, reference: &BlockImage) -> Self {
        assert_eq!(
            (test.width, test.height, test.block),
            (reference.width, reference.height, reference.block),
            "block images of different shapes"
        );
        let image_mean = reference.image_mean();
        let (mut blocks, mut dark_blocks) = (Vec::new(), Vec::new());
        for b in 0..test.mean.len() {
            let block = Block {
                rect: test.rect(b),
                test: test.mean[b],
                reference: reference.mean[b],
                standard_error: (test.variance[b] + reference.variance[b]).sqrt(),
            };
            if reference.mean[b] >= DARK_BLOCK * image_mean {
                blocks.push(block);
            } else {
                dark_blocks.push(block);
            }
        }
        let (t, r) = (test.image_mean(), image_mean);
        let ratio = t / r;
        let relative_variance =
            test.image_mean_variance() / (t * t) + reference.image_mean_variance() / (r * r);
        Self {
            block: test.block,
            mean_ratio: ratio,
            mean_ratio_standard_error: ratio * relative_variance.sqrt(),
            reference_mean: r,
            blocks,
            dark_blocks,
        }
    }

    /// Whether the image means agree: |ratio - 1| <= z_max SE + relative.
    pub fn mean_agrees(&self, z_max: f64, relative: f64) -> bool {
        (self.mean_ratio - 1.0).abs() <= z_max * self.mean_ratio_standard_error + relative
    }

    /// The bright block whose ratio is furthest from 1.
    pub fn worst_ratio(&self) -> Option<&Block> {
        self.blocks
            .iter()
            .max_by(|a, b| (a.ratio() - 1.0).abs().total_cmp(&(b.ratio() - 1.0).abs()))
    }

    /// The block (bright or dark) with the largest |z|.
    pub fn worst_z(&self) -> Option<&Block> {
        self.blocks
            .iter()
            .chain(&self.dark_blocks)
            .max_by(|a, b| a.z().abs().total_cmp(&b.z().abs()))
    }

    /// The blocks (bright or dark) that do not agree within z_max SE + relative (of the
    /// reference's block, and at least of [`DARK_BLOCK`] x the reference's image mean).
    pub fn disagreeing(&self, z_max: f64, relative: f64) -> Vec<&Block> {
        let floor = DARK_BLOCK * self.reference_mean;
        self.blocks
            .iter()
            .chain(&self.dark_blocks)
            .filter(|b| !b.agrees(z_max, relative, floor))
            .collect()
    }

    /// One line: the mean ratio, the worst block by ratio and by z.
    pub fn summary(&self) -> String {
        let ratio = self.worst_ratio().map_or("-".into(), |b| {
            format!("{:.4} at {:?} (z {:.1})", b.ratio(), b.rect, b.z())
        });
        let z = self.worst_z().map_or("-".into(), |b| {
            format!("{:.1} at {:?} (ratio {:.4})", b.z(), b.rect, b.ratio())
        });
        format!(
            "mean ratio {:.4} +- {:.4}; {}x{} blocks: worst ratio {ratio}, worst z {z}",
            self.mean_ratio, self.mean_ratio_standard_error, self.block, self.block
        )
    }
}

/// The z above which one of `blocks` independent standard-normal blocks lies with
/// probability `family_alpha` (Bonferroni): the threshold for "every block agrees" that a
/// correct estimator fails only that often.
pub fn bonferroni_z(blocks: usize, family_alpha: f64) -> f64 {
    // The upper tail 2 (1 - Phi(z)) = alpha / blocks, by bisection on erfc.
    let target = family_alpha / blocks.max(1) as f64;
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if erfc(mid / std::f64::consts::SQRT_2) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The complementary error function (Numerical Recipes' erfcc, relative error below 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398
                                    + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 64 x 64 image of luminance 1 (+ a gradient) with per-pixel variance 0.01.
    fn flat(f: impl Fn(u32, u32) -> f64) -> (Vec<f64>, Vec<f64>) {
        let lum = (0..64 * 64).map(|i| f(i % 64, i / 64)).collect();
        (lum, vec![1e-4; 64 * 64])
    }

    #[test]
    fn a_dark_region_fails_while_the_image_mean_holds() {
        let base = |x: u32, y: u32| 1.0 + 0.001 * (x + y) as f64;
        let (lum, var) = flat(base);
        let reference = BlockImage::from_pixels(64, 64, 16, &lum, &var);
        // The planted bias: one 16 x 16 block 10% darker, 1/16 of the image: the mean moves
        // by 0.6%, within 1%.
        let (dark, _) = flat(|x, y| base(x, y) * if x < 16 && y < 16 { 0.9 } else { 1.0 });
        let test = BlockImage::from_pixels(64, 64, 16, &dark, &var);
        let c = BlockComparison::new(&test, &reference);
        assert!((c.mean_ratio - 1.0).abs() < 0.01, "{}", c.mean_ratio);
        let worst = c.worst_ratio().unwrap();
        assert_eq!(worst.rect, [0, 0, 16, 16]);
        assert!((worst.ratio() - 0.9).abs() < 1e-9);
        assert_eq!(c.disagreeing(3.0, 0.01).len(), 1);
        // The unbiased image agrees everywhere.
        let same = BlockComparison::new(&reference, &reference);
        assert!(same.disagreeing(3.0, 0.0).is_empty());
        assert_eq!(same.worst_z().unwrap().z(), 0.0);
    }

    #[test]
    fn standard_errors_of_pixels_and_of_runs() {
        // Per-pixel variance v: a block of n pixels has variance v / n.
        let b = BlockImage::from_pixels(4, 4, 2, &[1.0; 16], &[0.4; 16]);
        assert_eq!(b.mean.len(), 4);
        assert!(b.variance.iter().all(|&v| (v - 0.1).abs() < 1e-12));
        // Partial blocks at the edges: a 3 x 3 image in 2 x 2 blocks has 4, 2, 2, 1 pixels.
        let b = BlockImage::from_pixels(3, 3, 2, &[2.0; 9], &[1.0; 9]);
        assert_eq!(b.rect(3), [2, 2, 3, 3]);
        let expected = [0.25, 0.5, 0.5, 1.0];
        for (v, e) in b.variance.iter().zip(expected) {
            assert!((v - e).abs() < 1e-12, "{v} vs {e}");
        }
        assert!((b.image_mean() - 2.0).abs() < 1e-12);
        // Runs 1 and 3 everywhere: mean 2, sample variance 2, of the mean 1.
        let runs = vec![vec![1.0; 4], vec![3.0; 4]];
        let b = BlockImage::from_runs(2, 2, 2, &runs);
        assert_eq!(b.mean, vec![2.0]);
        assert!((b.variance[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bonferroni_thresholds() {
        // Two-sided: one block at alpha 0.0027 gives z = 3; 64 blocks at 0.05, 3.36.
        assert!((bonferroni_z(1, 0.0027) - 3.0).abs() < 2e-3);
        assert!((bonferroni_z(64, 0.05) - 3.36).abs() < 0.01);
        assert!((erfc(0.0) - 1.0).abs() < 1e-7 && (erfc(-1.0) - 1.8427008).abs() < 1e-6);
    }
}
