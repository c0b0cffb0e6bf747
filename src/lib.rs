//! The `restir` command line as a library: rendering glTF scenes to EXR, the image writers,
//! and the command lines of the laboratory.
//!
//! - [`cli`]: the parser and the dispatch; [`args`]: the arguments of `render` and
//!   `experiments`, and the resampling arguments `compare` shares;
//! - one module per product subcommand: [`render`] (with [`frames`] and [`animation_args`]
//!   for `--frames`), [`bench_rays`], [`merge`];
//! - [`lab`]: the laboratory's subcommands (`compare`, `experiments`, `bench-equal-time`,
//!   `bench-animation`) as thin command lines (clap arguments and a call) over the lab crate,
//!   `restir_lab`, which holds their cores: the image metrics and block statistics, the
//!   comparison, the benches, the Mitsuba 3 runner and its cache, the tests' estimates and
//!   the randomized test scenes;
//! - [`scene`]: loading the scene; [`output`]: EXR, PNG and JSON files, [`output_path`]:
//!   their names' extensions; [`plots`]: the experiments' histograms;
//! - [`applicability`]: which render options apply to which method, and the warning for
//!   those given that do not.

pub mod animation_args;
pub mod applicability;
pub mod args;
pub mod bench_rays;
pub mod cli;
pub mod frames;
pub mod lab;
pub mod merge;
pub mod or_auto;
pub mod output;
pub mod output_path;
pub mod plots;
pub mod render;
pub mod scene;
