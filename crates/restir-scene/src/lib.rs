//! glTF 2.0 -> the flat world-space [`Scene`] restir renders: triangles with baked node
//! transforms, metallic-roughness materials, textures, KHR_lights_punctual lights, a camera;
//! plus the power-proportional light table, the equirectangular environment light and the
//! generator of the bundled assets.

pub mod animation;
pub mod color;
pub mod environment;
pub mod error;
pub mod generate;
pub mod gltf_writer;
pub mod keyframes;
pub mod light_bvh;
pub mod lights;
pub mod load;
mod mip;
pub mod scene;

pub use environment::{Environment, EnvironmentError};
pub use error::SceneError;
pub use load::{
    load_path, load_path_timed, load_slice, load_slice_timed, LoadTimes, SUPPORTED_EXTENSIONS,
};
pub use scene::*;
