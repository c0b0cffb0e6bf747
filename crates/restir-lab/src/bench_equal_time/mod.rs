//! The estimators against Mitsuba 3 at equal wall time (`restir bench-equal-time`, whose
//! command line is the CLI's).
//!
//! For each scene of a set:
//! 1. Mitsuba 3's `direct` integrator (one emitter and one BSDF sample per sample, MIS) renders
//!    `--mitsuba-spp` (256) samples per pixel through `scripts/mitsuba_reference.py`, the
//!    converter of the correctness tests, in one pass, once in each of its variants
//!    `--mitsuba-variant` (`llvm_ad_rgb`, then `scalar_rgb`). Each one's time is the script's
//!    `seconds.render`: the `mi.render` call alone, without Python's start, the glTF
//!    conversion, Mitsuba's scene build (`mi.load_dict`, its BVH included) or the EXR write;
//!    for `llvm_ad_rgb` it includes Dr.Jit's tracing and, unless its kernel cache (~/.drjit)
//!    has the kernel, its compile. T is the fastest time of those that rendered
//!    ([`variants::choose_variant`]), and that variant's image is the Mitsuba row; a variant
//!    that failed (llvm_ad_rgb without a usable libLLVM) is reported, not fatal.
//! 2. The converged reference: the same integrator at `--reference-spp` (4096) in
//!    `--reference-passes` (16) independent passes, with another seed, cached under
//!    `--cache` by the scene's contents, the script and the render settings
//!    ([`crate::mitsuba`]; a rerun reads it back). Its per-pixel standard error (the passes'
//!    spread) gives its noise floor: the relMSE its own noise adds to every relMSE against it
//!    (`compare::reference_noise_floor`), printed beside the table and subtracted in the
//!    JSON's `rel_mse_corrected`.
//! 3. Each method (`restir render` arguments, `--method NAME='ARGS'`, made settings by the
//!    caller's [`Prepare`]) renders in this process with `--time-budget T`, after a warm-up
//!    that compiles its pipelines (lavapipe compiles at the first dispatch); like Mitsuba's T,
//!    its time excludes the scene load and the BVH build. Its GPU milliseconds per pass
//!    (timestamp queries, `RenderOutput::gpu_ms`, as `restir render --stats-json` reports
//!    them) are reported per iteration beside its relMSE.
//!
//! relMSE is `compare::rel_mse`, the mean over pixels and RGB of (a - b)^2 / (b^2 + 0.01).

pub mod methods;
mod report;
pub mod variants;

use std::{path::PathBuf, sync::Arc, time::Duration};

use anyhow::{Context, Result};
use restir_gpu::GpuContext;

pub use methods::{default_methods, Common, MethodArg, Prepare, Prepared, SceneRenderers};
pub use report::{MethodResult, ReferenceInfo, Report, SceneResult, VariantTiming};
pub use variants::{choose_variant, failure_summary, VariantOutcome, DEFAULT_VARIANTS};

use crate::compare::metrics::{luminance_ratio, rel_mse};
use crate::mitsuba::{Mitsuba, MitsubaImage, MitsubaSettings};

/// Seeds of the generated cities of the scene sets: (seed, emitters). `--set tuning` is what
/// the estimators' defaults may be tuned on. `--set held-out` is for reporting only: its
/// seeds must never be used for tuning (nor be moved into the tuning set), or the held-out
/// figures stop meaning anything.
pub const TUNING_CITIES: [(u64, usize); 2] = [(11, 10_000), (12, 100_000)];
/// The held-out set's cities (see [`TUNING_CITIES`]).
pub const HELD_OUT_CITIES: [(u64, usize); 2] = [(90_001, 10_000), (90_002, 100_000)];

/// Mitsuba's seed for the timed render; the reference uses this plus [`REFERENCE_SEED_OFFSET`]
/// (the script's pass seeds, seed * 1000003 + i, then never meet).
pub const REFERENCE_SEED_OFFSET: u32 = 1000;

/// A set of scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneSet {
    /// The bundled 400-light stage, and the held-out 10k- and 100k-emitter cities.
    HeldOut,
    /// The bundled stage and street city, and the tuning 10k- and 100k-emitter cities.
    Tuning,
}

/// Which scenes to bench.
#[derive(Clone, Debug)]
pub enum Scenes {
    /// These files (exactly Lambertian, as the Mitsuba converter requires).
    Files(Vec<PathBuf>),
    /// A set: the bundled scenes of the folder `assets`, and its cities generated into the
    /// cache (once).
    Set { set: SceneSet, assets: PathBuf },
}

