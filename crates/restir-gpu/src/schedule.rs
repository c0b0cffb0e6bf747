//! The frame as data: the steps of one iteration, built from the settings. Each dispatch step
//! names a pass and the buffer each of its pass-specific bindings gets; the scene's and the
//! frame's bindings are found by name ([`default_resource`]). Recording, timing spans, the
//! `--stats-json` pass names and the benches all walk this list.
//!
//! - `nee`:    primary_rays -> nee -> accumulate
//! - `ris`:    primary_rays -> initial_ris -> visibility -> shade -> accumulate
//! - `restir`: primary_rays -> initial_ris -> visibility -> [temporal_reuse | iteration_reuse]
//!   -> spatial_reuse x N -> shade -> accumulate, then the final reservoirs are copied to the
//!   history. iteration_reuse runs from the second iteration on (the first has no history),
//!   so the first iteration's schedule differs from the others'; with reuse across frames
//!   (`temporal`), temporal_reuse runs in the first iteration of every frame and
//!   iteration_reuse in the others (the history's chain runs through every iteration).
//! - with `max_depth` N >= 2, before accumulate: path_start, then per bounce path_args ->
//!   [path_shadow of the bounce before] -> path_extend -> path_shade ([`path_steps`]).

use crate::{
    passes::{self, Pass},
    pipeline::ResourceKind,
    settings::{Method, RenderSettings, Visibility},
};

/// A buffer of the scene or the frame, as the schedule names it. `Surfaces` is this
/// iteration's G-buffer and `PreviousSurfaces` the last iteration's (the frame swaps the two
/// each iteration).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Res {
    Triangles,
    TriangleAttributes,
    BvhNodes,
    CwbvhNodes,
    /// The hardware ray queries' TLAS (BvhLayout::Hw).
    SceneTlas,
    Materials,
    Lights,
    AliasTable,
    Texels,
    TextureInfos,
    TriangleTangents,
    TriangleUv1,
    EnvironmentTexels,
    EnvironmentCdf,
    LightBvhNodes,
    LightBvhLights,
    FrameUniforms,
    Surfaces,
    PreviousSurfaces,
    Radiance,
    Accumulators,
    Status,
    ReservoirsA,
    ReservoirsB,
    ReservoirsHistory,
    /// temporal_reuse's per-pixel output: motion x, y, history admitted, surface flag.
    TemporalOut,
    LightTiles,
    /// The path tracer's queues of paths (ping-pong between bounces) and of shadow rays, and
    /// their counters.
    PathsA,
    PathsB,
    ShadowRays,
    PathCounts,
    /// The indirect dispatch arguments of the path passes (written by path_args).
    PathDispatch,
    /// The constants of spatial pass k.
    PassUniforms(u32),
}

impl Res {
    /// What kind of buffer it is and its element size: what a binding of it must declare.
    pub fn layout(self) -> (ResourceKind, u32) {
        use crate::layout::*;
        let size = |n: usize| n as u32;
        match self {
            Res::Triangles => (ResourceKind::Storage, size(size_of::<Triangle>())),
            Res::TriangleAttributes => {
                (ResourceKind::Storage, size(size_of::<TriangleAttributes>()))
            }
            Res::BvhNodes => (ResourceKind::Storage, size(size_of::<BvhNode>())),
            Res::CwbvhNodes => (ResourceKind::Storage, size(size_of::<CwbvhNode>())),
            Res::SceneTlas => (ResourceKind::AccelerationStructure, 0),
            Res::Materials => (ResourceKind::Storage, size(size_of::<Material>())),
            Res::Lights => (ResourceKind::Storage, size(size_of::<Light>())),
            Res::AliasTable => (ResourceKind::Storage, size(size_of::<AliasEntry>())),
            Res::Texels => (ResourceKind::Storage, 4),
            Res::TextureInfos => (ResourceKind::Storage, size(size_of::<TextureInfo>())),
            Res::TriangleTangents | Res::TriangleUv1 | Res::EnvironmentTexels => {
                (ResourceKind::Storage, 16)
            }
            Res::EnvironmentCdf => (ResourceKind::Storage, 4),
            Res::LightBvhNodes => (ResourceKind::Storage, size(size_of::<LightBvhNode>())),
            Res::LightBvhLights => (ResourceKind::Storage, 8),
            Res::FrameUniforms => (
                ResourceKind::Uniform { dynamic: true },
                size(size_of::<FrameUniforms>()),
            ),
            Res::Surfaces | Res::PreviousSurfaces => {
                (ResourceKind::Storage, size(size_of::<PackedSurface>()))
            }
            Res::Radiance => (ResourceKind::Storage, 16),
            Res::Accumulators => (ResourceKind::Storage, size(size_of::<Accumulator>())),
            Res::Status => (ResourceKind::Storage, size(size_of::<Status>())),
            Res::ReservoirsA | Res::ReservoirsB | Res::ReservoirsHistory => {
                (ResourceKind::Storage, size(size_of::<Reservoir>()))
            }
            Res::TemporalOut => (ResourceKind::Storage, 16),
            Res::LightTiles => (ResourceKind::Storage, size(size_of::<LightTileSample>())),
            Res::PathsA | Res::PathsB => (ResourceKind::Storage, size(size_of::<PathState>())),
            Res::ShadowRays => (ResourceKind::Storage, size(size_of::<ShadowRay>())),
            Res::PathCounts | Res::PathDispatch => (ResourceKind::Storage, 4),
            Res::PassUniforms(_) => (
                ResourceKind::Uniform { dynamic: false },
                size(size_of::<PassUniforms>()),
            ),
        }
    }

