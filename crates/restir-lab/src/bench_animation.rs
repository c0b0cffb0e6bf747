//! The estimators on a camera move, at equal time per frame (`restir bench-animation`, whose
//! command line is the CLI's).
//!
//! For each scene, the camera moves from the scene's camera over `--frames` (61) frames:
//! forward along its view by `--dolly` (0.15) of the scene's bounding radius, turning
//! `--degrees` (10) about its own vertical axis (for the street city a walk down the street,
//! for the stage a dolly towards it).
//! Every method (`restir render` arguments, `--method NAME='ARGS'`) renders every frame in
//! order with `--frame-seconds` (0.15 s) of wall time per frame, after a warm-up that
//! compiles its pipelines; a method with reuse across frames (`--temporal`) carries its
//! history from each frame to the next, the others render each frame afresh. Frames
//! `--first-scored` (10), then every `--score-every` (10) to the last, are scored: relMSE
//! (`compare::rel_mse`) against that frame's reference, nee with the light BVH at
//! `--reference-spp` (1024), cached under `--cache`, less the reference's own noise floor.
//! The table gives each method's mean over the scored frames.

use std::{
    fmt::Write as _,
    path::{Path, PathBuf},
    sync::Arc,
    time::Duration,
};

use anyhow::{Context, Result};
use glam::Mat4;
use restir_gpu::{GpuContext, RenderSettings};
use restir_scene::Camera;
use serde::Serialize;

use crate::{
    bench_equal_time::{Common, MethodArg, Prepare, Prepared, SceneRenderers},
    compare::metrics::{read_rgba_exr, reference_noise_floor, rel_mse},
    files::{scene_key, write_atomically, write_rgba_exr},
};

/// What the bench renders, and how (the CLI's `restir bench-animation` arguments).
#[derive(Clone, Debug)]
pub struct AnimationBench {
    /// The scene files.
    pub scenes: Vec<PathBuf>,
    pub width: u32,
    pub height: u32,
    /// Frames of the camera move (0 to N - 1).
    pub frames: u32,
    /// The camera's turn over the whole move, in degrees about its own vertical axis.
    pub degrees: f32,
    /// How far the camera moves forward over the whole move, in scene bounding radii.
    pub dolly: f32,
    /// Wall seconds each method renders each frame for.
    pub frame_seconds: f64,
    /// The first frame scored: the frames before it let the history build up.
    pub first_scored: u32,
    /// Score every this many frames from `first_scored` (each needs a reference).
    pub score_every: u32,
    /// Samples per pixel of each scored frame's nee reference.
    pub reference_spp: u32,
    /// Where the references are kept between runs.
    pub cache: PathBuf,
    /// The methods; empty: [`default_methods`].
    pub methods: Vec<MethodArg>,
    pub seed: u32,
    /// Only render (and cache) the references, then stop.
    pub references_only: bool,
}

/// The default methods.
pub fn default_methods() -> Vec<MethodArg> {
    [
        "nee=--method nee",
        "ris=--method ris",
        "restir=--method restir --no-temporal",
        "restir-temporal=--method restir --temporal",
        "restir-temporal-vis=--method restir --temporal --visibility reuse --shading inputs",
    ]
    .into_iter()
    .map(|m| m.parse().expect("a valid default method"))
    .collect()
}

