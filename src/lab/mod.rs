//! The laboratory's subcommands: the command lines (clap) over the lab crate
//! ([`restir_lab`]), which holds the comparison, the benches' cores, the metrics and the
//! Mitsuba runner.
//!
//! - [`compare`]: `restir compare`;
//! - [`bench_equal_time`]: `restir bench-equal-time`, and the parsing of a bench method's
//!   `restir render` arguments that both benches use;
//! - [`bench_animation`]: `restir bench-animation`;
//! - [`experiments`]: `restir experiments` (the founding document's 1-D experiments, which
//!   live in `restir_math::experiments`).

pub mod bench_animation;
pub mod bench_equal_time;
pub mod compare;
pub mod experiments;
