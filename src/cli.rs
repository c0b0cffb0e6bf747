//! The `restir` command line: the parser and the dispatch to each subcommand.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

pub use crate::scene::{load_scene, DEFAULT_SCENE};
use crate::{
    args::{ExperimentsArgs, RenderArgs},
    lab::compare::CompareArgs,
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
    /// The options of `render` given on the command line, not left at their defaults (filled
    /// by [`Cli::parse_given`]; empty otherwise).
    #[arg(skip)]
    pub given: crate::applicability::Given,
}

impl Cli {
    /// [`Parser::parse`] of the process's arguments, recording which options were given.
    pub fn parse_given() -> Cli {
        let matches = Cli::command().get_matches();
        let mut cli = Cli::from_arg_matches(&matches)
            .unwrap_or_else(|e| e.format(&mut Cli::command()).exit());
        if let Some(render) = matches.subcommand_matches("render") {
            cli.given = crate::applicability::Given::from_matches(render);
        }
        cli
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a glTF scene (.gltf or .glb) to a linear EXR.
    Render(RenderArgs),
    /// Compare the estimators against a high-spp nee reference, at equal spp and equal time:
    /// relMSE, its ratio to nee, mean-luminance ratio, wall and GPU time per pass.
    Compare(CompareArgs),
    /// Ray throughput (Mrays/s) of the GPU traversals (BVH2, CWBVH, hardware ray queries
    /// where the device has them) and obvhs' CPU traversal on the same primary, shadow and
    /// incoherent rays.
    BenchRays(crate::bench_rays::BenchRaysArgs),
    /// Equal-time relMSE of the estimators against Mitsuba 3 `direct` at 256 spp (its render
    /// time is every method's budget), per scene of a set, against a cached converged
    /// Mitsuba reference.
    BenchEqualTime(crate::lab::bench_equal_time::BenchEqualTimeArgs),
    /// Per-frame relMSE of the estimators on a camera move at equal time per frame, against
    /// cached per-frame nee references: reuse across frames against ris and nee.
    BenchAnimation(crate::lab::bench_animation::BenchAnimationArgs),
    /// Merge region EXRs (`render --region` / `--tile`) into the full image, losslessly,
    /// after checking that they are parts of one render that together cover it exactly.
    Merge(crate::merge::MergeArgs),
    /// Print the founding document's 1-D RIS experiments (tables 1-3).
    Experiments(ExperimentsArgs),
    /// Write the bundled scenes (Cornell boxes, many-lights stage, city) to a folder.
    GenerateAssets {
        /// Destination folder.
        #[arg(default_value = "assets")]
        dir: PathBuf,
    },
    /// Write a randomized test scene (glTF with an embedded buffer; exactly Lambertian, so
    /// that scripts/mitsuba_reference.py converts it exactly): city (lit windows and shop
    /// fronts, street lamps), room (emitters close to slab walls, floor and ceiling) or mixed
    /// (alcoves with emitter gadgets), drawn from the seed.
    GenerateTestScene {
        /// city, room or mixed.
        kind: restir_lab::scenes::TestSceneKind,
        /// The same seed gives the same file.
        seed: u64,
        /// The .gltf to write.
        #[arg(short, long)]
        output: PathBuf,
        /// A city of about this many emissive quads (1000 to 1,000,000; within a few
        /// percent), its layout drawn from the seed: a denser window style and as many
        /// blocks as it needs. Not the same city as the seed's without it.
        #[arg(long)]
        emitters: Option<usize>,
    },
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => match args.animation.frames {
            Some(frames) => crate::frames::run(&args, frames, &cli.given),
            None => crate::render::run(args, &cli.given),
        },
        Command::Compare(args) => crate::lab::compare::run(args),
        Command::Experiments(args) => crate::lab::experiments::run(args),
        Command::BenchRays(args) => crate::bench_rays::run(args),
        Command::BenchEqualTime(args) => crate::lab::bench_equal_time::run(args),
        Command::BenchAnimation(args) => crate::lab::bench_animation::run(args),
        Command::Merge(args) => crate::merge::run(args),
        Command::GenerateAssets { dir } => {
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
            for p in restir_scene::generate::write_bundled_assets(&dir)? {
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::GenerateTestScene {
            kind,
            seed,
            output,
            emitters,
        } => {
            let gltf = generated_scene(kind, seed, emitters)?.to_gltf_embedded();
            crate::output::write_atomically(&output, |w| {
                std::io::Write::write_all(w, gltf.as_bytes()).map_err(Into::into)
            })?;
            let density = emitters.map_or(String::new(), |n| format!(", ~{n} emitters"));
            eprintln!("wrote {} ({kind}, seed {seed}{density})", output.display());
            Ok(())
        }
    }
}

/// The randomized test scene of `kind` and `seed`; with `emitters`, a city of about that
/// many emissive quads (an error for the other kinds, or outside the generator's range).
pub fn generated_scene(
    kind: restir_lab::scenes::TestSceneKind,
    seed: u64,
    emitters: Option<usize>,
) -> Result<restir_scene::generate::GltfBuilder> {
    use restir_lab::scenes::{test_city, test_scene, TestSceneKind};
    match (kind, emitters) {
        (_, None) => Ok(test_scene(kind, seed)),
        (TestSceneKind::City, Some(n)) => Ok(test_city(seed, n)?),
        (_, Some(_)) => anyhow::bail!("--emitters is for city scenes only, not {kind}"),
    }
}

/// Mesa's Vulkan drivers (through the Wayland client library they probe for a display) print
/// "XDG_RUNTIME_DIR is invalid or not set in the environment" on machines without a login
/// session (containers, CI, a fresh VM). When the variable is unset, empty, relative or not
/// a directory, this points it at a new private (mode 0700) folder under the temporary
/// directory, named after the process id, and returns that folder so that `main` can remove
/// it at exit. It sets an environment variable, so call it first, before any thread starts
/// (and before the wgpu instance is created).
pub fn ensure_xdg_runtime_dir() -> Option<PathBuf> {
    let current = std::env::var_os("XDG_RUNTIME_DIR").map(PathBuf::from);
    if current.is_some_and(|dir| dir.is_absolute() && dir.is_dir()) {
        return None;
    }
    let base = std::path::absolute(std::env::temp_dir()).ok()?;
    let pid = std::process::id();
    for attempt in 0..16 {
        let name = match attempt {
            0 => format!("restir-runtime-{pid}"),
            n => format!("restir-runtime-{pid}-{n}"),
        };
        let dir = base.join(name);
        // `create` (not `create_all`) fails on anything already there, a symlink included,
        // so the folder is always a new one of ours.
        let mut builder = std::fs::DirBuilder::new();
        #[cfg(unix)]
        std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
        match builder.create(&dir) {
            Ok(()) => {
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    let private = std::fs::Permissions::from_mode(0o700);
                    if std::fs::set_permissions(&dir, private).is_err() {
                        let _ = std::fs::remove_dir(&dir);
                        return None;
                    }
                }
                std::env::set_var("XDG_RUNTIME_DIR", &dir);
                return Some(dir);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(_) => return None,
        }
    }
    None
}
