//! The `restir` command line as a library: rendering glTF scenes to EXR, the 1-D
//! experiments, the estimator comparison, and the image writers.

pub mod cli;
pub mod compare;
pub mod output;
pub mod plots;
