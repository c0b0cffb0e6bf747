//! `restir render --frames A..B`: an animation, one image per frame. Only the camera moves
//! (the scene's glTF camera animation, `--orbit` or `--camera-path`); frame f is at time
//! f / `--fps` and has the frame number f in every random sequence, so a frame is the same
//! image whichever range it is rendered in (without `--temporal`). With `--temporal`, restir
//! reuses the previous frame's reservoirs, reprojected into the frame's camera.

use anyhow::Result;
use restir_gpu::{Method, RenderSettings};
use restir_scene::animation::{CameraPath, CameraTrack, Orbit};
use restir_scene::{Bounds, Camera, Scene};
use serde_json::json;

use crate::{
    animation_args::{FramePattern, FrameRange},
    applicability::{self, Given},
    args::RenderArgs,
    output, output_path, render,
};

/// What moves the camera: `--camera-path`, else `--orbit`, else the scene's animation, else
/// nothing (the scene's camera stands still).
pub fn camera_track(
    args: &RenderArgs,
    scene: &Scene,
    path: Option<CameraPath>,
) -> Result<Box<dyn CameraTrack>> {
    let replaced = |flag: &str| {
        if scene.camera_animation.is_some() {
            eprintln!("note: {flag} replaces the scene's camera animation");
        }
    };
    if let Some(path) = path {
        replaced("--camera-path");
        return Ok(Box::new(path));
    }
    if let Some(seconds) = args.animation.orbit {
        replaced("--orbit");
        let elevation = args.animation.orbit_elevation;
        let orbit = Orbit::new(scene.bounds(), seconds, elevation).map_err(anyhow::Error::msg)?;
        return Ok(Box::new(orbit));
    }
    Ok(match &scene.camera_animation {
        Some(animation) => Box::new(animation.clone()),
        None => Box::new(scene.camera),
    })
}

/// The settings of every frame (the frame number apart), with temporal reuse as asked and
/// checked.
pub fn frame_settings(args: &RenderArgs) -> Result<RenderSettings> {
    let base = args.settings()?;
    let restir = matches!(base.method, Method::Restir(_));
    let temporal = args.animation.temporal(restir, base.region.is_none());
    let settings = RenderSettings { temporal, ..base };
    // Reuse across frames is restir's, over the whole image: the settings say so.
    settings.validate()?;
    Ok(settings)
}

/// The camera path of `--camera-path`, read, with `--orbit` checked (before the scene loads).
pub fn camera_path(args: &RenderArgs) -> Result<Option<CameraPath>> {
    let path = match &args.animation.camera_path {
        Some(file) => Some(CameraPath::load(file)?),
        None => None,
    };
    if let Some(seconds) = args.animation.orbit {
        Orbit::new(Bounds::EMPTY, seconds, args.animation.orbit_elevation)
            .map_err(anyhow::Error::msg)?;
    }
    Ok(path)
}

/// A camera as the per-frame report shows it.
pub fn camera_json(c: &Camera) -> serde_json::Value {
    json!({
        "position": c.position().to_array(),
        "forward": c.forward().to_array(),
        "up": c.up().to_array(),
        "yfov_degrees": c.yfov.to_degrees(),
    })
}

/// Renders frames `frames` of `args`' scene (`given`: the options given on the command line,
/// for the warning about those that do not apply).
pub fn run(args: &RenderArgs, frames: FrameRange, given: &Given) -> Result<()> {
    // Everything that can be wrong with the arguments is found before the scene loads.
    output_path::check_render_outputs(&args.output, args.png.as_deref())?;
    let fps = args.animation.fps()?;
    let exr = FramePattern::new(&args.output, "-o", frames)?;
    let png = args
        .png
        .as_deref()
        .map(|p| FramePattern::new(p, "--png", frames))
        .transpose()?;
    let mut settings = frame_settings(args)?;
    applicability::warn(given, &applicability::Render::of(args, &settings));
    let path = camera_path(args)?;

    let mut p = render::prepare(args)?;
    let track = camera_track(args, &p.scene, path)?;
    let time = |f: u32| (f64::from(f) / fps) as f32;
    let (t0, t1) = (time(frames.first), time(frames.last));
    eprintln!(
        "animating frames {}..{} (t = {t0} s to {t1} s at {fps} fps, temporal reuse {}): the \
         camera is {}",
        frames.first,
        frames.last,
        if settings.temporal { "on" } else { "off" },
        track.describe()
    );
    if let Some((start, end)) = track.time_range() {
        if t1 < start || t0 > end {
            eprintln!(
                "warning: the camera moves between {start} s and {end} s only: every frame \
                 shows it standing still"
            );
        }
    }

    let bar = render::progress_bar_of(frames.count(), "frames");
    let mut reports = Vec::new();
    for f in frames.first..=frames.last {
        let t = time(f);
        let camera = track.camera_at(t);
        p.renderer.set_camera(camera);
        settings.frame = f;
        let out = render::render_image(&mut p.renderer, &settings, &mut |_| {})?;
        let exr_path = exr.frame(f);
        let png_path = png.as_ref().map(|p| p.frame(f));
        let write_s = render::write_image(
            args,
            &p.renderer,
            &settings,
            &out,
            &exr_path,
            png_path.as_deref(),
        )?;
        match &bar {
            Some(b) => {
                b.inc(1);
                b.set_message(format!("(frame {f})"));
            }
            None => eprintln!(
                "frame {f} (t = {t} s): {} iterations in {:.2} s -> {}",
                out.iterations,
                out.render_seconds,
                exr_path.display()
            ),
        }
        if let Some(stats_path) = &args.stats_json {
            let stats = render::stats(&p, args, &settings, &out, write_s, &exr_path);
            reports.push(json!({
                "frame": f,
                "time": t,
                "camera": camera_json(&camera),
                "stats": serde_json::to_value(&stats)?,
            }));
            // Rewritten after every frame: an interrupted animation keeps its report so far.
            let report = json!({
                "fps": fps,
                "first_frame": frames.first,
                "last_frame": frames.last,
                "temporal": settings.temporal,
                "camera": track.describe(),
                "frames": reports,
            });
            output::write_json(stats_path, &report)?;
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    eprintln!(
        "rendered {} frames of {}x{} with {} on {} -> {}",
        frames.count(),
        settings.width,
        settings.height,
        settings.method.name(),
        p.ctx.adapter_info.name,
        args.output.display()
    );
    Ok(())
}
