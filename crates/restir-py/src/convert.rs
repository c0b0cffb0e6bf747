//! Images between Rust and numpy: a render's output as float32 arrays that numpy owns (moved,
//! not copied, where the layout allows), and the EXR files of `restir.write_exr` and
//! `restir.read_exr`.

use exr::prelude::*;
use numpy::{ndarray::Array, IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::{prelude::*, types::PyDict};
use restir_gpu::RenderOutput;

use crate::SettingsError;

/// `Vec<[f32; N]>` as the flat `Vec<f32>` of the same memory, without copying.
fn flatten<const N: usize>(v: Vec<[f32; N]>) -> Vec<f32> {
    let mut v = std::mem::ManuallyDrop::new(v);
    let (ptr, len, cap) = (v.as_mut_ptr(), v.len(), v.capacity());
    // SAFETY: [f32; N] is N f32s with f32's alignment and no padding, so the allocation of
    // `cap` arrays is one of `cap * N` f32s, with the same layout (size and alignment) that
    // the allocator was given; the first `len * N` are initialised.
    unsafe { Vec::from_raw_parts(ptr.cast::<f32>(), len * N, cap * N) }
}

/// An (H, W, C) float32 array owning `data` (H * W * C values, row-major).
fn array<'py>(
    py: Python<'py>,
    data: Vec<f32>,
    shape: (usize, usize, usize),
) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(shape, data)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// The arrays of `out`: radiance (H, W, 3, a view of the RGBA pixels), and with `aovs` albedo and normal (H, W, 3),
/// depth (H, W) and, where the render reused the previous frame, motion (H, W, 2); the
/// others None. Consumes `out`'s buffers.
pub fn image_dict<'py>(
    py: Python<'py>,
    out: RenderOutput,
    aovs: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (h, w) = (out.height as usize, out.width as usize);
    let d = PyDict::new(py);
    // RGB as a view of the RGBA buffer (strides 16 W, 16, 4 bytes): no copy, so no fresh
    // pages to fault in (a copy of a 1080p image took about 20 ms on a loaded machine).
    let rgba = array(py, flatten(out.mean), (h, w, 4))?;
    let rgb = pyo3::types::PySlice::new(py, 0, 3, 1);
    d.set_item("radiance", rgba.get_item((py.Ellipsis(), rgb))?)?;
    d.set_item("variance", array(py, flatten(out.variance), (h, w, 3))?)?;
    if aovs {
        d.set_item("albedo", array(py, flatten(out.albedo), (h, w, 3))?)?;
        d.set_item("normal", array(py, flatten(out.normal), (h, w, 3))?)?;
        let depth = Array::from_shape_vec((h, w), out.depth)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        d.set_item("depth", depth.into_pyarray(py))?;
        if !out.motion.is_empty() {
            d.set_item("motion", array(py, flatten(out.motion), (h, w, 2))?)?;
        }
    }
    d.set_item("iterations", out.iterations)?;
    d.set_item("origin", (out.origin[0], out.origin[1]))?;
    d.set_item("full_size", (out.full_width, out.full_height))?;
    Ok(d)
}

/// An (H, W, C) float32 array's values, checked to be C channels of an H x W image.
fn pixels<const C: usize>(
    name: &str,
    a: Option<PyReadonlyArrayDyn<'_, f32>>,
    (h, w): (usize, usize),
) -> PyResult<Option<Vec<[f32; C]>>> {
    let Some(a) = a else { return Ok(None) };
    let shape = a.shape();
    if shape != [h, w, C] {
        return Err(SettingsError::new_err(format!(
            "{name} must be a float32 array of shape ({h}, {w}, {C}), not {shape:?}"
        )));
    }
    let a = a.as_array();
    let mut out = Vec::with_capacity(h * w);
    for y in 0..h {
        for x in 0..w {
            out.push(std::array::from_fn(|c| a[[y, x, c]]));
        }
    }
    Ok(Some(out))
}

