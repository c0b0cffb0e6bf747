//! glTF 2.0 -> the flat world-space [`Scene`] restir renders: triangles with baked node
//! transforms, metallic-roughness materials, textures, KHR_lights_punctual lights, a camera;
//! plus the power-proportional light table and the generator of the bundled assets.

pub mod scene;

pub use scene::*;
