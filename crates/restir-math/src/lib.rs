//! CPU reference of the sampling math that restir's WGSL passes run: the PCG rng, the alias
//! table, weighted reservoir sampling, RIS and generalised RIS with every bias-correction
//! mode, and the founding document's 1-D experiments. No GPU code lives here; the GPU tests
//! use it as their reference.

pub mod alias;
pub mod brdf;
pub mod experiments;
pub mod gris;
pub mod reservoir;
pub mod rng;

pub use alias::{AliasError, AliasTable};
pub use gris::{combine, mis_weight, BiasMode, GrisInput, ParseBiasModeError};
pub use reservoir::Reservoir;
pub use rng::{pcg_hash, Pcg32};
