//! The `restir` command line.

use std::{
    io::IsTerminal,
    path::{Path, PathBuf},
    sync::Arc,
    time::{Duration, Instant},
};

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use restir_gpu::{BiasMode, GpuContext, Method, RenderSettings, Renderer, Shading};
use restir_scene::{lights::LightTable, Scene};
use serde_json::json;

use crate::output;

/// The Cornell box that `restir render` draws when given no scene.
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../assets/cornell-box.gltf");

#[derive(Parser, Debug)]
#[command(
    name = "restir",
    version,
    about = "ReSTIR DI on wgpu compute shaders: glTF in, linear EXR out"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a glTF scene (.gltf or .glb) to a linear EXR.
    Render(RenderArgs),
    /// Compare the estimators against a high-spp nee reference, at equal spp and equal time:
    /// relMSE, its ratio to nee, mean-luminance ratio, wall and GPU time per pass.
    Compare(crate::compare::CompareArgs),
    /// Print the founding document's 1-D RIS experiments (tables 1-3).
    Experiments(ExperimentsArgs),
    /// Write the bundled scenes (Cornell boxes, many-lights stage) to a folder.
    GenerateAssets {
        /// Destination folder.
        #[arg(default_value = "assets")]
        dir: PathBuf,
    },
}

/// The resampling parameters, shared by `render` and `compare`.
#[derive(Args, Debug, Clone)]
pub struct ResamplingArgs {
    /// RIS candidates per pixel (M).
    #[arg(long, default_value_t = 32)]
    pub candidates: u32,
    /// Spatial reuse passes (restir).
    #[arg(long, default_value_t = 2)]
    pub spatial_passes: u32,
    /// Neighbours per reuse pass (restir), at most 16.
    #[arg(long, default_value_t = 5)]
    pub neighbors: u32,
    /// Neighbourhood radius in pixels (restir).
    #[arg(long, default_value_t = 30.0)]
    pub radius: f32,
    /// Cap on the previous iteration's confidence (the reused history reservoirs' M together),
    /// in multiples of --candidates.
    #[arg(long, default_value_t = 20.0)]
    pub m_cap: f32,
}

impl ResamplingArgs {
    pub fn apply(&self, s: &mut RenderSettings) {
        s.candidates = self.candidates;
        s.spatial_passes = self.spatial_passes;
        s.neighbors = self.neighbors;
        s.radius = self.radius;
        s.m_cap = self.m_cap;
    }
}