/// The camera of frame `f` of `frames`: `base` moved forward by `distance` x t and turned
/// by `degrees` x t about its own up axis, t = f / (frames - 1).
pub fn move_frame(base: &Camera, distance: f32, degrees: f32, f: u32, frames: u32) -> Camera {
    let t = f as f32 / (frames.max(2) - 1) as f32;
    let moved = Mat4::from_translation(base.forward() * distance * t) * base.world_from_camera;
    Camera {
        world_from_camera: moved * Mat4::from_rotation_y((degrees * t).to_radians()),
        yfov: base.yfov,
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct AnimationReport {
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub frame_seconds: f64,
    pub scored_frames: Vec<u32>,
    pub adapter: String,
    pub scenes: Vec<AnimationScene>,
}

#[derive(Clone, Debug, Serialize)]
pub struct AnimationScene {
    pub name: String,
    pub methods: Vec<AnimationMethod>,
}

#[derive(Clone, Debug, Serialize)]
pub struct AnimationMethod {
    pub name: String,
    pub args: String,
    /// Mean iterations per frame, over all frames.
    pub iterations_per_frame: f64,
    /// Mean render seconds per frame, over all frames: within the frame budget, or more where
    /// one iteration alone takes longer (every frame renders at least one).
    pub seconds_per_frame: f64,
    /// relMSE less the reference's noise floor, per scored frame, and their mean.
    pub rel_mse: Vec<f64>,
    pub mean_rel_mse: f64,
}

struct Reference {
    mean: Vec<[f32; 4]>,
    noise_floor: f64,
}

impl AnimationBench {
    /// The frames scored: `first_scored`, then every `score_every` to the last.
    pub fn scored(&self) -> Vec<u32> {
        (self.first_scored..self.frames)
            .step_by(self.score_every.max(1) as usize)
            .collect()
    }
}

/// A method's settings: `restir render`'s for its arguments, where `--temporal` (reuse
/// across frames, restir only) and `--no-temporal` (the default) are the bench's own.
fn prepare_temporal(
    m: &MethodArg,
    common: Common,
    budget: Duration,
    prepare: &Prepare,
) -> Result<Prepared> {
    let temporal = m
        .args
        .iter()
        .rev()
        .find(|a| *a == "--temporal" || *a == "--no-temporal");
    let temporal = temporal.is_some_and(|a| a == "--temporal");
    let own = MethodArg {
        name: m.name.clone(),
        args: m
            .args
            .iter()
            .filter(|a| *a != "--temporal" && *a != "--no-temporal")
            .cloned()
            .collect(),
    };
    let mut p = prepare(&own, common, budget)?;
    p.method = m.clone();
    p.settings.temporal = temporal;
    p.settings
        .validate()
        .with_context(|| format!("method {}", m.name))?;
    Ok(p)
}

/// The reference of frame `f` (rendered, or read back from the cache).
fn reference(
    args: &AnimationBench,
    prepare: &Prepare,
    renderers: &mut SceneRenderers,
    path: &Path,
    camera: Camera,
    f: u32,
) -> Result<Reference> {
    let key = format!(
        "{}-{}x{}-{}spp-seed{}-{}frames-{}deg-{}dolly-frame{f}",
        scene_key(path)?,
        args.width,
        args.height,
        args.reference_spp,
        args.seed + 1000,
        args.frames,
        args.degrees,
        args.dolly
    );
    let exr = args.cache.join(format!("{key}.exr"));
    let json = args.cache.join(format!("{key}.json"));
    if let (Ok((_, _, mean)), Ok(text)) = (read_rgba_exr(&exr), std::fs::read_to_string(&json)) {
        let floor: f64 = serde_json::from_str::<serde_json::Value>(&text)?["noise_floor"]
            .as_f64()
            .context("a cached reference without its noise floor")?;
        return Ok(Reference {
            mean,
            noise_floor: floor,
        });
    }
    let m: MethodArg = "reference=--method nee --light-sampler bvh"
        .parse()
        .expect("valid");
    let common = Common {
        width: args.width,
        height: args.height,
        seed: args.seed + 1000 + f,
        max_spp: args.reference_spp,
    };
    let mut p = prepare(&m, common, Duration::from_secs(1))?;
    p.settings.time_budget = None;
    let r = renderers.renderer_for(&p)?;
    r.set_camera(camera);
    let out = r.render(&p.settings, &mut |_| {})?;
    let noise_floor = reference_noise_floor(&out.mean, &out.variance, out.iterations);
    std::fs::create_dir_all(&args.cache)?;
    write_rgba_exr(&exr, out.width, out.height, &out.mean)?;
    write_atomically(&json, |w| {
        serde_json::to_writer_pretty(&mut *w, &serde_json::json!({ "noise_floor": noise_floor }))
            .map_err(Into::into)
    })?;
    eprintln!(
        "  reference of frame {f}: {} spp, noise floor {noise_floor:.3e}",
        out.iterations
    );
    Ok(Reference {
        mean: out.mean,
        noise_floor,
    })
}

/// Runs the bench. `prepare` makes each method's settings from its `restir render`
/// arguments (for the bench's image and a time budget); `--temporal` and `--no-temporal` are
/// the bench's own, taken out before.
pub fn bench(args: &AnimationBench, prepare: &Prepare) -> Result<AnimationReport> {
    anyhow::ensure!(args.frames >= 2, "--frames must be at least 2");
    let scored = args.scored();
    anyhow::ensure!(
        !scored.is_empty(),
        "no frame is scored: --first-scored must be below --frames"
    );
    let methods = if args.methods.is_empty() {
        default_methods()
    } else {
        args.methods.clone()
    };
    let common = Common {
        width: args.width,
        height: args.height,
        seed: args.seed,
        max_spp: 1 << 20,
    };
    let budget = Duration::from_secs_f64(args.frame_seconds);
    let prepared: Vec<Prepared> = methods
        .iter()
        .map(|m| prepare_temporal(m, common, budget, prepare))
        .collect::<Result<_>>()?;
    let ctx = Arc::new(GpuContext::new()?);
    let mut scenes = Vec::new();
    for path in &args.scenes {
        let name = path
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
        eprintln!("{name}: {}", path.display());
        let mut renderers = SceneRenderers::load(ctx.clone(), path)?;
        let base = renderers.scene().camera;
        let (_, radius) = renderers.scene().bounds().bounding_sphere();
        let distance = args.dolly * radius;
        let camera = |f| move_frame(&base, distance, args.degrees, f, args.frames);
        let references: Vec<Reference> = scored
            .iter()
            .map(|&f| reference(args, prepare, &mut renderers, path, camera(f), f))
            .collect::<Result<_>>()?;
        if args.references_only {
            continue;
        }
        renderers.warm_up(&prepared)?;
        let mut rows = Vec::new();
        for p in &prepared {
            let r = renderers.renderer_for(p)?;
            r.clear_history();
            let (mut iterations, mut seconds, mut errors) = (0u64, 0.0, Vec::new());
            for f in 0..args.frames {
                r.set_camera(camera(f));
                let s = RenderSettings {
                    frame: f,
                    ..p.settings.clone()
                };
                let out = r
                    .render(&s, &mut |_| {})
                    .with_context(|| format!("{name}: {} frame {f}", p.method.name))?;
                iterations += out.iterations as u64;
                seconds += out.render_seconds;
                if let Some(i) = scored.iter().position(|&g| g == f) {
                    let reference = &references[i];
                    errors.push(rel_mse(&out.mean, &reference.mean) - reference.noise_floor);
                }
            }
            r.clear_history();
            let mean = errors.iter().sum::<f64>() / errors.len() as f64;
            let per_frame = |x: f64| x / args.frames as f64;
            eprintln!(
                "  {}: {:.1} iterations and {:.3} s per frame, mean relMSE {mean:.4e}",
                p.method.name,
                per_frame(iterations as f64),
                per_frame(seconds)
            );
            rows.push(AnimationMethod {
                name: p.method.name.clone(),
                args: p.method.args.join(" "),
                iterations_per_frame: per_frame(iterations as f64),
                seconds_per_frame: per_frame(seconds),
                rel_mse: errors,
                mean_rel_mse: mean,
            });
        }
        renderers.renderer_for(&prepared[0])?.set_camera(base);
        scenes.push(AnimationScene {
            name,
            methods: rows,
        });
    }
    Ok(AnimationReport {
        width: args.width,
        height: args.height,
        frames: args.frames,
        frame_seconds: args.frame_seconds,
        scored_frames: scored,
        adapter: ctx.adapter_description(),
        scenes,
    })
}

impl AnimationReport {
    pub fn markdown(&self) -> String {
        let mut t = String::new();
        let frames = self
            .scored_frames
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>();
        let _ = writeln!(
            t,
            "Mean relMSE of frames {} of a {}-frame camera move, {} x {}, {:.3} s per frame, on {}\n",
            frames.join(", "),
            self.frames,
            self.width,
            self.height,
            self.frame_seconds,
            self.adapter
        );
        let names: Vec<&str> = self.scenes.iter().map(|s| s.name.as_str()).collect();
        let _ = writeln!(t, "| method | {} |", names.join(" | "));
        let _ = writeln!(t, "|---|{}", "---|".repeat(names.len()));
        let Some(first) = self.scenes.first() else {
            return t;
        };
        for (i, m) in first.methods.iter().enumerate() {
            let cells: Vec<String> = self
                .scenes
                .iter()
                .map(|s| {
                    let m = &s.methods[i];
                    format!(
                        "{:.3e} ({:.1} spp, {:.3} s)",
                        m.mean_rel_mse, m.iterations_per_frame, m.seconds_per_frame
                    )
                })
                .collect();
            let _ = writeln!(t, "| {} | {} |", m.name, cells.join(" | "));
        }
        let _ = writeln!(
            t,
            "\n(iterations and render seconds per frame; a method whose one iteration takes \
             longer than the frame's budget is over it)"
        );
        t
    }
}
