//! `restir bench-equal-time`: the estimators against Mitsuba 3 at equal wall time.
//!
//! For each scene of a set:
//! 1. Mitsuba 3's `direct` integrator (one emitter and one BSDF sample per sample, MIS) renders
//!    `--mitsuba-spp` (256) samples per pixel through `scripts/mitsuba_reference.py`, the
//!    converter of the correctness tests, in one pass. Its wall time T is the script's
//!    `seconds.render`: the `mi.render` call alone, without Python's start, the glTF
//!    conversion, Mitsuba's scene build (`mi.load_dict`, its BVH included) or the EXR write.
//! 2. The converged reference: the same integrator at `--reference-spp` (4096) in
//!    `--reference-passes` (16) independent passes, with another seed, cached under
//!    `--cache` by scene contents, size, spp, passes and seed (a rerun reads it back). Its
//!    per-pixel standard error (the passes' spread) gives its noise floor: the relMSE its own
//!    noise adds to every relMSE against it (`compare::reference_noise_floor`), printed beside
//!    the table and subtracted in the JSON's `rel_mse_corrected`.
//! 3. Each method (`restir render` arguments, `--method NAME='ARGS'`) renders in this process
//!    with `--time-budget T`, after a warm-up that compiles its pipelines (lavapipe compiles at
//!    the first dispatch); like Mitsuba's T, its time excludes the scene load and the BVH
//!    build.
//!
//! relMSE is `compare::rel_mse`, the mean over pixels and RGB of (a - b)^2 / (b^2 + 0.01).

pub(crate) mod methods;
pub(crate) mod mitsuba;
mod report;

use std::{path::PathBuf, sync::Arc, time::Duration};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use restir_gpu::GpuContext;

pub use methods::{default_methods, render_accepts, MethodArg};
pub use mitsuba::{Mitsuba, MitsubaImage, MitsubaSettings};
pub use report::{MethodResult, Report, SceneResult};

use crate::compare::metrics::{luminance_ratio, rel_mse};

/// Seeds of the generated cities of the scene sets: (seed, emitters). `--set tuning` is what
/// the estimators' defaults may be tuned on. `--set held-out` is for reporting only: its
/// seeds must never be used for tuning (nor be moved into the tuning set), or the held-out
/// figures stop meaning anything.
pub const TUNING_CITIES: [(u64, usize); 2] = [(11, 10_000), (12, 100_000)];
/// The held-out set's cities (see [`TUNING_CITIES`]).
pub const HELD_OUT_CITIES: [(u64, usize); 2] = [(90_001, 10_000), (90_002, 100_000)];

/// Mitsuba's seed for the timed render; the reference uses this plus [`REFERENCE_SEED_OFFSET`]
/// (the script's pass seeds, seed * 1000003 + i, then never meet).
const REFERENCE_SEED_OFFSET: u32 = 1000;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SceneSet {
    /// The bundled 400-light stage, and the held-out 10k- and 100k-emitter cities.
    HeldOut,
    /// The bundled stage and street city, and the tuning 10k- and 100k-emitter cities.
    Tuning,
}

#[derive(Args, Debug)]
pub struct BenchEqualTimeArgs {
    /// The scenes: held-out (for reporting; its city seeds are never tuned on) or tuning.
    #[arg(long, value_enum, default_value_t = SceneSet::HeldOut)]
    pub set: SceneSet,
    /// Bench these scene files instead of a set (repeatable; exactly Lambertian, as the
    /// Mitsuba converter requires).
    #[arg(long = "scene", value_name = "FILE")]
    pub scenes: Vec<PathBuf>,
    #[arg(long, default_value_t = 256)]
    pub width: u32,
    #[arg(long, default_value_t = 256)]
    pub height: u32,
    /// Mitsuba's samples per pixel; their render time is every method's budget.
    #[arg(long, default_value_t = 256)]
    pub mitsuba_spp: u32,
    /// Samples per pixel of the Mitsuba reference.
    #[arg(long, default_value_t = 4096)]
    pub reference_spp: u32,
    /// Independent passes of the reference (its standard error; at least 2, dividing
    /// --reference-spp).
    #[arg(long, default_value_t = 16)]
    pub reference_passes: u32,
    /// Where the references and generated scenes are kept between runs.
    #[arg(long, default_value = "target/bench-equal-time")]
    pub cache: PathBuf,
    /// A method to render, NAME='RESTIR RENDER ARGS' (repeatable; replaces the default list:
    /// nee, ris and restir with their defaults, nee with --light-sampler power and restir
    /// with --candidates 8 --bsdf-candidates 0, its previous defaults). The bench gives the size, seed and time budget; a method's own --spp
    /// caps its iterations.
    #[arg(long = "method", value_name = "NAME=ARGS")]
    pub methods: Vec<MethodArg>,
    /// The most iterations of a method's equal-time render.
    #[arg(long, default_value_t = 1 << 20)]
    pub max_spp: u32,
    /// Seed of the renders (Mitsuba's and restir's; the reference uses seed + 1000).
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Only render (and cache) the references, then stop: the long untimed part, e.g. while
    /// the machine is busy, before a timed run on a quiet one.
    #[arg(long)]
    pub references_only: bool,
    /// Also write the results as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// The Python with Mitsuba 3 (scripts/ensure-mitsuba.sh).
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// The glTF -> Mitsuba converter and renderer.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/mitsuba_reference.py"))]
    pub mitsuba_script: PathBuf,
}

