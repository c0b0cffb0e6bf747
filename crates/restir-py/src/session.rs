//! A renderer of one scene with one set of options, kept between calls (the device, the
//! scene's buffers, the compiled pipelines, the frame buffers): `restir.Renderer`, and the
//! one-call `restir.render` on top of it. Every render goes through the CLI's code
//! (`restir::render::prepare_loaded`, the settings of `restir::args::RenderArgs`, the stats
//! of `--stats-json`), so an image is the CLI's bit for bit.

use std::{
    ops::ControlFlow,
    path::Path,
    time::{Duration, Instant},
};

use glam::{Mat4, Vec3};
use pyo3::{prelude::*, types::PyDict};
use restir::{
    applicability::{self, Given},
    args::RenderArgs,
    frames,
    render::{self, Prepared},
};
use restir_gpu::{renderer::Progress, RenderControl, RenderOutput, RenderSettings};
use restir_scene::{animation::CameraPath, Camera};

use crate::{
    convert,
    errors::{classify, Stage},
    options, PyScene, SettingsError,
};

/// What a renderer keeps between calls.
pub struct Session {
    args: RenderArgs,
    /// The settings of a still (`render`, `step`).
    still: RenderSettings,
    camera_path: Option<CameraPath>,
    prepared: Prepared,
    /// Iterations accumulated by `step` since the image last started again.
    accumulated: u32,
    last: Option<RenderOutput>,
}

/// Runs `f` without the GIL, giving it a progress callback that stops the render at the next
/// iteration once Python has a signal to handle (Ctrl-C: KeyboardInterrupt), whose exception
/// is then the result.
fn detached<T: Send>(
    py: Python<'_>,
    stage: Stage,
    f: impl Send + FnOnce(&mut dyn FnMut(Progress) -> ControlFlow<()>) -> anyhow::Result<T>,
) -> PyResult<T> {
    let mut signal: Option<PyErr> = None;
    let result = py.detach(|| {
        let mut check = |_: Progress| match Python::attach(|py| py.check_signals()) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                signal = Some(e);
                ControlFlow::Break(())
            }
        };
        f(&mut check)
    });
    match (result, signal) {
        (_, Some(e)) => Err(e),
        (Ok(v), None) => Ok(v),
        (Err(e), None) => Err(classify(&e, stage)),
    }
}

/// Warns (Python's `warnings.warn`) about the options given that do not apply, as the CLI
/// does on stderr.
fn warn(py: Python<'_>, given: &Given, args: &RenderArgs, s: &RenderSettings) -> PyResult<()> {
    let warnings = py.import("warnings")?;
    for w in applicability::warnings(given, &applicability::Render::of(args, s)) {
        warnings.call_method1(
            "warn",
            (w, py.get_type::<pyo3::exceptions::PyUserWarning>(), 3),
        )?;
    }
    Ok(())
}

/// The scene-level options: those a renderer is built with and keeps.
fn scene_options(a: &RenderArgs) -> String {
    let t = &a.transport;
    format!(
        "{:?}",
        (
            &t.env,
            t.env_color,
            t.env_scale,
            t.env_rotation,
            a.default_light,
            a.bvh.layout
        )
    )
}

impl Session {
    fn new(py: Python<'_>, scene: &PyScene, argv: &[String]) -> PyResult<Session> {
        let (mut args, given) = options::parse(argv)?;
        args.scene = scene.path.clone();
        // Everything that can be wrong with the options is found before the scene's buffers
        // are made, as the CLI does.
        let err = |e: anyhow::Error| classify(&e, Stage::Settings);
        let still = args.settings().map_err(err)?;
        let shown = match args.animation.frames {
            Some(_) => {
                args.animation.fps().map_err(err)?;
                frames::frame_settings(&args).map_err(err)?
            }
            None => still.clone(),
        };
        let camera_path = frames::camera_path(&args).map_err(err)?;
        warn(py, &given, &args, &shown)?;
        let now = Instant::now();
        let t0 = now
            .checked_sub(Duration::from_secs_f64(scene.load_seconds))
            .unwrap_or(now);
        let loaded = (scene.scene.clone(), scene.times);
        let prepared = detached(py, Stage::Scene, |_| {
            render::prepare_loaded(&args, loaded, t0, crate::context)
        })?;
        Ok(Session {
            args,
            still,
            camera_path,
            prepared,
            accumulated: 0,
            last: None,
        })
    }

    /// Renders `settings` as `control` says, without the GIL, stoppable by Ctrl-C.
    fn render(
        &mut self,
        py: Python<'_>,
        settings: &RenderSettings,
        control: RenderControl,
    ) -> PyResult<RenderOutput> {
        let renderer = &mut self.prepared.renderer;
        detached(py, Stage::Device, |check| {
            Ok(renderer.render_with(settings, control, check)?)
        })
    }

