//! The passes: one descriptor per WGSL file `shaders/passes/<name>.wgsl`, whose `main` is the
//! entry point. The name is the same everywhere: file, pipeline label, timing span, bench
//! group, `--stats-json` key. What a pass reads and writes, and its workgroup shape, are
//! reflected from its WGSL ([`crate::reflect`]); the frame's schedule
//! ([`crate::schedule`]) says which buffer each of its bindings gets. Adding a pass is one
//! WGSL file, one descriptor here, and its steps in the schedule.

/// A compute pass of the frame.
#[derive(Debug, PartialEq, Eq)]
pub struct Pass {
    pub name: &'static str,
    /// The WGSL source, before composition.
    pub source: &'static str,
    /// What it computes, in a line (the WGSL file's header has the equation).
    pub summary: &'static str,
}

/// The entry point of every pass.
pub const ENTRY_POINT: &str = "main";

pub const PRIMARY_RAYS: Pass = Pass {
    name: "primary_rays",
    source: crate::pass_source!("primary_rays"),
    summary: "one camera ray per pixel -> the G-buffer",
};
pub const NEE: Pass = Pass {
    name: "nee",
    source: crate::pass_source!("nee"),
    summary: "one power-sampled light sample and a shadow ray per pixel",
};
pub const INITIAL_RIS: Pass = Pass {
    name: "initial_ris",
    source: crate::pass_source!("initial_ris"),
    summary: "M light candidates per pixel through a weighted reservoir",
};
pub const VISIBILITY: Pass = Pass {
    name: "visibility",
    source: crate::pass_source!("visibility"),
    summary: "a shadow ray for the selected sample; W = 0 when occluded",
};
pub const ITERATION_REUSE: Pass = Pass {
    name: "iteration_reuse",
    source: crate::pass_source!("iteration_reuse"),
    summary: "generalised RIS with the previous iteration's final reservoirs",
};
pub const SPATIAL_REUSE: Pass = Pass {
    name: "spatial_reuse",
    source: crate::pass_source!("spatial_reuse"),
    summary: "generalised RIS with K random neighbours in a disk",
};
pub const SHADE: Pass = Pass {
    name: "shade",
    source: crate::pass_source!("shade"),
    summary: "the pixel's estimate from its final reservoir",
};
pub const ACCUMULATE: Pass = Pass {
    name: "accumulate",
    source: crate::pass_source!("accumulate"),
    summary: "running mean and variance of the estimates, and the AOVs",
};

/// Every pass, in the order restir records them.
pub const ALL: &[&Pass] = &[
    &PRIMARY_RAYS,
    &NEE,
    &INITIAL_RIS,
    &VISIBILITY,
    &ITERATION_REUSE,
    &SPATIAL_REUSE,
    &SHADE,
    &ACCUMULATE,
];

/// The pass named `name`.
pub fn by_name(name: &str) -> Option<&'static Pass> {
    ALL.iter().copied().find(|p| p.name == name)
}
