//! The scene crate's integration tests in one binary: loading glTF (and its errors, leniency
//! and compressed forms), the bundled assets and Khronos samples, lights and the light BVH,
//! animation keyframes and camera paths, mip maps.

#[path = "../common/mod.rs"]
mod common;

mod animation;
mod assets;
mod camera_path;
mod compressed;
mod errors;
mod ktx2;
mod lenient;
mod light_bvh;
mod lights;
mod load;
mod mip;
mod samples;