    /// Kept from one iteration to the next (read before this iteration writes it).
    pub fn persistent(self) -> bool {
        matches!(
            self,
            Res::Triangles
                | Res::TriangleAttributes
                | Res::BvhNodes
                | Res::CwbvhNodes
                | Res::SceneTlas
                | Res::Materials
                | Res::Lights
                | Res::AliasTable
                | Res::Texels
                | Res::TextureInfos
                | Res::TriangleTangents
                | Res::TriangleUv1
                | Res::EnvironmentTexels
                | Res::EnvironmentCdf
                | Res::LightBvhNodes
                | Res::LightBvhLights
                | Res::FrameUniforms
                | Res::PreviousSurfaces
                | Res::Accumulators
                | Res::Status
                | Res::ReservoirsHistory
                | Res::TemporalOut
                | Res::PassUniforms(_)
        )
    }
}

/// The buffer a scene or frame binding gets by its WGSL name, whatever the pass.
pub fn default_resource(name: &str) -> Option<Res> {
    Some(match name {
        "triangles" => Res::Triangles,
        "triangle_attributes" => Res::TriangleAttributes,
        "bvh_nodes" => Res::BvhNodes,
        "cwbvh_nodes" => Res::CwbvhNodes,
        "scene_tlas" => Res::SceneTlas,
        "materials" => Res::Materials,
        "lights" => Res::Lights,
        "alias_table" => Res::AliasTable,
        "texels" => Res::Texels,
        "texture_infos" => Res::TextureInfos,
        "triangle_tangents" => Res::TriangleTangents,
        "triangle_uv1" => Res::TriangleUv1,
        "environment_texels" => Res::EnvironmentTexels,
        "environment_cdf" => Res::EnvironmentCdf,
        "light_bvh_nodes" => Res::LightBvhNodes,
        "light_bvh_lights" => Res::LightBvhLights,
        "frame" => Res::FrameUniforms,
        "surfaces" => Res::Surfaces,
        "previous_surfaces" => Res::PreviousSurfaces,
        "radiance" => Res::Radiance,
        "accumulators" => Res::Accumulators,
        "status" => Res::Status,
        "light_tiles" => Res::LightTiles,
        "temporal_out" => Res::TemporalOut,
        "shadow_rays" => Res::ShadowRays,
        "path_counts" => Res::PathCounts,
        "path_dispatch" => Res::PathDispatch,
        _ => return None,
    })
}

/// One step of an iteration.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// A dispatch of `pass` (per pixel, or as its descriptor says); `io` binds its
    /// pass-specific bindings by name. With `indirect`, the workgroup counts are read from
    /// `Res::PathDispatch` at that byte offset instead.
    Dispatch {
        pass: &'static Pass,
        io: Vec<(&'static str, Res)>,
        indirect: Option<u64>,
    },
    /// A buffer copy.
    Copy { from: Res, to: Res },
    /// A buffer set to zero.
    Clear(Res),
}

impl Step {
    fn dispatch(pass: &'static Pass, io: &[(&'static str, Res)]) -> Self {
        Step::Dispatch {
            pass,
            io: io.to_vec(),
            indirect: None,
        }
    }

    fn dispatch_indirect(pass: &'static Pass, io: &[(&'static str, Res)], offset: u64) -> Self {
        Step::Dispatch {
            pass,
            io: io.to_vec(),
            indirect: Some(offset),
        }
    }

    /// The buffer binding `name` of this step gets.
    pub fn resource(&self, name: &str) -> Option<Res> {
        match self {
            Step::Dispatch { io, .. } => io
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, r)| *r)
                .or_else(|| default_resource(name)),
            Step::Copy { .. } | Step::Clear(_) => None,
        }
    }

    pub fn pass(&self) -> Option<&'static Pass> {
        match self {
            Step::Dispatch { pass, .. } => Some(pass),
            Step::Copy { .. } | Step::Clear(_) => None,
        }
    }
}

