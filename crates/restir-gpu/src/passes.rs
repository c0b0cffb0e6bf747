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

/// `pass!(CONST, "name", "summary")`: the descriptor of `shaders/passes/<name>.wgsl`.
macro_rules! pass {
    ($constant:ident, $name:literal, $summary:literal) => {
        pub const $constant: Pass = Pass {
            name: $name,
            source: crate::pass_source!($name),
            summary: $summary,
        };
    };
}

pass!(
    PRIMARY_RAYS,
    "primary_rays",
    "one camera ray per pixel -> the G-buffer"
);
pass!(
    NEE,
    "nee",
    "a light sample and a cosine BSDF sample per pixel, combined by MIS"
);
pass!(
    INITIAL_RIS,
    "initial_ris",
    "M light candidates per pixel through a weighted reservoir"
);
pass!(
    VISIBILITY,
    "visibility",
    "a shadow ray for the selected sample; W = 0 when occluded"
);
pass!(
    ITERATION_REUSE,
    "iteration_reuse",
    "generalised RIS with the previous iteration's final reservoirs"
);
pass!(
    SPATIAL_REUSE,
    "spatial_reuse",
    "generalised RIS with K random neighbours in a disk"
);
pass!(
    SHADE,
    "shade",
    "the pixel's estimate from its final reservoir"
);
pass!(
    ACCUMULATE,
    "accumulate",
    "running mean and variance of the estimates, and the AOVs"
);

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