/// A scene of the bench: its column name and file.
#[derive(Clone, Debug)]
pub struct BenchScene {
    pub name: String,
    pub path: PathBuf,
}

impl BenchEqualTimeArgs {
    /// The scenes to bench: the files given, or the set's (its cities generated into the
    /// cache, once).
    pub fn scenes(&self) -> Result<Vec<BenchScene>> {
        if !self.scenes.is_empty() {
            return Ok(self
                .scenes
                .iter()
                .map(|p| BenchScene {
                    name: p
                        .file_stem()
                        .map_or("scene".into(), |s| s.to_string_lossy().into_owned()),
                    path: p.clone(),
                })
                .collect());
        }
        let asset = |name: &str, file: &str| BenchScene {
            name: name.into(),
            path: PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("assets")
                .join(file),
        };
        let mut scenes = vec![asset("stage-400", "many-lights.gltf")];
        let cities = match self.set {
            SceneSet::HeldOut => HELD_OUT_CITIES,
            SceneSet::Tuning => {
                scenes.push(asset("street-city", "city.gltf"));
                TUNING_CITIES
            }
        };
        for (seed, n) in cities {
            scenes.push(self.city(seed, n)?);
        }
        Ok(scenes)
    }

    /// The city of `seed` with about `n` emitters, written to the cache unless there.
    fn city(&self, seed: u64, n: usize) -> Result<BenchScene> {
        let label = format!("city-{}k-s{seed}", n / 1000);
        let path = self.cache.join("scenes").join(format!("{label}.gltf"));
        if !path.exists() {
            let gltf = restir_scene::generate::test_city(seed, n)?.to_gltf_embedded();
            std::fs::create_dir_all(path.parent().expect("a folder"))?;
            crate::output::write_atomically(&path, |w| {
                std::io::Write::write_all(w, gltf.as_bytes()).map_err(Into::into)
            })?;
        }
        Ok(BenchScene { name: label, path })
    }

    fn check(&self) -> Result<()> {
        anyhow::ensure!(
            self.width >= 1 && self.height >= 1,
            "--width and --height must be at least 1"
        );
        anyhow::ensure!(self.mitsuba_spp >= 1, "--mitsuba-spp must be at least 1");
        anyhow::ensure!(
            self.reference_passes >= 2 && self.reference_spp.is_multiple_of(self.reference_passes),
            "--reference-passes must be at least 2 and divide --reference-spp"
        );
        anyhow::ensure!(self.max_spp >= 1, "--max-spp must be at least 1");
        let mut names: Vec<&str> = self.methods.iter().map(|m| m.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            anyhow::bail!("two methods are named {}", w[0]);
        }
        Ok(())
    }
}

