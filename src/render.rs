//! `restir render`: one scene to a linear EXR, with an optional PNG preview and statistics.

use std::{collections::BTreeMap, io::IsTerminal, path::Path, sync::Arc, time::Instant};

use anyhow::Result;
use glam::Vec3;
use restir_gpu::{GpuContext, Region, RenderOutput, RenderSettings, Renderer, TilePlan};
use restir_scene::{lights::LightTable, PunctualKind, PunctualLight};
use serde::Serialize;

use crate::{
    applicability::{self, Given},
    args::{DefaultLight, RenderArgs},
    output, output_path, scene,
};

/// What `--stats-json` writes (for `--frames`, one per frame: [`crate::frames`]).
#[derive(Serialize)]
pub struct Stats<'a> {
    iterations: u32,
    seconds: Seconds,
    /// The parts of `seconds.load`.
    load_parts: LoadParts,
    gpu_ms_per_pass: &'a BTreeMap<String, f64>,
    /// The region rendered (the whole image unless --region or --tile) and its tiles.
    region: Region,
    tiles: &'a Option<TilePlan>,
    /// Rays traced, counted on the GPU: in all, and per pixel per iteration.
    rays: restir_gpu::RayCounts,
    rays_per_pixel_iteration: RaysPerPixel,
    bvh: BvhStats,
    adapter: String,
    /// The persistent pipeline cache's file and what was loaded and saved (null when off).
    pipeline_cache: Option<restir_gpu::pipeline_cache::CacheReport>,
    triangles: u32,
    lights: u32,
    /// Pixels of the image with a NaN or infinite channel (0 unless something is wrong).
    non_finite_pixels: usize,
    scene: String,
    output: String,
    settings: &'a RenderSettings,
}

/// The acceleration structure the render traversed.
#[derive(Serialize)]
struct BvhStats {
    layout: restir_gpu::constants::BvhLayout,
    /// What `--bvh` asked for (auto, or a layout), and why `layout` was the choice.
    requested: String,
    why: &'static str,
    /// Nodes and depth of obvhs' tree (for hw, of the BVH2 that orders the triangles, kept on
    /// the host).
    nodes: usize,
    depth: usize,
    build_seconds: f64,
    /// hw: seconds of the device's acceleration-structure build (null for the others).
    acceleration_structure_seconds: Option<f64>,
    /// Whether the device has hardware ray queries (`--bvh hw` can run).
    ray_queries: bool,
}

#[derive(Serialize)]
struct RaysPerPixel {
    closest: f64,
    shadow: f64,
}

/// Wall seconds of each stage.
#[derive(Serialize)]
struct Seconds {
    load: f64,
    bvh_build: f64,
    gpu_setup: f64,
    /// Creating (and compiling in the driver) the pipelines, before `render` and the time
    /// budget start; small when they come from the pipeline cache.
    compile: f64,
    render: f64,
    write: f64,
}

/// Wall seconds of the stages of loading, in the order they run; disjoint parts of
/// `seconds.load`, which also counts printing the warnings.
#[derive(Clone, Copy, Serialize)]
struct LoadParts {
    /// Reading the scene file (0 for the bundled box, which is in the binary).
    read: f64,
    /// GLB container, JSON, and the checks of what the scene uses.
    parse: f64,
    /// Buffers: data: URIs decoded, external files read.
    buffers: f64,
    /// Materials and the decoding of their images.
    images: f64,
    /// The node walk: accessors read, triangles assembled, lights and camera.
    triangles: f64,
    /// The light table and its alias table.
    light_table: f64,
}

/// A progress bar of `len` iterations on stderr, where it is a terminal.
fn progress_bar(len: u32) -> Option<indicatif::ProgressBar> {
    progress_bar_of(len, "iterations")
}

/// A progress bar of `len` `what`s on stderr, where it is a terminal.
pub(crate) fn progress_bar_of(len: u32, what: &str) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(len as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {what} {{msg}}"
            ))
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    })
}

/// Irradiance of the directional light added to a scene without lights.
const DEFAULT_LIGHT_IRRADIANCE: f32 = 3.0;

/// What the parts of one image must agree on, as `restir merge` checks it (the EXR attribute
/// `restir.settings`): every setting but the region and the tile size, the scene (by file
/// name, and its triangle and light counts: parts rendered on machines that see the file at
/// different paths still merge), the BVH layout and the default light.
pub fn part_settings(
    settings: &RenderSettings,
    args: &RenderArgs,
    renderer: &Renderer,
) -> Result<String> {
    let whole = RenderSettings {
        region: None,
        max_tile_pixels: None,
        ..settings.clone()
    };
    let scene = args.scene.as_ref().and_then(|p| p.file_name()).map_or_else(
        || scene::scene_name(None),
        |n| n.to_string_lossy().into_owned(),
    );
    Ok(serde_json::to_string(&serde_json::json!({
        "settings": whole,
        "scene": scene,
        "triangles": renderer.scene.triangle_count,
        "lights": renderer.scene.light_count,
        "environment": {
            "file": args.transport.env.as_ref().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()),
            "color": args.transport.env_color.map(|c| c.0.to_array()),
            "scale": args.transport.env_scale,
            "rotation": args.transport.env_rotation,
        },
        "bvh": renderer.scene.bvh.layout,
        "default_light": format!("{:?}", args.default_light).to_lowercase(),
        "version": env!("CARGO_PKG_VERSION"),
    }))?)
}

