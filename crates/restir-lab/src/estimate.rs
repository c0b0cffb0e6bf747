//! Per-pixel estimates with standard errors, and the test that two agree: the machinery of
//! the unbiasedness tests (tests/stats/unbiased.rs, tests/stats/unbiased_paths.rs); and the same block by
//! block (tests/stats/blockwise.rs), where a region can be wrong while the image mean is right.
//! The tests reach it as `common::estimate` (tests/common/mod.rs re-exports it). Its
//! functions panic on a failed render: they are test machinery.

use crate::compare::{
    blocks::{bonferroni_z, pixel_luminance},
    output_blocks, BlockComparison, BlockImage,
};
use restir_gpu::{RenderSettings, Renderer};
use restir_scene::lights::luminance;

/// Per-pixel mean and standard error (RGB), and the image size.
#[derive(Debug)]
pub struct Estimate {
    pub width: u32,
    pub height: u32,
    pub mean: Vec<[f64; 3]>,
    pub se: Vec<[f64; 3]>,
    /// The luminance image of each independent run, where the estimate is their mean (its
    /// blocks' errors then come from the runs' spread: right also for correlated pixels).
    pub runs: Vec<Vec<f64>>,
}

/// Block side of the block-by-block check of [`agrees`].
pub const AGREEMENT_BLOCK: u32 = 8;

impl Estimate {
    /// The estimate's blocks of `block` pixels: from the runs where there are runs, else from
    /// the pixels' standard errors (independent pixels).
    pub fn blocks(&self, block: u32) -> BlockImage {
        if self.runs.len() >= 2 {
            return BlockImage::from_runs(self.width, self.height, block, &self.runs);
        }
        let lum: Vec<f64> = self.mean.iter().map(|m| lum3(*m)).collect();
        let var: Vec<f64> = self
            .se
            .iter()
            .map(|e| (0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2]).powi(2))
            .collect();
        BlockImage::from_pixels(self.width, self.height, block, &lum, &var)
    }
}

fn lum3(v: [f64; 3]) -> f64 {
    luminance(glam::Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)) as f64
}

/// One render's mean, with standard errors from its own independent iterations (no reuse
/// across iterations: a reference).
pub fn single(renderer: &mut Renderer, s: &RenderSettings) -> Estimate {
    let out = renderer.render(s, &mut |_| {}).unwrap();
    let n = out.iterations as f64;
    Estimate {
        width: out.width,
        height: out.height,
        runs: Vec::new(),
        mean: out
            .mean
            .iter()
            .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
            .collect(),
        se: out
            .variance
            .iter()
            .map(|v| {
                [
                    (v[0] as f64 / n).sqrt(),
                    (v[1] as f64 / n).sqrt(),
                    (v[2] as f64 / n).sqrt(),
                ]
            })
            .collect(),
    }
}

/// The mean of `runs` independent runs (seeds 17, 18, ...) of `spp_per_run` iterations each,
/// with standard errors from the spread of the runs (reuse across iterations correlates a
/// run's iterations, not the runs).
pub fn runs(
    renderer: &mut Renderer,
    base: &RenderSettings,
    runs: u32,
    spp_per_run: u32,
) -> Estimate {
    runs_with(base.width, base.height, runs, |run| {
        let s = RenderSettings {
            spp: spp_per_run,
            seed: 17 + run,
            ..base.clone()
        };
        renderer.render(&s, &mut |_| {}).unwrap()
    })
}

/// The mean of the `runs` images that `render(run)` gives (independent runs), with standard
/// errors from their spread.
pub fn runs_with(
    width: u32,
    height: u32,
    runs: u32,
    mut render: impl FnMut(u32) -> restir_gpu::RenderOutput,
) -> Estimate {
    let pixels = (width * height) as usize;
    let mut sum = vec![[0.0f64; 3]; pixels];
    let mut sum2 = vec![[0.0f64; 3]; pixels];
    let mut images = Vec::new();
    for run in 0..runs {
        let out = render(run);
        images.push(out.mean.iter().map(|p| pixel_luminance(p)).collect());
        for (i, p) in out.mean.iter().enumerate() {
            for c in 0..3 {
                sum[i][c] += p[c] as f64;
                sum2[i][c] += (p[c] as f64).powi(2);
            }
        }
    }
    let r = runs as f64;
    let mean: Vec<[f64; 3]> = sum.iter().map(|s| [s[0] / r, s[1] / r, s[2] / r]).collect();
    let se = (0..pixels)
        .map(|i| {
            let mut e = [0.0; 3];
            for c in 0..3 {
                let var = ((sum2[i][c] - r * mean[i][c].powi(2)) / (r - 1.0)).max(0.0);
                e[c] = (var / r).sqrt();
            }
            e
        })
        .collect();
    Estimate {
        width,
        height,
        mean,
        se,
        runs: images,
    }
}

/// An absolute error every pixel is allowed, as a fraction of the reference's mean: the faces
/// the lights graze (radiance ~1e-5 against a mean of ~0.1) are rare events for a resampling
/// estimator, whose few runs then mostly see nothing and report a near-zero standard error.
/// 1e-3 of the mean is far below any bias that matters (a planted one moves pixels by 10%).
pub const ABSOLUTE_FLOOR: f64 = 1e-3;

