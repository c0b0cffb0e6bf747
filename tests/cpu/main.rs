//! The tests that need no GPU: the source tree's shape, DESIGN.md's code map against the
//! tree, the README's length and USAGE's defaults against `--help`, the region EXRs and
//! `restir merge` on synthetic images, and the Mitsuba converter's closed forms. One binary
//! (one link, one process) for all of them.

#[path = "../common/mod.rs"]
mod common;

mod docs_map;
mod merge;
mod mitsuba_converter;
mod readme_defaults;
mod structure;
