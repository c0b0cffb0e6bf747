//! The module's exceptions from the CLI's errors: the message is what `restir render` prints
//! after `error: `, the class says what went wrong (the scene, the settings or the device).

use pyo3::PyErr;
use restir_gpu::GpuError;

use crate::{DeviceError, SceneError, SettingsError};

/// What an error is about, where its type does not say.
#[derive(Clone, Copy, Debug)]
pub enum Stage {
    Scene,
    Settings,
    Device,
}

/// `e` as the exception of its kind (else of `stage`), with the CLI's message.
pub fn classify(e: &anyhow::Error, stage: Stage) -> PyErr {
    let message = format!("{e:#}");
    let kind = e.chain().find_map(|cause| {
        if let Some(g) = cause.downcast_ref::<GpuError>() {
            return Some(match g {
                GpuError::EmptyScene | GpuError::BvhTooDeep { .. } => Stage::Scene,
                GpuError::Continuation(_) => Stage::Settings,
                _ => Stage::Device,
            });
        }
        if cause.is::<restir_gpu::SettingsError>() {
            return Some(Stage::Settings);
        }
        if cause.is::<restir_scene::SceneError>() {
            return Some(Stage::Scene);
        }
        None
    });
    match kind.unwrap_or(stage) {
        Stage::Scene => SceneError::new_err(message),
        Stage::Settings => SettingsError::new_err(message),
        Stage::Device => DeviceError::new_err(message),
    }
}