/// Writes an EXR as `restir render` does: RGBA radiance (A = 1), the AOV channels given, the
/// settings attribute and the iterations.
#[pyfunction]
#[pyo3(signature = (path, radiance, albedo=None, normal=None, depth=None, motion=None, iterations=0, settings_json="{}", origin=(0, 0), full_size=None))]
#[allow(clippy::too_many_arguments)]
pub fn write_exr(
    py: Python<'_>,
    path: std::path::PathBuf,
    radiance: PyReadonlyArrayDyn<'_, f32>,
    albedo: Option<PyReadonlyArrayDyn<'_, f32>>,
    normal: Option<PyReadonlyArrayDyn<'_, f32>>,
    depth: Option<PyReadonlyArrayDyn<'_, f32>>,
    motion: Option<PyReadonlyArrayDyn<'_, f32>>,
    iterations: u32,
    settings_json: &str,
    origin: (u32, u32),
    full_size: Option<(u32, u32)>,
) -> PyResult<()> {
    let shape = radiance.shape().to_vec();
    let (h, w) = match shape[..] {
        [h, w, 3] | [h, w, 4] => (h, w),
        _ => {
            return Err(SettingsError::new_err(format!(
                "the radiance must be a float32 array of shape (H, W, 3) or (H, W, 4), not \
                 {shape:?}"
            )))
        }
    };
    let r = radiance.as_array();
    let mut mean = Vec::with_capacity(h * w);
    for y in 0..h {
        for x in 0..w {
            let a = if shape[2] == 4 { r[[y, x, 3]] } else { 1.0 };
            mean.push([r[[y, x, 0]], r[[y, x, 1]], r[[y, x, 2]], a]);
        }
    }
    let albedo = pixels::<3>("albedo", albedo, (h, w))?;
    let normal = pixels::<3>("normal", normal, (h, w))?;
    let motion = pixels::<2>("motion", motion, (h, w))?;
    let depth = match depth {
        None => None,
        Some(d) if d.shape() == [h, w] => Some(d.as_array().iter().copied().collect()),
        Some(d) => {
            return Err(SettingsError::new_err(format!(
                "depth must be a float32 array of shape ({h}, {w}), not {:?}",
                d.shape()
            )))
        }
    };
    let aovs = albedo.is_some() || normal.is_some() || depth.is_some();
    let n = h * w;
    let (full_width, full_height) = full_size.unwrap_or((w as u32, h as u32));
    let out = RenderOutput {
        width: w as u32,
        height: h as u32,
        full_width,
        full_height,
        origin: [origin.0, origin.1],
        iterations,
        mean,
        variance: Vec::new(),
        albedo: albedo.unwrap_or_else(|| vec![[0.0; 3]; n]),
        normal: normal.unwrap_or_else(|| vec![[0.0; 3]; n]),
        depth: depth.unwrap_or_else(|| vec![0.0; n]),
        rays: Default::default(),
        gpu_ms: Default::default(),
        render_seconds: 0.0,
        compile_seconds: 0.0,
        tiles: None,
        pixel_iterations: 0,
        motion: motion.unwrap_or_default(),
        history_inputs: Vec::new(),
    };
    py.detach(|| restir::output::write_exr(&path, &out, aovs, settings_json))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{e:#}")))
}

/// Reads the first layer of an EXR: a dict of its channels as (H, W) float32 arrays by name,
/// and its text attributes (`restir.settings`, `restir.iterations`).
#[pyfunction]
pub fn read_exr<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let image = py
        .detach(|| {
            read()
                .no_deep_data()
                .largest_resolution_level()
                .all_channels()
                .first_valid_layer()
                .all_attributes()
                .from_file(&path)
        })
        .map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!(
                "cannot read {} as an OpenEXR image: {e}",
                path.display()
            ))
        })?;
    let layer = image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let channels = PyDict::new(py);
    for c in layer.channel_data.list {
        let values: Vec<f32> = c.sample_data.values_as_f32().collect();
        let a = Array::from_shape_vec((h, w), values)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        channels.set_item(c.name.to_string(), a.into_pyarray(py))?;
    }
    let attributes = PyDict::new(py);
    for (name, value) in &layer.attributes.other {
        if let AttributeValue::Text(t) = value {
            let text = String::from_utf8_lossy(t.bytes()).into_owned();
            attributes.set_item(name.to_string(), text)?;
        }
    }
    let d = PyDict::new(py);
    d.set_item("channels", channels)?;
    d.set_item("attributes", attributes)?;
    let pos = layer.attributes.layer_position;
    d.set_item("origin", (pos.0, pos.1))?;
    let display = image.attributes.display_window.size;
    d.set_item("full_size", (display.width(), display.height()))?;
    Ok(d)
}

/// Seconds that [`image_dict`] takes for a `width` x `height` render with AOVs (the mean of
/// `repeats`), on a synthetic output: what `restir.render` adds to the render for the arrays.
#[pyfunction]
pub fn conversion_seconds(py: Python<'_>, width: u32, height: u32, repeats: u32) -> PyResult<f64> {
    let n = (width * height) as usize;
    let mut total = 0.0;
    for _ in 0..repeats.max(1) {
        let out = RenderOutput {
            width,
            height,
            full_width: width,
            full_height: height,
            origin: [0, 0],
            iterations: 1,
            mean: vec![[0.5; 4]; n],
            variance: vec![[0.1; 3]; n],
            albedo: vec![[0.2; 3]; n],
            normal: vec![[0.3; 3]; n],
            depth: vec![1.0; n],
            rays: Default::default(),
            gpu_ms: Default::default(),
            render_seconds: 0.0,
            compile_seconds: 0.0,
            tiles: None,
            pixel_iterations: 0,
            motion: Vec::new(),
            history_inputs: Vec::new(),
        };
        let t = std::time::Instant::now();
        let d = image_dict(py, out, true)?;
        total += t.elapsed().as_secs_f64();
        drop(d);
    }
    Ok(total / repeats.max(1) as f64)
}