/// What a render needs before its first image: the scene, its lights and the renderer, with
/// the times they took (shared by a still, the frames of `--frames` and the Python module).
pub struct Prepared {
    pub scene: restir_scene::Scene,
    pub ctx: Arc<GpuContext>,
    pub renderer: Renderer,
    load_parts: LoadParts,
    load_s: f64,
    setup_s: f64,
    /// Why `--bvh` resolved to the layout it did.
    why: &'static str,
}

/// Loads the scene (with the environment and the default light the arguments ask for) and
/// sets up the GPU renderer.
pub fn prepare(args: &RenderArgs) -> Result<Prepared> {
    let t0 = Instant::now();
    let loaded = scene::load_scene_timed(args.scene.as_deref())?;
    prepare_loaded(args, loaded, t0, || Ok(Arc::new(GpuContext::new()?)))
}

/// [`prepare`] of a scene already loaded (`loaded`, since `t0`), on the device `context`
/// gives (called once the scene, its environment and its lights are ready).
pub fn prepare_loaded(
    args: &RenderArgs,
    (mut scene, times): (restir_scene::Scene, restir_scene::LoadTimes),
    t0: Instant,
    context: impl FnOnce() -> Result<Arc<GpuContext>>,
) -> Result<Prepared> {
    scene.environment = args.transport.environment()?;
    let t_lights = Instant::now();
    let mut lights = LightTable::build(&scene);
    let add_light = match args.default_light {
        DefaultLight::Auto => lights.is_empty(),
        DefaultLight::On => true,
        DefaultLight::Off => false,
    };
    if add_light {
        // A viewer lights a scene without lights; a black image helps no one.
        let c = scene.camera;
        scene.punctual_lights.push(PunctualLight {
            kind: PunctualKind::Directional,
            position: Vec3::ZERO,
            direction: (c.forward() - 0.6 * c.up() - 0.4 * c.right()).normalize(),
            intensity: Vec3::splat(DEFAULT_LIGHT_IRRADIANCE),
        });
        if lights.is_empty() {
            eprintln!(
                "warning: the scene has no lights: added a directional light from above left \
                 of the camera (irradiance {DEFAULT_LIGHT_IRRADIANCE}); --default-light off \
                 renders it unlit"
            );
        }
        lights = LightTable::build(&scene);
    }
    let load_parts = LoadParts {
        read: times.read,
        parse: times.parse,
        buffers: times.buffers,
        images: times.images,
        triangles: times.triangles,
        light_table: t_lights.elapsed().as_secs_f64(),
    };
    let load_s = t0.elapsed().as_secs_f64();
    eprintln!(
        "loaded {} in {load_s:.2} s (read {:.3}, parse {:.3}, buffers {:.3}, images {:.3}, \
         triangles {:.3}, light table {:.3} s): {} triangles, {} lights",
        scene::scene_name(args.scene.as_deref()),
        load_parts.read,
        load_parts.parse,
        load_parts.buffers,
        load_parts.images,
        load_parts.triangles,
        load_parts.light_table,
        scene.triangles.len(),
        lights.len()
    );

    let ctx = context()?;
    let (layout, why) = args.bvh.resolve(&ctx);
    eprintln!("traversal: {layout} ({why})");
    let t1 = Instant::now();
    let renderer = Renderer::with_bvh(ctx.clone(), &scene, &lights, layout)?;
    let setup_s = t1.elapsed().as_secs_f64();
    Ok(Prepared {
        scene,
        ctx,
        renderer,
        load_parts,
        load_s,
        setup_s,
        why,
    })
}

/// Renders one image with `settings`, reporting its iterations to `progress` (and saying when
/// it takes several tiles).
pub fn render_image(
    renderer: &mut Renderer,
    settings: &RenderSettings,
    progress: &mut dyn FnMut(restir_gpu::renderer::Progress),
) -> Result<RenderOutput> {
    let plan = renderer.tile_plan(settings);
    if plan.count > 1 {
        eprintln!(
            "rendering {} tiles of {} x {} (with an apron of {} pixels) to stay within the \
             device's buffer limits",
            plan.count, plan.tile_width, plan.tile_height, plan.apron
        );
    }
    Ok(renderer.render(settings, progress)?)
}

