//! The functional GPU tests, one module per topic, sharing one device (`common::gpu()`):
//! closed forms, the BVH traversals, the kernels, materials, the CLI end to end, tiles,
//! hardware ray queries, the benches at tiny sizes. A machine without a
//! Vulkan adapter fails them loudly; none is skipped.

#[path = "../common/mod.rs"]
mod common;

mod adapter;
mod bench_animation;
mod bench_equal_time;
mod brdf;
mod bvh_traversal;
mod cli;
mod cli_animation;
mod cli_environment;
mod cli_generate;
mod cli_papercuts;
mod closed_form;
mod compressed_render;
mod environment;
mod hw;
mod kernels;
mod light_bvh_gpu;
mod materials;
mod paths;
mod pipeline_cache;
mod rays;
mod samples;
mod shading;
mod specialization;
mod tile_parts;
mod tiles;
