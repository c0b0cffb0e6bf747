//! The `restir` command line as a library: rendering glTF scenes to EXR, the 1-D
//! experiments, the estimator comparison, and the image writers.
//!
//! - [`cli`]: the parser and the dispatch; [`args`]: the arguments of `render` and
//!   `experiments`, and the resampling arguments `compare` shares;
//! - one module per subcommand: [`render`] (with [`frames`] and [`animation_args`] for
//!   `--frames`), [`compare`], [`experiments`], [`bench_rays`], [`bench_equal_time`],
//!   [`bench_animation`], [`merge`];
//! - [`scene`]: loading the scene; [`output`]: EXR, PNG and JSON files, [`output_path`]:
//!   their names' extensions; [`plots`]: the experiments' histograms;
//! - [`applicability`]: which render options apply to which method, and the warning for
//!   those given that do not.

pub mod animation_args;
pub mod applicability;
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
pub mod output_path;
pub mod plots;
pub mod render;
pub mod scene;
