//! `restir compare`'s arguments, and the base settings and plan they give.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use restir_gpu::{Method, RenderSettings};

use super::plan::{select_configurations, EqualTime, Plan};
use crate::args::{time_budget, ResamplingArgs};

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The scene (.gltf or .glb). Without one, the bundled Cornell box.
    pub scene: Option<PathBuf>,
    #[arg(long, default_value_t = 128)]
    pub width: u32,
    #[arg(long, default_value_t = 128)]
    pub height: u32,
    /// Iterations (samples per pixel) of every configuration at equal spp.
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Iterations of the `nee` reference render.
    #[arg(long, default_value_t = 4096)]
    pub reference_spp: u32,
    /// Use this EXR as the reference instead of rendering one (e.g. from `restir render
    /// --method nee --spp 65536 --seed 12345`; use a --seed other than this command's).
    #[arg(long, conflicts_with = "reference_spp")]
    pub reference: Option<PathBuf>,
    /// The per-pixel standard error of --reference (an RGB EXR of its size, e.g. the
    /// `.stderr.exr` of scripts/mitsuba_reference.py), for the blocks' z-scores.
    #[arg(long, requires = "reference")]
    pub reference_stderr: Option<PathBuf>,
    /// Block side in pixels of the block-by-block comparison (worst block ratio and z).
    #[arg(long, default_value_t = 32)]
    pub block: u32,
    /// Write the rendered reference to this EXR, for reuse with --reference.
    #[arg(long, conflicts_with = "reference")]
    pub save_reference: Option<PathBuf>,
    /// The equal-time budget in seconds [default: the time `nee` took for --spp iterations].
    #[arg(long)]
    pub time_budget: Option<f64>,
    /// Skip the equal-time renders.
    #[arg(long, conflicts_with = "time_budget")]
    pub no_equal_time: bool,
    /// Only these configurations (comma-separated labels: nee, nee-light, nee-bsdf, ris,
    /// restir-none,
    /// restir-naive, restir-mis, restir-hmis, restir-pairwise, restir-post-mis,
    /// restir-mis-no-reuse, restir-mis-selected, restir-mis-no-reuse-selected,
    /// restir-post-mis-no-reuse, restir-pairwise[-no-reuse]-unshadowed,
    /// restir-post-mis[-no-reuse]-unshadowed, restir-pairwise[-no-reuse]-unshadowed-inputs,
    /// restir-mis-no-reuse-unshadowed-inputs); nee is always rendered, as the baseline of
    /// the ratios.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    #[command(flatten)]
    pub resampling: ResamplingArgs,
    #[command(flatten)]
    pub transport: crate::args::TransportArgs,
    #[command(flatten)]
    pub bvh: crate::args::BvhArgs,
    /// Seed of the test renders (the reference uses seed + 0x5EED0000).
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Write the rows (and the reference's details) as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

impl CompareArgs {
    /// What to render: the configurations of `--only`, the iterations and the equal-time
    /// budget.
    pub fn plan(&self) -> Result<Plan> {
        anyhow::ensure!(self.spp >= 1, "--spp must be at least 1");
        anyhow::ensure!(
            self.reference_spp >= 1,
            "--reference-spp must be at least 1"
        );
        anyhow::ensure!(self.block >= 1, "--block must be at least 1 pixel");
        let budget = time_budget(self.time_budget)?;
        Ok(Plan {
            configs: select_configurations(&self.only)?,
            spp: self.spp,
            equal_time: match (self.no_equal_time, budget) {
                (true, _) => EqualTime::Skip,
                (false, None) => EqualTime::NeeTime,
                (false, Some(t)) => EqualTime::Budget(t),
            },
            block: self.block,
        })
    }

    /// The settings every configuration starts from: the image, the seed and the resampling
    /// parameters (as restir's), validated.
    pub fn base(&self) -> Result<RenderSettings> {
        let base = self.transport.apply(RenderSettings {
            width: self.width,
            height: self.height,
            seed: self.seed,
            method: Method::Restir(self.resampling.restir()),
            ..Default::default()
        });
        base.validate()?;
        Ok(base)
    }
}
