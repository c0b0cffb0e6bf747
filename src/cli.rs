//! The `restir` command line: the parser and the dispatch to each subcommand.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

pub use crate::scene::{load_scene, DEFAULT_SCENE};
use crate::{
    args::{ExperimentsArgs, RenderArgs},
    compare::CompareArgs,
};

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
    Compare(CompareArgs),
    /// Ray throughput (Mrays/s) of the GPU traversals (BVH2, CWBVH) and obvhs' CPU
    /// traversal on the same primary, shadow and incoherent rays.
    BenchRays(crate::bench_rays::BenchRaysArgs),
    /// Print the founding document's 1-D RIS experiments (tables 1-3).
    Experiments(ExperimentsArgs),
    /// Write the bundled scenes (Cornell boxes, many-lights stage, city) to a folder.
    GenerateAssets {
        /// Destination folder.
        #[arg(default_value = "assets")]
        dir: PathBuf,
    },
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => crate::render::run(args),
        Command::Compare(args) => crate::compare::run(args),
        Command::Experiments(args) => crate::experiments::run(args),
        Command::BenchRays(args) => crate::bench_rays::run(args),
        Command::GenerateAssets { dir } => {
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
            for p in restir_scene::generate::write_bundled_assets(&dir)? {
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
    }
}