/// The estimator of `render`: the method, its bias correction and reuse, and its parameters.
#[derive(Args, Debug, Clone)]
pub struct EstimatorArgs {
    /// Estimator: nee (baseline), ris (RIS + visibility, no reuse) or restir.
    #[arg(long, default_value = "restir")]
    pub method: Method,
    /// Bias correction: none (biased 1/M), naive (1/Z), mis, hmis, pairwise.
    #[arg(long, default_value = "mis")]
    pub bias: BiasMode,
    /// Reuse the previous iteration's reservoirs (restir; the default).
    #[arg(long, overrides_with = "no_reuse_iterations")]
    pub reuse_iterations: bool,
    /// Do not reuse reservoirs across iterations.
    #[arg(long)]
    pub no_reuse_iterations: bool,
    /// Shading of restir's final reservoirs: inputs (the last reuse pass's expected value over
    /// its selection, sum m_i W_i f V: no colour noise from picking one light, no extra rays)
    /// or selected (f V W of the one selected sample). The biased mode none always shades
    /// the selected sample.
    #[arg(long, default_value = "inputs")]
    pub shading: Shading,
    #[command(flatten)]
    pub resampling: ResamplingArgs,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The scene (.gltf or .glb). Without one, the bundled Cornell box.
    pub scene: Option<PathBuf>,
    /// Output EXR (linear Rec.709 radiance, RGBA f32).
    #[arg(short, long, default_value = "out.exr")]
    pub output: PathBuf,
    #[arg(long, default_value_t = 512)]
    pub width: u32,
    #[arg(long, default_value_t = 512)]
    pub height: u32,
    /// Iterations (samples per pixel); with --time-budget, the maximum.
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    #[command(flatten)]
    pub estimator: EstimatorArgs,
    /// Also write a tonemapped sRGB PNG preview.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Add albedo, normal and depth layers to the EXR.
    #[arg(long)]
    pub aovs: bool,
    /// Render iterations until this many seconds are spent (equal-time comparisons).
    #[arg(long)]
    pub time_budget: Option<f64>,
    /// Write timings, GPU ms per pass, the adapter and every setting as JSON.
    #[arg(long)]
    pub stats_json: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct ExperimentsArgs {
    /// Independent runs per estimator.
    #[arg(long, default_value_t = 10_000)]
    pub runs: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Write PNG histograms of the selected samples into this folder.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

impl EstimatorArgs {
    pub fn apply(&self, s: &mut RenderSettings) {
        s.method = self.method;
        s.bias = self.bias;
        s.reuse_iterations = !self.no_reuse_iterations;
        s.shading = self.shading;
        self.resampling.apply(s);
    }
}

/// Loads a scene file, or the bundled Cornell box, and prints the loader's warnings.
pub fn load_scene(path: Option<&Path>) -> Result<Scene> {
    let scene = match path {
        Some(p) => {
            restir_scene::load_path(p).with_context(|| format!("loading {}", p.display()))?
        }
        None => restir_scene::load_slice(DEFAULT_SCENE, None)
            .context("loading the bundled Cornell box")?,
    };
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}

pub fn settings_json(s: &RenderSettings) -> serde_json::Value {
    json!({
        "width": s.width, "height": s.height, "spp": s.spp, "seed": s.seed,
        "method": s.method.name(), "candidates": s.candidates,
        "spatial_passes": s.spatial_passes, "neighbors": s.neighbors, "radius": s.radius,
        "bias": s.bias.to_string(), "reuse_iterations": s.reuse_iterations, "m_cap": s.m_cap,
        "shading": s.shading.name(),
        "time_budget_s": s.time_budget.map(|d| d.as_secs_f64()),
    })
}

fn render(args: RenderArgs) -> Result<()> {
    let mut settings = RenderSettings {
        width: args.width,
        height: args.height,
        spp: args.spp,
        seed: args.seed,
        ..Default::default()
    };
    args.estimator.apply(&mut settings);
    if let Some(t) = args.time_budget {
        anyhow::ensure!(
            t.is_finite() && t > 0.0,
            "--time-budget must be a positive number of seconds"
        );
        settings.time_budget = Some(Duration::from_secs_f64(t));
    }
    settings.validate()?;

    let t0 = Instant::now();
    let scene = load_scene(args.scene.as_deref())?;
    let lights = LightTable::build(&scene);
    let load_s = t0.elapsed().as_secs_f64();

    let ctx = Arc::new(GpuContext::new()?);
    let t1 = Instant::now();
    let mut renderer = Renderer::new(ctx.clone(), &scene, &lights)?;
    let setup_s = t1.elapsed().as_secs_f64();

    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(settings.spp as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} iterations {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    });
    let out = renderer.render(&settings, &mut |n| {
        if let Some(b) = &bar {
            b.set_position(n as u64);
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }

    let t2 = Instant::now();
    output::write_exr(&args.output, &out, args.aovs)?;
    if let Some(png) = &args.png {
        output::write_png(png, &out)?;
    }
    let write_s = t2.elapsed().as_secs_f64();
    eprintln!(
        "rendered {} iterations of {}x{} with {} in {:.2} s on {} -> {}",
        out.iterations,
        out.width,
        out.height,
        settings.method.name(),
        out.render_seconds,
        ctx.adapter_info.name,
        args.output.display()
    );
    if let Some(path) = &args.stats_json {
        let stats = json!({
            "iterations": out.iterations,
            "seconds": {
                "load": load_s,
                "bvh_build": renderer.scene.bvh_build_seconds,
                "gpu_setup": setup_s,
                "render": out.render_seconds,
                "write": write_s,
            },
            "gpu_ms_per_pass": out.gpu_ms,
            "adapter": ctx.adapter_description(),
            "triangles": renderer.scene.triangle_count,
            "lights": renderer.scene.light_count,
            "scene": args.scene.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| "bundled cornell-box".into()),
            "output": args.output.display().to_string(),
            "settings": settings_json(&settings),
        });
        output::write_atomically(path, |w| {
            serde_json::to_writer_pretty(&mut *w, &stats)?;
            Ok(())
        })?;
    }
    Ok(())
}

fn experiments(args: ExperimentsArgs) -> Result<()> {
    let max = restir_math::experiments::MAX_RUNS;
    anyhow::ensure!(
        (2..=max).contains(&args.runs),
        "--runs must be between 2 and {max} (got {})",
        args.runs
    );
    let report = restir_math::experiments::run_all(args.runs, args.seed);
    if args.json {
        println!("{}", report.to_json()?);
    } else {
        print!("{report}");
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for p in crate::plots::write_histograms(&report, dir)? {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => render(args),
        Command::Compare(args) => crate::compare::run(args),
        Command::Experiments(args) => experiments(args),
        Command::GenerateAssets { dir } => {
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
            for p in restir_scene::generate::write_bundled_assets(&dir)? {
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
    }
}