/// (fraction of pixels within 3 combined standard errors, mean-luminance ratio).
pub fn compare(test: &Estimate, reference: &Estimate) -> (f64, f64) {
    let pixels = test.mean.len() as f64;
    let floor = ABSOLUTE_FLOOR
        * reference
            .mean
            .iter()
            .map(|m| (m[0] + m[1] + m[2]) / 3.0)
            .sum::<f64>()
        / pixels;
    let (mut inside, mut lum_test, mut lum_ref) = (0usize, 0.0f64, 0.0f64);
    for i in 0..test.mean.len() {
        let ok = (0..3).all(|c| {
            let se = (test.se[i][c].powi(2) + reference.se[i][c].powi(2) + floor.powi(2)).sqrt();
            let diff = (test.mean[i][c] - reference.mean[i][c]).abs();
            diff <= 3.0 * se
        });
        inside += ok as usize;
        let lum =
            |v: [f64; 3]| luminance(glam::Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)) as f64;
        lum_test += lum(test.mean[i]);
        lum_ref += lum(reference.mean[i]);
    }
    (inside as f64 / test.mean.len() as f64, lum_test / lum_ref)
}

/// Whether `test` agrees with `reference`: at least 99% of the pixels within 3 combined
/// standard errors and the mean luminance within 0.5%. Prints the figures.
pub fn agrees(name: &str, test: &Estimate, reference: &Estimate) -> bool {
    agrees_within(name, test, reference, 0.99)
}

/// [`agrees`] with at least `min_fraction` of the pixels within 3 standard errors. Also
/// block by block: every 8 x 8 block's mean luminance within z SE + 1% of the reference's, z
/// the Bonferroni threshold over the blocks at 1e-3 (a region can be wrong while the pixels'
/// fraction and the image mean pass).
pub fn agrees_within(name: &str, test: &Estimate, reference: &Estimate, min_fraction: f64) -> bool {
    let (fraction, ratio) = compare(test, reference);
    let b = AGREEMENT_BLOCK.min(test.width).min(test.height);
    let blocks = BlockComparison::new(&test.blocks(b), &reference.blocks(b));
    let z = bonferroni_z(blocks.blocks.len() + blocks.dark_blocks.len(), 1e-3);
    let bad = blocks.disagreeing(z, 0.01);
    let ok = fraction >= min_fraction && (ratio - 1.0).abs() <= 0.005 && bad.is_empty();
    eprintln!(
        "{name}: {:.2}% of pixels within 3 SE, mean ratio {ratio:.4}, {} of {} blocks outside \
         {z:.2} SE + 1% ({}) -> {}",
        100.0 * fraction,
        bad.len(),
        blocks.blocks.len() + blocks.dark_blocks.len(),
        blocks.summary(),
        if ok { "unbiased" } else { "BIASED" }
    );
    ok
}

/// The blocks of `block` pixels of one render whose pixels are independent estimates (nee,
/// ris): their standard errors from each pixel's iterations.
pub fn blocks_single(renderer: &mut Renderer, s: &RenderSettings, block: u32) -> BlockImage {
    output_blocks(&renderer.render(s, &mut |_| {}).unwrap(), block)
}

/// The blocks of the mean of `runs` independent runs (seeds 17, 18, ...) of `spp_per_run`
/// iterations, their standard errors from the spread of the runs: right also where a run's
/// pixels are correlated (restir's spatial reuse).
pub fn blocks_runs(
    renderer: &mut Renderer,
    base: &RenderSettings,
    runs: u32,
    spp_per_run: u32,
    block: u32,
) -> BlockImage {
    let images: Vec<Vec<f64>> = (0..runs)
        .map(|run| {
            let s = RenderSettings {
                spp: spp_per_run,
                seed: 17 + run,
                ..base.clone()
            };
            let out = renderer.render(&s, &mut |_| {}).unwrap();
            out.mean.iter().map(|p| pixel_luminance(p)).collect()
        })
        .collect();
    BlockImage::from_runs(base.width, base.height, block, &images)
}

/// The blocks of `s`: nee and ris from one render (their pixels are independent), restir
/// from `restir_runs` independent runs of spp / runs iterations each (its reuse correlates
/// pixels).
pub fn blocks_of(
    renderer: &mut Renderer,
    s: &RenderSettings,
    restir_runs: u32,
    block: u32,
) -> BlockImage {
    match s.method {
        restir_gpu::Method::Restir(_) => {
            blocks_runs(renderer, s, restir_runs, s.spp / restir_runs, block)
        }
        _ => blocks_single(renderer, s, block),
    }
}

/// Whether `test` agrees with `reference` in every block: |difference| within `z_max`
/// combined standard errors + `relative` of the reference, and the image means within
/// `z_max` standard errors of their ratio + `mean_tolerance`. Prints the summary and every
/// disagreeing block.
pub fn blocks_agree(
    name: &str,
    test: &BlockImage,
    reference: &BlockImage,
    z_max: f64,
    relative: f64,
    mean_tolerance: f64,
) -> bool {
    let c = BlockComparison::new(test, reference);
    let bad = c.disagreeing(z_max, relative);
    let ok = bad.is_empty() && c.mean_agrees(z_max, mean_tolerance);
    eprintln!(
        "{name}: {} -> {} ({} of {} blocks outside {z_max:.2} SE + {:.1}%)",
        c.summary(),
        if ok { "agrees" } else { "DISAGREES" },
        bad.len(),
        c.blocks.len() + c.dark_blocks.len(),
        100.0 * relative
    );
    for b in bad.iter().take(8) {
        eprintln!(
            "    {:?}: {:.5} vs {:.5} (ratio {:.4}, z {:.1})",
            b.rect,
            b.test,
            b.reference,
            b.ratio(),
            b.z()
        );
    }
    ok
}
