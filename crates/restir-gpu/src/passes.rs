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
    pub dispatch: Dispatch,
}

/// How many invocations a pass runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dispatch {
    /// One per pixel of the image.
    PerPixel,
    /// This many, in 1-D rows of workgroups (the shader indexes them by workgroup and
    /// local invocation index).
    Threads(u32),
    /// One workgroup per image block that the frame's buffers touch
    /// ([`crate::block_tiles::BlockGrid`]).
    PerBlock,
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
            dispatch: Dispatch::PerPixel,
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
    TEMPORAL_REUSE,
    "temporal_reuse",
    "generalised RIS with the previous frame's final reservoirs, back-projected"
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

pass!(
    PATH_START,
    "path_start",
    "a BSDF-sampled direction at the first hit starts each pixel's path"
);
pub const PATH_ARGS: Pass = Pass {
    name: "path_args",
    source: crate::pass_source!("path_args"),
    summary: "the indirect dispatch arguments of a bounce's path and shadow queues",
    dispatch: Dispatch::Threads(1),
};
pass!(
    PATH_EXTEND,
    "path_extend",
    "the closest hit of each queued path ray"
);
pass!(
    PATH_SHADE,
    "path_shade",
    "emission with MIS at each path vertex, a light sample and a BSDF sample, Russian roulette"
);
pass!(
    PATH_SHADOW,
    "path_shadow",
    "the shadow rays of the path vertices' light samples"
);

pub const LIGHT_TILES: Pass = Pass {
    name: "light_tiles",
    source: crate::pass_source!("light_tiles"),
    summary: "presampled tiles of light samples from the power pmf",
    dispatch: Dispatch::Threads(
        crate::constants::LIGHT_TILE_COUNT * crate::constants::LIGHT_TILE_SIZE,
    ),
};

pub const LIGHT_BLOCK_TILES: Pass = Pass {
    name: "light_block_tiles",
    source: crate::pass_source!("light_block_tiles"),
    summary: "a tile of light samples per image block, from the light BVH at the block's representative surface mixed with the power pmf",
    dispatch: Dispatch::PerBlock,
};

/// Every pass, in the order restir records them.
pub const ALL: &[&Pass] = &[
    &PRIMARY_RAYS,
    &NEE,
    &LIGHT_TILES,
    &LIGHT_BLOCK_TILES,
    &INITIAL_RIS,
    &VISIBILITY,
    &TEMPORAL_REUSE,
    &ITERATION_REUSE,
    &SPATIAL_REUSE,
    &SHADE,
    &PATH_START,
    &PATH_ARGS,
    &PATH_EXTEND,
    &PATH_SHADE,
    &PATH_SHADOW,
    &ACCUMULATE,
];

/// The pass named `name`.
pub fn by_name(name: &str) -> Option<&'static Pass> {
    ALL.iter().copied().find(|p| p.name == name)
}