    /// A whole render of `settings` from its first iteration, one iteration a submission (so
    /// that Ctrl-C stops it within one); any progressive image is dropped.
    fn render_afresh(
        &mut self,
        py: Python<'_>,
        settings: &RenderSettings,
    ) -> PyResult<RenderOutput> {
        self.accumulated = 0;
        self.last = None;
        self.render(
            py,
            settings,
            RenderControl {
                max_batch: 1,
                ..Default::default()
            },
        )
    }

    /// The image of `out` as a dict (arrays, stats, the EXR's settings attribute).
    fn finish<'py>(
        &self,
        py: Python<'py>,
        args: &RenderArgs,
        settings: &RenderSettings,
        out: RenderOutput,
        frame: Option<serde_json::Value>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = &self.prepared;
        let err = |e: anyhow::Error| classify(&e, Stage::Device);
        let stats = render::stats(p, args, settings, &out, 0.0, Path::new(""));
        let mut stats = serde_json::to_value(&stats).map_err(|e| err(e.into()))?;
        if let (Some(frame), Some(map)) = (frame, stats.as_object_mut()) {
            if let Some(f) = frame.as_object() {
                map.extend(f.clone());
            }
        }
        let part = render::part_settings(settings, args, &p.renderer).map_err(err)?;
        let d = convert::image_dict(py, out, args.aovs)?;
        let stats = py
            .import("json")?
            .call_method1("loads", (stats.to_string(),))?;
        d.set_item("stats", stats)?;
        d.set_item("exr_settings", part)?;
        Ok(d)
    }
}

/// `restir.Renderer`'s native half (the Python class wraps it).
#[pyclass(name = "Renderer", module = "restir._restir")]
pub struct PyRenderer {
    session: Session,
}

/// The scene of a call: a loaded scene, or a path or bundled name to load.
fn scene_of(py: Python<'_>, scene: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyScene>> {
    match scene {
        Some(s) if s.is_instance_of::<PyScene>() => Ok(s.cast::<PyScene>()?.clone().unbind()),
        Some(s) if !s.is_none() => {
            let path: std::path::PathBuf = s.extract()?;
            Py::new(py, crate::load(py, Some(path))?)
        }
        _ => Py::new(py, crate::load(py, None)?),
    }
}

#[pymethods]
impl PyRenderer {
    #[new]
    #[pyo3(signature = (scene=None, **options))]
    fn new(
        py: Python<'_>,
        scene: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let argv = options::argv(options)?;
        let scene = scene_of(py, scene)?;
        let session = Session::new(py, scene.get(), &argv)?;
        Ok(Self { session })
    }