/// Writes the EXR (and the PNG preview) of `out`; returns the seconds it took.
pub(crate) fn write_image(
    args: &RenderArgs,
    renderer: &Renderer,
    settings: &RenderSettings,
    out: &RenderOutput,
    exr: &Path,
    png: Option<&Path>,
) -> Result<f64> {
    let t = Instant::now();
    output::write_exr(
        exr,
        out,
        args.aovs,
        &part_settings(settings, args, renderer)?,
    )?;
    if let Some(png) = png {
        output::write_png(png, out)?;
    }
    Ok(t.elapsed().as_secs_f64())
}

/// The `--stats-json` report of the image `out` written to `exr`.
pub fn stats<'a>(
    p: &Prepared,
    args: &RenderArgs,
    settings: &'a RenderSettings,
    out: &'a RenderOutput,
    write_s: f64,
    exr: &Path,
) -> Stats<'a> {
    let renderer = &p.renderer;
    Stats {
        iterations: out.iterations,
        seconds: Seconds {
            load: p.load_s,
            bvh_build: renderer.scene.bvh.build_seconds,
            gpu_setup: p.setup_s,
            compile: out.compile_seconds,
            render: out.render_seconds,
            write: write_s,
        },
        load_parts: p.load_parts,
        gpu_ms_per_pass: &out.gpu_ms,
        region: settings.region(),
        tiles: &out.tiles,
        rays: out.rays,
        rays_per_pixel_iteration: {
            // Per pixel traced: a tile's apron is traced too.
            let n = (out.pixel_iterations as f64).max(1.0);
            RaysPerPixel {
                closest: out.rays.closest as f64 / n,
                shadow: out.rays.shadow as f64 / n,
            }
        },
        bvh: {
            let b = &renderer.scene.bvh;
            BvhStats {
                layout: b.layout,
                requested: match args.bvh.layout {
                    crate::args::OrAuto::Auto => "auto".to_string(),
                    crate::args::OrAuto::Value(l) => l.to_string(),
                },
                why: p.why,
                nodes: b.nodes.len() + b.cwbvh_nodes.len(),
                depth: b.max_depth,
                build_seconds: b.build_seconds,
                acceleration_structure_seconds: renderer
                    .scene
                    .accel
                    .as_ref()
                    .map(|a| a.build_seconds),
                ray_queries: p.ctx.ray_queries,
            }
        },
        adapter: p.ctx.adapter_description(),
        pipeline_cache: p.ctx.pipeline_cache.as_ref().map(|c| c.report()),
        triangles: renderer.scene.triangle_count,
        lights: renderer.scene.light_count,
        non_finite_pixels: out
            .mean
            .iter()
            .filter(|p| !p.iter().all(|c| c.is_finite()))
            .count(),
        scene: scene::scene_name(args.scene.as_deref()),
        output: exr.display().to_string(),
        settings,
    }
}

/// The `render` subcommand without `--frames` (a still; `--frames` is [`crate::frames`]);
/// `given`: the options given on the command line, for the warning about those that do not
/// apply.
pub fn run(args: RenderArgs, given: &Given) -> Result<()> {
    // Everything that can be wrong with the arguments is found before the scene loads.
    output_path::check_render_outputs(&args.output, args.png.as_deref())?;
    let settings = args.settings()?;
    applicability::warn(given, &applicability::Render::of(&args, &settings));
    let mut p = prepare(&args)?;
    if let Some(animation) = &p.scene.camera_animation {
        eprintln!(
            "note: the file animates the camera ({}); a still shows it where the file puts it, \
             --frames renders the animation",
            restir_scene::animation::CameraTrack::describe(animation)
        );
    }

    let plan = p.renderer.tile_plan(&settings);
    let bar = progress_bar(settings.spp * plan.count as u32);
    let out = render_image(&mut p.renderer, &settings, &mut |p| {
        if let Some(b) = &bar {
            let per_tile = p.iterations_per_tile as u64;
            b.set_length(per_tile * p.tiles as u64);
            b.set_position(p.tile as u64 * per_tile + p.iterations as u64);
            if p.tiles > 1 {
                b.set_message(format!("(tile {} of {})", p.tile + 1, p.tiles));
            }
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }

    let write_s = write_image(
        &args,
        &p.renderer,
        &settings,
        &out,
        &args.output,
        args.png.as_deref(),
    )?;
    let region = match settings.region {
        Some(r) => format!(" (region {r} of {}x{})", settings.width, settings.height),
        None => String::new(),
    };
    eprintln!(
        "rendered {} iterations of {}x{}{region} with {} in {:.2} s (after {:.2} s of \
         pipeline compiles) on {} -> {}",
        out.iterations,
        out.width,
        out.height,
        settings.method.name(),
        out.render_seconds,
        out.compile_seconds,
        p.ctx.adapter_info.name,
        args.output.display()
    );
    if let Some(path) = &args.stats_json {
        output::write_json(
            path,
            &stats(&p, &args, &settings, &out, write_s, &args.output),
        )?;
    }
    Ok(())
}
