//! The `restir` command line as a library: rendering glTF scenes to EXR, the 1-D
//! experiments, the estimator comparison, and the image writers.
//!
//! - [`cli`]: the parser and the dispatch; [`args`]: the arguments of `render` and
//!   `experiments`, and the resampling arguments `compare` shares;
//! - one module per subcommand: [`render`] (with [`frames`] and [`animation_args`] for
//!   `--frames`), [`compare`], [`experiments`], [`bench_rays`], [`bench_equal_time`],
//!   [`bench_animation`], [`merge`];
//! - [`scene`]: loading the scene; [`output`]: EXR, PNG and JSON files; [`plots`]: the
//!   experiments' histograms.

pub mod animation_args;
pub mod args;
pub mod bench_animation;
pub mod bench_equal_time;
pub mod bench_rays;
pub mod cli;
pub mod compare;
pub mod experiments;
pub mod frames;
pub mod merge;
pub mod or_auto;
pub mod output;
pub mod plots;
pub mod render;
pub mod scene;