    /// A render of the renderer's settings (with `options`, if given, in place of the
    /// constructor's: every option but the scene's, env*, default_light and bvh).
    #[pyo3(signature = (**options))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = &mut self.session;
        let (args, settings) = match options {
            Some(o) if !o.is_empty() => {
                let (mut args, given) = options::parse(&options::argv(Some(o))?)?;
                args.scene = s.args.scene.clone();
                if scene_options(&args) != scene_options(&s.args) {
                    return Err(SettingsError::new_err(
                        "env, env_color, env_scale, env_rotation, default_light and bvh are \
                         the scene's: give them to Renderer(...), not to render()",
                    ));
                }
                let settings = args.settings().map_err(|e| classify(&e, Stage::Settings))?;
                warn(py, &given, &args, &settings)?;
                (args, settings)
            }
            _ => (s.args.clone(), s.still.clone()),
        };
        let out = s.render_afresh(py, &settings)?;
        s.finish(py, &args, &settings, out, None)
    }

    /// Renders `iterations` more iterations of the progressive image (the first call, or the
    /// first after `set_camera` or `render`, starts it).
    #[pyo3(signature = (iterations=1))]
    fn step(&mut self, py: Python<'_>, iterations: u32) -> PyResult<u32> {
        let s = &mut self.session;
        let first = s.accumulated;
        let settings = RenderSettings {
            spp: first + iterations.max(1),
            time_budget: None,
            ..s.still.clone()
        };
        let control = RenderControl {
            first_iteration: first,
            max_batch: 1,
        };
        match s.render(py, &settings, control) {
            Ok(out) => {
                s.accumulated = out.iterations;
                s.last = Some(out);
                Ok(s.accumulated)
            }
            Err(e) => {
                // Stopped part way (Ctrl-C), or failed: the image starts again.
                s.accumulated = 0;
                s.last = None;
                Err(e)
            }
        }
    }

    /// The progressive image so far (after `step`).
    fn image<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.session;
        let Some(out) = &s.last else {
            return Err(SettingsError::new_err(
                "no progressive image yet: call step() first",
            ));
        };
        let settings = RenderSettings {
            spp: s.accumulated,
            ..s.still.clone()
        };
        s.finish(py, &s.args, &settings, out.clone(), None)
    }

    /// Iterations accumulated by `step`.
    #[getter]
    fn iterations(&self) -> u32 {
        self.session.accumulated
    }

    /// Points the camera of the next renders: from `position` towards `target`, `up` up, a
    /// vertical field of view of `yfov` degrees (each None keeps the current one).
    #[pyo3(signature = (position=None, target=None, up=None, yfov=None))]
    fn set_camera(
        &mut self,
        position: Option<[f32; 3]>,
        target: Option<[f32; 3]>,
        up: Option<[f32; 3]>,
        yfov: Option<f32>,
    ) -> PyResult<()> {
        let s = &mut self.session;
        let c = s.prepared.renderer.camera();
        let position = position.map_or(c.position(), Vec3::from);
        let target = target.map_or(c.position() + c.forward(), Vec3::from);
        let up = up.map_or(c.up(), Vec3::from);
        let yfov = yfov.map_or(c.yfov, f32::to_radians);
        let forward = target - position;
        let length = forward.length();
        if !length.is_finite() || length <= 0.0 || forward.cross(up).length() <= 1e-6 * length {
            return Err(SettingsError::new_err(
                "the camera needs a target away from its position and an up not along the \
                 view direction",
            ));
        }
        if !yfov.is_finite() || yfov <= 0.0 || yfov >= std::f32::consts::PI {
            return Err(SettingsError::new_err(
                "yfov is the vertical field of view in degrees, between 0 and 180",
            ));
        }
        // Camera space: -Z forward, +Y up, +X right (a rigid transform).
        let f = forward.normalize();
        let r = f.cross(up).normalize();
        let u = r.cross(f);
        let world_from_camera = Mat4::from_cols(
            r.extend(0.0),
            u.extend(0.0),
            (-f).extend(0.0),
            position.extend(1.0),
        );
        s.prepared.renderer.set_camera(Camera {
            world_from_camera,
            yfov,
        });
        s.accumulated = 0;
        s.last = None;
        Ok(())
    }

    /// The camera of the next renders: position, forward, up, yfov_degrees.
    #[getter]
    fn camera(&self) -> String {
        frames::camera_json(&self.session.prepared.renderer.camera()).to_string()
    }

    /// Frame `frame` of the animation (`restir render --frames` for one frame): the camera
    /// at time frame / fps on its track, reusing the previous frame's reservoirs where
    /// temporal reuse is on and the previous render was the frame before.
    fn render_frame<'py>(&mut self, py: Python<'py>, frame: u32) -> PyResult<Bound<'py, PyDict>> {
        let s = &mut self.session;
        let err = |e: anyhow::Error| classify(&e, Stage::Settings);
        let mut settings = frames::frame_settings(&s.args).map_err(err)?;
        let fps = s.args.animation.fps().map_err(err)?;
        let track =
            frames::camera_track(&s.args, &s.prepared.scene, s.camera_path.clone()).map_err(err)?;
        let time = (f64::from(frame) / fps) as f32;
        let camera = track.camera_at(time);
        s.prepared.renderer.set_camera(camera);
        settings.frame = frame;
        let out = s.render_afresh(py, &settings)?;
        let extra = serde_json::json!({
            "frame": frame,
            "time": time,
            "camera": frames::camera_json(&camera),
        });
        let args = s.args.clone();
        s.finish(py, &args, &settings, out, Some(extra))
    }

    /// The frames of the `frames` option (first, last), None without it.
    #[getter]
    fn frame_range(&self) -> Option<(u32, u32)> {
        self.session
            .args
            .animation
            .frames
            .map(|f| (f.first, f.last))
    }
}

/// One render (a still, or with `frames` a list of frames).
#[pyfunction(name = "render")]
#[pyo3(signature = (scene=None, **options))]
pub fn render_scene<'py>(
    py: Python<'py>,
    scene: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut r = PyRenderer::new(py, scene, options)?;
    match r.frame_range() {
        Some((first, last)) => {
            let list = pyo3::types::PyList::empty(py);
            for f in first..=last {
                list.append(r.render_frame(py, f)?)?;
            }
            Ok(list.into_any())
        }
        None => Ok(r.render(py, None)?.into_any()),
    }
}