/// Runs the bench: every scene, Mitsuba first, then every method at its time.
pub fn bench(args: &BenchEqualTimeArgs) -> Result<Report> {
    args.check()?;
    let methods = if args.methods.is_empty() {
        default_methods()
    } else {
        args.methods.clone()
    };
    let common = methods::Common {
        width: args.width,
        height: args.height,
        seed: args.seed,
        max_spp: args.max_spp,
    };
    // Every method's arguments checked before anything renders.
    for m in &methods {
        methods::Prepared::new(m, common, Duration::from_secs(1))?;
    }
    let tool = Mitsuba {
        python: args.python.clone(),
        script: args.mitsuba_script.clone(),
    };
    let timed = MitsubaSettings {
        width: args.width,
        height: args.height,
        spp: args.mitsuba_spp,
        passes: 1,
        seed: args.seed,
    };
    let reference_settings = MitsubaSettings {
        spp: args.reference_spp,
        passes: args.reference_passes,
        seed: args.seed + REFERENCE_SEED_OFFSET,
        ..timed
    };
    // Every reference first (the long, untimed part, cached), so that the timed renders
    // after it run back to back.
    let mut references = Vec::new();
    for scene in args.scenes()? {
        let (reference, reference_path, cached) = tool
            .reference(&scene.path, reference_settings, &args.cache)
            .with_context(|| format!("the reference of {}", scene.name))?;
        eprintln!(
            "{}: reference {} spp{} (noise floor {:.3e}) {}",
            scene.name,
            args.reference_spp,
            if cached { ", cached" } else { "" },
            reference.noise_floor().unwrap_or(f64::NAN),
            reference_path.display()
        );
        references.push((scene, reference, reference_path, cached));
    }
    let ctx = Arc::new(GpuContext::new()?);
    let mut scenes = Vec::new();
    if args.references_only {
        return Ok(Report {
            width: args.width,
            height: args.height,
            mitsuba_spp: args.mitsuba_spp,
            adapter: ctx.adapter_description(),
            scenes,
        });
    }
    for (scene, reference, reference_path, cached) in references {
        eprintln!("{}: {}", scene.name, scene.path.display());
        let floor = reference.noise_floor().unwrap_or(f64::NAN);
        let stem = args.cache.join("runs").join(format!(
            "{}-mitsuba-{}spp-{}x{}",
            scene.name, args.mitsuba_spp, args.width, args.height
        ));
        let m = tool.render(&scene.path, timed, &stem)?;
        let t = m.render_s;
        eprintln!(
            "  mitsuba direct {} spp: {t:.3} s (conversion and scene build {:.2} s)",
            args.mitsuba_spp, m.convert_s
        );
        let budget = Duration::from_secs_f64(t);
        let prepared: Vec<methods::Prepared> = methods
            .iter()
            .map(|m| methods::Prepared::new(m, common, budget))
            .collect::<Result<_>>()?;
        let mut renderers = methods::SceneRenderers::load(ctx.clone(), &scene.path)?;
        renderers.warm_up(&prepared)?;
        let mut rows = vec![MethodResult {
            name: format!("mitsuba-direct-{}spp", args.mitsuba_spp),
            args: format!("mitsuba direct, {} spp", args.mitsuba_spp),
            iterations: args.mitsuba_spp,
            wall_s: t,
            rel_mse: rel_mse(&m.mean, &reference.mean),
            rel_mse_corrected: rel_mse(&m.mean, &reference.mean) - floor,
            luminance_ratio: luminance_ratio(&m.mean, &reference.mean),
        }];
        for p in &prepared {
            let out = renderers.render(p)?;
            let e = rel_mse(&out.mean, &reference.mean);
            eprintln!(
                "  {}: {} iterations in {:.3} s, relMSE {e:.4e}",
                p.method.name, out.iterations, out.render_seconds
            );
            rows.push(MethodResult {
                name: p.method.name.clone(),
                args: p.method.args.join(" "),
                iterations: out.iterations,
                wall_s: out.render_seconds,
                rel_mse: e,
                rel_mse_corrected: e - floor,
                luminance_ratio: luminance_ratio(&out.mean, &reference.mean),
            });
        }
        scenes.push(SceneResult {
            name: scene.name,
            path: scene.path.display().to_string(),
            mitsuba_seconds: t,
            mitsuba_convert_seconds: m.convert_s,
            reference: report::ReferenceInfo {
                settings: reference_settings,
                path: reference_path.display().to_string(),
                cached,
                noise_floor: floor,
                render_s: reference.render_s,
            },
            methods: rows,
        });
    }
    Ok(Report {
        width: args.width,
        height: args.height,
        mitsuba_spp: args.mitsuba_spp,
        adapter: ctx.adapter_description(),
        scenes,
    })
}

/// The subcommand: the table on stdout, and the JSON.
pub fn run(args: BenchEqualTimeArgs) -> Result<()> {
    let report = bench(&args)?;
    if args.references_only {
        return Ok(());
    }
    crate::output::print_report(&report.markdown(), args.json.as_deref(), &report)
}
