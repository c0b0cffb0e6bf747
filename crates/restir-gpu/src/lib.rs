//! restir's GPU renderer on wgpu: the headless context, the scene and frame buffers, the
//! passes as data (descriptors, reflected layouts, a schedule built from the settings) and the
//! frame loop that records them. docs/DESIGN.md, "Architecture", has the picture.

pub mod accel;
pub mod block_tiles;
pub mod constants;
pub mod context;
pub mod contract;
pub mod frame;
pub mod kernel;
pub mod layout;
pub mod light_bvh;
pub mod output;
pub mod passes;
pub mod ping_pong;
pub mod pipeline;
pub mod pipeline_cache;
pub mod pipelines;
pub mod raytrace;
pub mod reflect;
pub mod renderer;
pub mod scene_buffers;
pub mod schedule;
pub mod settings;
pub mod shaders;
pub mod specialization;
pub mod temporal;
#[cfg(feature = "testing")]
pub mod testing;
pub mod tiles;
pub mod timing;

pub use context::{GpuContext, GpuError};
pub use renderer::{RayCounts, RenderControl, RenderOutput, Renderer};
pub use restir_math::gris::BiasMode;
#[cfg(feature = "testing")]
pub use settings::PlantedBias;
pub use settings::{
    LightSampler, Method, NeeStrategy, RenderSettings, RestirSettings, SettingsError, Shading,
    Visibility,
};
pub use tiles::{Region, TilePlan};
