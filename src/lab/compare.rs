//! `restir compare`: its arguments, the base settings and plan they give, and the subcommand
//! over the lab's comparison ([`restir_lab::compare`]: the renders, scores and report).

use std::{path::PathBuf, sync::Arc};

use anyhow::Result;
use clap::Args;
use restir_gpu::{GpuContext, Method, RenderSettings, Renderer};
use restir_lab::compare::{
    compare, select_configurations, warm_up, Configuration, EqualTime, Plan, Reference,
};
use restir_scene::lights::LightTable;

use crate::args::{time_budget, ResamplingArgs};
use crate::{output, scene};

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

/// The `compare` subcommand.
pub fn run(args: CompareArgs) -> Result<()> {
    let plan = args.plan()?;
    let base = args.base()?;

    let mut scene = scene::load_scene(args.scene.as_deref())?;
    scene.environment = args.transport.environment()?;
    let lights = LightTable::build(&scene);
    let ctx = Arc::new(GpuContext::new()?);
    let (layout, why) = args.bvh.resolve(&ctx);
    eprintln!("traversal: {layout} ({why})");
    let mut renderer = Renderer::with_bvh(ctx.clone(), &scene, &lights, layout)?;

    let reference = match &args.reference {
        Some(path) => {
            let mut reference = Reference::read_exr(path)?;
            if let Some(se) = &args.reference_stderr {
                reference = reference.with_standard_error_exr(se)?;
            }
            reference.check_size(&base)?;
            reference
        }
        None => {
            eprintln!(
                "rendering the reference: nee, {} spp at {} x {}",
                args.reference_spp, args.width, args.height
            );
            warm_up(&mut renderer, &base, &[Configuration::nee()])?;
            let (reference, out) = Reference::render(&mut renderer, &base, args.reference_spp)?;
            if let Some(path) = &args.save_reference {
                output::write_exr(
                    path,
                    &out,
                    false,
                    &serde_json::json!({"nee_reference_spp": args.reference_spp, "base": &base})
                        .to_string(),
                )?;
                eprintln!("wrote the reference to {}", path.display());
            }
            reference
        }
    };
    let comparison = compare(&mut renderer, &base, &plan, reference, &mut |what| {
        eprintln!("rendering {what}")
    })?;

    let scene_name = scene::scene_name(args.scene.as_deref());
    println!("scene: {scene_name}, adapter: {}", ctx.adapter_info.name);
    print!("{}", comparison.table());
    if let Some(path) = &args.json {
        let adapter = ctx.adapter_description();
        output::write_json(path, &comparison.report(&scene_name, &adapter))?;
    }
    Ok(())
}
