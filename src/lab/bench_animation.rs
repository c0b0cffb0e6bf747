//! `restir bench-animation`: the command line over the lab's bench
//! ([`restir_lab::bench_animation`]: the estimators on a camera move, at equal time per
//! frame).

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use restir_lab::bench_animation::{bench, AnimationBench};
use restir_lab::bench_equal_time::MethodArg;

#[derive(Args, Debug)]
pub struct BenchAnimationArgs {
    /// The scenes (repeatable; default: the bundled street city and 400-light stage).
    #[arg(long = "scene", value_name = "FILE")]
    pub scenes: Vec<PathBuf>,
    #[arg(long, default_value_t = 256)]
    pub width: u32,
    #[arg(long, default_value_t = 256)]
    pub height: u32,
    /// Frames of the camera move (0 to N - 1).
    #[arg(long, default_value_t = 61)]
    pub frames: u32,
    /// The camera's turn over the whole move, in degrees about its own vertical axis.
    #[arg(long, default_value_t = 10.0)]
    pub degrees: f32,
    /// How far the camera moves forward over the whole move, in scene bounding radii.
    #[arg(long, default_value_t = 0.15)]
    pub dolly: f32,
    /// Wall seconds each method renders each frame for.
    #[arg(long, default_value_t = 0.15)]
    pub frame_seconds: f64,
    /// The first frame scored: the frames before it let the history build up.
    #[arg(long, default_value_t = 10)]
    pub first_scored: u32,
    /// Score every this many frames from --first-scored (each needs a reference).
    #[arg(long, default_value_t = 10)]
    pub score_every: u32,
    /// Samples per pixel of each scored frame's nee reference.
    #[arg(long, default_value_t = 1024)]
    pub reference_spp: u32,
    /// Where the references are kept between runs.
    #[arg(long, default_value = "target/bench-animation")]
    pub cache: PathBuf,
    /// A method, NAME='RESTIR RENDER ARGS' (repeatable; replaces the default list: nee, ris,
    /// restir without and with reuse across frames, and the latter with --visibility reuse
    /// --shading inputs). The bench gives the size, seed and time budget.
    #[arg(long = "method", value_name = "NAME=ARGS")]
    pub methods: Vec<MethodArg>,
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Only render (and cache) the references, then stop.
    #[arg(long)]
    pub references_only: bool,
    /// Also write the figures (every scored frame's) as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

impl BenchAnimationArgs {
    /// The lab's bench of these arguments: the scenes given, or the bundled street city and
    /// 400-light stage.
    pub fn bench(&self) -> AnimationBench {
        let scenes = if self.scenes.is_empty() {
            let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
            vec![assets.join("city.gltf"), assets.join("many-lights.gltf")]
        } else {
            self.scenes.clone()
        };
        AnimationBench {
            scenes,
            width: self.width,
            height: self.height,
            frames: self.frames,
            degrees: self.degrees,
            dolly: self.dolly,
            frame_seconds: self.frame_seconds,
            first_scored: self.first_scored,
            score_every: self.score_every,
            reference_spp: self.reference_spp,
            cache: self.cache.clone(),
            methods: self.methods.clone(),
            seed: self.seed,
            references_only: self.references_only,
        }
    }
}

/// The subcommand: the table on stdout, and the JSON.
pub fn run(args: BenchAnimationArgs) -> Result<()> {
    let report = bench(&args.bench(), &crate::lab::bench_equal_time::prepare)?;
    if args.references_only {
        return Ok(());
    }
    crate::output::print_report(&report.markdown(), args.json.as_deref(), &report)
}