/// What the bench renders, and how (the CLI's `restir bench-equal-time` arguments, checked).
#[derive(Clone, Debug)]
pub struct EqualTimeBench {
    pub scenes: Scenes,
    pub width: u32,
    pub height: u32,
    /// Mitsuba's samples per pixel; their render time is every method's budget.
    pub mitsuba_spp: u32,
    /// Samples per pixel of the Mitsuba reference.
    pub reference_spp: u32,
    /// Independent passes of the reference (its standard error; at least 2).
    pub reference_passes: u32,
    /// Where the references (under `references/`), generated scenes (`scenes/`) and timed
    /// Mitsuba runs (`runs/`) are kept.
    pub cache: PathBuf,
    /// The methods; empty: [`default_methods`].
    pub methods: Vec<MethodArg>,
    /// The most iterations of a method's equal-time render.
    pub max_spp: u32,
    /// Seed of the renders (Mitsuba's and restir's; the reference uses seed +
    /// [`REFERENCE_SEED_OFFSET`]).
    pub seed: u32,
    /// Only render (and cache) the references, then stop.
    pub references_only: bool,
    /// The converter; its variant renders the reference (None: the script's, scalar_rgb).
    pub mitsuba: Mitsuba,
    /// The variants whose fastest time is T; empty: [`DEFAULT_VARIANTS`].
    pub mitsuba_variants: Vec<String>,
}

/// A scene of the bench: its column name and file.
#[derive(Clone, Debug)]
pub struct BenchScene {
    pub name: String,
    pub path: PathBuf,
}

impl EqualTimeBench {
    /// The scenes to bench: the files given, or the set's (its cities generated into the
    /// cache, once).
    pub fn scenes(&self) -> Result<Vec<BenchScene>> {
        let (set, assets) = match &self.scenes {
            Scenes::Files(files) => {
                return Ok(files
                    .iter()
                    .map(|p| BenchScene {
                        name: crate::files::stem(p),
                        path: p.clone(),
                    })
                    .collect())
            }
            Scenes::Set { set, assets } => (*set, assets),
        };
        let asset = |name: &str, file: &str| BenchScene {
            name: name.into(),
            path: assets.join(file),
        };
        let mut scenes = vec![asset("stage-400", "many-lights.gltf")];
        let cities = match set {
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
            let gltf = crate::scenes::test_city(seed, n)?.to_gltf_embedded();
            std::fs::create_dir_all(path.parent().expect("a folder"))?;
            crate::files::write_text(&path, &gltf)?;
        }
        Ok(BenchScene { name: label, path })
    }
}

