//! restir's GPU renderer on wgpu: the headless context, the scene and frame buffers, one
//! module per WGSL pass, and the frame loop that chains them.

pub mod bindings;
pub mod context;
pub mod layout;
pub mod passes;
pub mod renderer;
pub mod reservoirs;
pub mod scene_buffers;
pub mod shaders;
pub mod testing;
pub mod timing;

pub use context::{GpuContext, GpuError};
pub use renderer::{
    Method, PlantedBias, RenderOutput, RenderSettings, Renderer, SettingsError, Shading,
};
pub use restir_math::gris::BiasMode;