/// The steps of iteration `iteration` (only whether it is the first matters).
pub fn schedule(s: &RenderSettings, iteration: u32) -> Vec<Step> {
    use Res::*;
    let mut steps = vec![Step::dispatch(&passes::PRIMARY_RAYS, &[])];
    match &s.method {
        Method::Nee => steps.push(Step::dispatch(&passes::NEE, &[])),
        Method::Ris { .. } | Method::Restir(_) => {
            if s.uses_block_tiles() {
                steps.push(Step::dispatch(&passes::LIGHT_BLOCK_TILES, &[]));
            } else if s.uses_light_tiles() {
                steps.push(Step::dispatch(&passes::LIGHT_TILES, &[]));
            }
            steps.push(Step::dispatch(
                &passes::INITIAL_RIS,
                &[("reservoirs_out", ReservoirsA)],
            ));
            let unshadowed =
                matches!(&s.method, Method::Restir(r) if r.visibility == Visibility::Shade);
            if !unshadowed {
                steps.push(Step::dispatch(
                    &passes::VISIBILITY,
                    &[("reservoirs_out", ReservoirsA)],
                ));
            }
            let mut current = ReservoirsA;
            let other = |r| {
                if r == ReservoirsA {
                    ReservoirsB
                } else {
                    ReservoirsA
                }
            };
            if let Method::Restir(r) = &s.method {
                if s.temporal && iteration == 0 {
                    steps.push(Step::dispatch(
                        &passes::TEMPORAL_REUSE,
                        &[
                            ("reservoirs_out", ReservoirsB),
                            ("reservoirs_canonical", ReservoirsA),
                            ("reservoirs_neighbors", ReservoirsHistory),
                        ],
                    ));
                    current = ReservoirsB;
                }
                if s.reuses_iterations() && iteration > 0 {
                    steps.push(Step::dispatch(
                        &passes::ITERATION_REUSE,
                        &[
                            ("reservoirs_out", ReservoirsB),
                            ("reservoirs_canonical", ReservoirsA),
                            ("reservoirs_neighbors", ReservoirsHistory),
                        ],
                    ));
                    current = ReservoirsB;
                }
                for k in 0..r.spatial_passes {
                    steps.push(Step::dispatch(
                        &passes::SPATIAL_REUSE,
                        &[
                            ("reservoirs_out", other(current)),
                            ("reservoirs_canonical", current),
                            ("reservoirs_neighbors", current),
                            ("pass_uniforms", PassUniforms(k)),
                        ],
                    ));
                    current = other(current);
                }
            }
            steps.push(Step::dispatch(
                &passes::SHADE,
                &[("reservoirs_canonical", current)],
            ));
            if s.reuses_iterations() {
                steps.push(Step::Copy {
                    from: current,
                    to: ReservoirsHistory,
                });
            }
        }
    }
    if s.max_depth > 1 {
        path_steps(s.max_depth, &mut steps);
    }
    steps.push(Step::dispatch(&passes::ACCUMULATE, &[]));
    steps
}

/// The path tracer's steps after the first hit's direct light (docs/ESTIMATORS.md, "Paths"):
/// path_start samples a direction at the first hit; bounce b (0-based) traces the paths of
/// queue b to vertex b + 2 (path_extend), adds the emission found there and, while vertex
/// b + 2 <= `max_depth`, samples a light (a shadow ray into the shadow queue of bounce b) and
/// the BSDF (a path into queue b + 1) there (path_shade); path_shadow traces the shadow
/// queue. The last bounce only looks for emission, to complete the MIS of the vertex before.
/// The queues alternate between two buffers; each bounce has its own counters. Each queue's
/// passes are dispatched indirectly, with as many workgroups as it holds paths or shadow rays:
/// path_args(b), after the passes that fill them, writes the arguments of bounce b's paths and
/// of bounce b - 1's shadow rays ([`path_dispatch_offset`]).
fn path_steps(max_depth: u32, steps: &mut Vec<Step>) {
    use Res::*;
    let queue = |b: u32| if b.is_multiple_of(2) { PathsA } else { PathsB };
    let io = |b: u32| {
        [
            ("paths_in", queue(b)),
            ("paths_out", queue(b + 1)),
            ("bounce_uniforms", PassUniforms(b)),
        ]
    };
    steps.push(Step::Clear(PathCounts));
    steps.push(Step::dispatch(
        &passes::PATH_START,
        &[("paths_out", PathsA)],
    ));
    for b in 0..max_depth {
        steps.push(Step::dispatch(&passes::PATH_ARGS, &io(b)));
        if b > 0 {
            let offset = path_dispatch_offset(b - 1, true);
            steps.push(Step::dispatch_indirect(
                &passes::PATH_SHADOW,
                &io(b - 1),
                offset,
            ));
        }
        let offset = path_dispatch_offset(b, false);
        steps.push(Step::dispatch_indirect(
            &passes::PATH_EXTEND,
            &io(b),
            offset,
        ));
        steps.push(Step::dispatch_indirect(&passes::PATH_SHADE, &io(b), offset));
    }
}

/// Byte offset in `Res::PathDispatch` of the indirect arguments (x, 1, 1) of bounce `b`'s
/// paths, or of its shadow rays.
pub fn path_dispatch_offset(b: u32, shadows: bool) -> u64 {
    4 * (6 * b as u64 + if shadows { 3 } else { 0 })
}

/// Timed dispatches per iteration (the most of any iteration).
pub fn dispatches_per_iteration(s: &RenderSettings) -> u32 {
    schedule(s, 1).iter().filter(|s| s.pass().is_some()).count() as u32
}

/// Whether `name` is a uniform binding bound at a per-iteration dynamic offset.
pub fn dynamic_uniform(name: &str) -> bool {
    default_resource(name) == Some(Res::FrameUniforms)
}
