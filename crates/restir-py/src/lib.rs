//! `restir._restir`, the extension module of the Python package `restir` (its Python half is
//! `python/restir/__init__.py`): scenes, renders and renderers over the CLI's own code, the
//! keywords of a render read from the CLI's clap definition ([`options`]), the images as
//! numpy arrays ([`convert`]), the errors as exceptions ([`errors`]). The GIL is released
//! while the GPU works; Ctrl-C stops a render after its current iteration.

pub mod convert;
pub mod errors;
pub mod options;
pub mod session;

use std::{
    path::PathBuf,
    sync::{Arc, Mutex},
};

use pyo3::{create_exception, prelude::*};
use restir_gpu::GpuContext;
use restir_scene::{LoadTimes, Scene};

create_exception!(
    _restir,
    SceneError,
    pyo3::exceptions::PyException,
    "The scene could not be loaded or rendered (a missing or malformed file, a scene with \
     nothing to render)."
);
create_exception!(
    _restir,
    SettingsError,
    pyo3::exceptions::PyValueError,
    "A render option is invalid: its value, or its combination with others (the CLI's \
     message)."
);
create_exception!(
    _restir,
    DeviceError,
    pyo3::exceptions::PyRuntimeError,
    "The Vulkan device failed or cannot do what was asked (no adapter, a buffer over its \
     limits, a lost device)."
);

/// The process's one device, made at the first render and reused by every later one.
static CONTEXT: Mutex<Option<Arc<GpuContext>>> = Mutex::new(None);

/// The process's device (created on first use; a failure is retried by the next call).
pub fn context() -> anyhow::Result<Arc<GpuContext>> {
    let mut slot = CONTEXT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(ctx) = slot.as_ref() {
        return Ok(ctx.clone());
    }
    let ctx = Arc::new(GpuContext::new()?);
    *slot = Some(ctx.clone());
    Ok(ctx)
}

/// A loaded scene: what `restir.load` returns.
#[pyclass(name = "Scene", module = "restir", frozen)]
pub struct PyScene {
    pub scene: Scene,
    pub times: LoadTimes,
    /// Wall seconds the load took.
    pub load_seconds: f64,
    /// The file (None: the bundled Cornell box), or a bundled scene's file name.
    pub path: Option<PathBuf>,
}

/// The bundled scenes by name: `restir generate-assets` writes them to assets/.
fn bundled(name: &str) -> Option<String> {
    restir_scene::generate::bundled_assets()
        .into_iter()
        .find(|(file, _)| file.strip_suffix(".gltf") == Some(name))
        .map(|(_, text)| text)
}

/// Loads a glTF scene (.gltf or .glb), a bundled scene by name (cornell-box, cornell-box-4,
/// cornell-box-13, many-lights, city, sphere-grid), or, given nothing, the bundled Cornell
/// box that `restir render` draws without a scene. Raises SceneError with the CLI's message.
#[pyfunction]
#[pyo3(signature = (path=None))]
fn load(py: Python<'_>, path: Option<PathBuf>) -> PyResult<PyScene> {
    let start = std::time::Instant::now();
    let name = path.as_ref().and_then(|p| p.to_str()).map(str::to_owned);
    let bundled_text = match (&path, &name) {
        (Some(p), Some(n)) if !p.exists() && n != "cornell-box" => bundled(n),
        _ => None,
    };
    let default_box =
        name.as_deref() == Some("cornell-box") && !PathBuf::from("cornell-box").exists();
    let (loaded, shown) = py.detach(|| match (&bundled_text, default_box) {
        (Some(text), _) => (
            restir_scene::load_slice_timed(text.as_bytes(), None)
                .map_err(anyhow::Error::from)
                .map_err(|e| {
                    e.context(format!(
                        "loading the bundled {}",
                        name.clone().unwrap_or_default()
                    ))
                }),
            path.clone().map(|p| p.with_extension("gltf")),
        ),
        (None, true) => (restir::scene::load_scene_timed(None), None),
        (None, false) => (
            restir::scene::load_scene_timed(path.as_deref()),
            path.clone(),
        ),
    });
    let (scene, times) = loaded.map_err(|e| errors::classify(&e, errors::Stage::Scene))?;
    Ok(PyScene {
        scene,
        times,
        load_seconds: start.elapsed().as_secs_f64(),
        path: shown,
    })
}

#[pymethods]
impl PyScene {
    /// The triangles' vertex positions, an (N, 3, 3) float32 array.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f32> = self
            .scene
            .triangles
            .iter()
            .flat_map(|t| t.positions.iter().flat_map(|p| p.to_array()))
            .collect();
        let a = numpy::ndarray::Array::from_shape_vec((self.scene.triangles.len(), 3, 3), flat)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        Ok(numpy::IntoPyArray::into_pyarray(a, py).into_any())
    }

    /// The number of lights the renderer samples (emissive triangles and punctual lights),
    /// as `--stats-json` counts them (before `default_light` adds one).
    #[getter]
    fn lights(&self) -> usize {
        restir_scene::lights::LightTable::build(&self.scene).len()
    }

    /// The scene's camera (the file's first, or the default one looking at the bounds) as a
    /// list of one dict: position, forward, up, yfov_degrees.
    #[getter]
    fn cameras<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let json = restir::frames::camera_json(&self.scene.camera).to_string();
        Ok(vec![py.import("json")?.call_method1("loads", (json,))?])
    }

    /// The bounds of the triangles: ((min x, y, z), (max x, y, z)).
    #[getter]
    fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let b = self.scene.bounds();
        (b.min.to_array(), b.max.to_array())
    }

    /// The loader's warnings (what it skipped or approximated).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.scene.warnings.clone()
    }

    /// The file it was loaded from (None: the bundled Cornell box).
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "restir.Scene({}: {} triangles, {} lights)",
            restir::scene::scene_name(self.path.as_deref()),
            self.scene.triangles.len(),
            self.lights()
        )
    }
}

/// Removes the runtime folder that the import made for Mesa, if it made one.
#[pyfunction]
fn _cleanup() {
    if let Some(dir) = RUNTIME_DIR.lock().unwrap_or_else(|e| e.into_inner()).take() {
        let _ = std::fs::remove_dir_all(dir);
    }
}

static RUNTIME_DIR: Mutex<Option<PathBuf>> = Mutex::new(None);

#[pymodule]
fn _restir(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Mesa's warning about a missing XDG_RUNTIME_DIR, as the CLI avoids it: before any
    // device exists.
    *RUNTIME_DIR.lock().unwrap_or_else(|e| e.into_inner()) = restir::cli::ensure_xdg_runtime_dir();
    let py = m.py();
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("SettingsError", py.get_type::<SettingsError>())?;
    m.add("DeviceError", py.get_type::<DeviceError>())?;
    m.add_class::<PyScene>()?;
    m.add_class::<session::PyRenderer>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(session::render_scene, m)?)?;
    m.add_function(wrap_pyfunction!(options::render_options, m)?)?;
    m.add_function(wrap_pyfunction!(options::command_line, m)?)?;
    m.add_function(wrap_pyfunction!(convert::write_exr, m)?)?;
    m.add_function(wrap_pyfunction!(convert::read_exr, m)?)?;
    m.add_function(wrap_pyfunction!(convert::conversion_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(_cleanup, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