/// Runs the bench: every scene, Mitsuba first, then every method at its time.
/// `prepare` makes each method's settings from its arguments (for the bench's image and a
/// time budget); every method is prepared once before anything renders, so that a bad one
/// fails first.
pub fn bench(args: &EqualTimeBench, prepare: &Prepare) -> Result<Report> {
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
        prepare(m, common, Duration::from_secs(1))?;
    }
    let tool = &args.mitsuba;
    let timed = MitsubaSettings::direct(args.width, args.height, args.mitsuba_spp, 1, args.seed);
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
            .cached(
                &scene.path,
                reference_settings,
                &args.cache.join("references"),
            )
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
        let (m, timings) = time_variants(args, &scene, timed, &reference)?;
        let t = m.render_s;
        let budget = Duration::from_secs_f64(t);
        let prepared: Vec<Prepared> = methods
            .iter()
            .map(|m| prepare(m, common, budget))
            .collect::<Result<_>>()?;
        let mut renderers = SceneRenderers::load(ctx.clone(), &scene.path)?;
        renderers.warm_up(&prepared)?;
        let mut rows = vec![MethodResult {
            name: format!("mitsuba-direct-{}spp", args.mitsuba_spp),
            args: format!("mitsuba direct, {} spp, {}", args.mitsuba_spp, m.variant),
            iterations: args.mitsuba_spp,
            wall_s: t,
            rel_mse: rel_mse(&m.mean, &reference.mean),
            rel_mse_corrected: rel_mse(&m.mean, &reference.mean) - floor,
            luminance_ratio: luminance_ratio(&m.mean, &reference.mean),
            gpu_ms_per_iteration: None,
            gpu_ms_per_pass_per_iteration: Default::default(),
            gpu_ms_per_pass_total: Default::default(),
        }];
        for p in &prepared {
            let out = renderers.render(p)?;
            let e = rel_mse(&out.mean, &reference.mean);
            let row = MethodResult {
                name: p.method.name.clone(),
                args: p.method.args.join(" "),
                iterations: out.iterations,
                wall_s: out.render_seconds,
                rel_mse: e,
                rel_mse_corrected: e - floor,
                luminance_ratio: luminance_ratio(&out.mean, &reference.mean),
                gpu_ms_per_iteration: None,
                gpu_ms_per_pass_per_iteration: Default::default(),
                gpu_ms_per_pass_total: Default::default(),
            }
            .with_gpu_ms(&out.gpu_ms, out.iterations);
            eprintln!(
                "  {}: {} iterations in {:.3} s ({} GPU ms/iteration), relMSE {e:.4e}",
                p.method.name,
                out.iterations,
                out.render_seconds,
                row.gpu_ms_per_iteration
                    .map_or("no".into(), |ms| format!("{ms:.2}")),
            );
            rows.push(row);
        }
        scenes.push(SceneResult {
            name: scene.name,
            path: scene.path.display().to_string(),
            mitsuba_seconds: t,
            mitsuba_variant: m.variant.clone(),
            mitsuba_variants: timings,
            mitsuba_convert_seconds: m.convert_s,
            reference: ReferenceInfo {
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

/// Mitsuba's timed render of `scene` at `timed` in each of the bench's variants, in order:
/// the image of the fastest that rendered (T's), and every variant's timing. A variant that
/// fails is said in the log and the timings; only none rendering is an error.
fn time_variants(
    args: &EqualTimeBench,
    scene: &BenchScene,
    timed: MitsubaSettings,
    reference: &MitsubaImage,
) -> Result<(MitsubaImage, Vec<VariantTiming>)> {
    let variants: Vec<String> = if args.mitsuba_variants.is_empty() {
        DEFAULT_VARIANTS.iter().map(|v| v.to_string()).collect()
    } else {
        args.mitsuba_variants.clone()
    };
    let mut images = Vec::new();
    let mut outcomes = Vec::new();
    for v in &variants {
        let stem = args.cache.join("runs").join(format!(
            "{}-mitsuba-{v}-{}spp-{}x{}",
            scene.name, args.mitsuba_spp, args.width, args.height
        ));
        let result = args
            .mitsuba
            .with_variant(v)
            .render(&scene.path, timed, &stem);
        let render_s = match &result {
            Ok(m) => {
                eprintln!(
                    "  mitsuba direct {} spp, {v}: {:.3} s (conversion and scene build {:.2} s)",
                    args.mitsuba_spp, m.render_s, m.convert_s
                );
                Ok(m.render_s)
            }
            Err(e) => {
                let why = failure_summary(&format!("{e:#}"));
                eprintln!(
                    "  mitsuba direct {} spp, {v}: FAILED: {why}",
                    args.mitsuba_spp
                );
                Err(why)
            }
        };
        outcomes.push(VariantOutcome {
            variant: v.clone(),
            render_s,
        });
        images.push(result.ok());
    }
    let chosen = choose_variant(&outcomes).map_err(|e| anyhow::anyhow!("{}: {e}", scene.name))?;
    let timings = outcomes
        .iter()
        .zip(&images)
        .enumerate()
        .map(|(i, (o, image))| VariantTiming {
            variant: o.variant.clone(),
            render_s: o.time(),
            convert_s: image.as_ref().map(|m| m.convert_s),
            rel_mse: image.as_ref().map(|m| rel_mse(&m.mean, &reference.mean)),
            error: o.failure(),
            used: i == chosen,
        })
        .collect();
    for o in outcomes.iter().filter(|o| o.failure().is_some()) {
        eprintln!(
            "  {}: Mitsuba's {} failed, so T is {}'s time",
            scene.name, o.variant, variants[chosen]
        );
    }
    let image = images
        .swap_remove(chosen)
        .expect("the chosen variant rendered");
    anyhow::ensure!(
        image.variant == variants[chosen],
        "{}: Mitsuba was asked for {} but rendered in {:?}",
        scene.name,
        variants[chosen],
        image.variant
    );
    eprintln!("  T = {:.3} s ({})", image.render_s, variants[chosen]);
    Ok((image, timings))
}
