//! Seeded, randomised test scenes ([`test_scene`]): small, exactly Lambertian glTF scenes
//! whose emitters sit very close to the surfaces they light, placed anywhere from the origin
//! to ~1000 units from it at scales from 0.1 to 100, through every kind of node transform the
//! loader handles. Made so that tests can compare the estimators against each other and
//! against an independent renderer (Mitsuba 3) on scenes nobody tuned by hand.
//!
//! Every scene, whatever its kind and seed:
//! - loads without warnings, has one perspective camera (a rigid root node) looking at the
//!   part of the scene where emitters are close to receivers, and is exposed so that the
//!   mean radiance seen from the camera is of order 0.05-1 (direct light);
//! - is exactly Lambertian: every material has metallic 0 and KHR_materials_specular
//!   specularFactor 0 (what Mitsuba's `diffuse` BSDF is), emitters included (their albedo
//!   reflects on their front; their back is black, as for every one-sided reflector);
//! - has one-sided emitters (quads and boxes emitting from their counter-clockwise front),
//!   each turned towards the receivers it is meant to light; some face a receiver 1% of
//!   their size away, some at grazing angles, some touch the floor;
//! - is placed in the world by a uniform scale, a rotation and an offset (the camera and the
//!   punctual lights with it, punctual intensities scaled by the square of the scale so the
//!   exposure does not change). Seeds `4k` sit within 20 units of the origin at scale 0.5-2
//!   (seed 0 exactly at the origin, unscaled and unrotated), `4k + 1` at scale 3-10, `4k + 2`
//!   at scale 0.1-0.3, `4k + 3` at scale 30-100, the last three drawn 300-1000 units away;
//!   turned about the vertical, or (30%) about any axis. Every emitter-receiver gap is at
//!   least [`GAP_PRECISION`] x (1 + the largest world coordinate of its emitter) (what a
//!   float32 renderer resolves: both restir's ray offsets and Mitsuba 3's stay below a fifth
//!   of it), and the offset is capped so that a 2% gap of a 1 m emitter stays above that
//!   floor: rooms and alcoves at scale 3 and more move hundreds of units, a city (tens of
//!   metres across) stays at the origin, and no gap falls below what can be drawn. About half
//!   of the seeds put the placement in one root node (the
//!   scene under it in metres), the others bake it into every top-level node's matrix and
//!   into the vertices of the quads written in place;
//! - uses non-uniform node scales, mirroring nodes (negative determinant), rotations,
//!   nested nodes and meshes shared by several nodes; emitters with and without the NORMAL
//!   attribute; emissive and base-colour textures (8 x 8 checkers, with TEXCOORD_0);
//!   KHR_materials_emissive_strength other than 1 (every emitter: its emissiveFactor is
//!   normalised to a maximum of 1, the strength carries the rest).
//!
//! The seed picks which of each kind's optional features a scene has; seed `k` forces the
//! feature numbered `k % 9` of its kind (see each kind's documentation), so seeds 0..8 cover
//! them all. The same (kind, seed) always gives the same bytes.

use std::fmt;
use std::str::FromStr;

use super::GltfBuilder;
use city::city;
use mixed::mixed;
use room::room;
use state::Gen;

mod city;
mod density;
mod facade;
mod gadgets;
mod mixed;
mod room;
mod state;

/// The smallest gap (metres, before the world scale) between an emitter and the receiver it
/// faces or backs onto; smaller requested gaps are raised to it. Touching emitters (gap 0)
/// are placed exactly, not through this.
pub const GAP_FLOOR: f32 = 0.001;

/// The smallest emitter-receiver gap in world units, relative to 1 + the largest world
/// coordinate: 5.6 x Mitsuba 3's ray offset (8.9e-5 (1 + |p|)) and 16 x restir's (256 ulps).
pub const GAP_PRECISION: f32 = 5e-4;

/// The most emissive triangles a [`TestSceneKind::City`] scene has (windows stop there).
pub const CITY_EMISSIVE_BUDGET: usize = 18_000;

/// The fewest and the most emissive quads [`test_city`] makes.
pub const CITY_EMITTERS: std::ops::RangeInclusive<usize> = 1000..=1_000_000;

/// How many optional features each kind numbers (seed `k` forces feature `k % 9`).
const FEATURES: u64 = 9;

/// Slab thickness of the rooms' and bays' walls, floors and ceilings (metres).
const SLAB: f32 = 0.1;

/// The kinds of [`test_scene`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TestSceneKind {
    /// A city at night, in metres: 1 x 1 to 3 x 3 blocks of 18-34 m (streets 8-14 m wide)
    /// on a ground plane, each block split into 1-4 lots with a building (a box 6-45 m high,
    /// some mirrored) on each. Lit windows (one-sided quads facing the street, 1-5% of their
    /// size in front of the facade) on every street-facing facade, of a density the seed
    /// picks (spacing 1.2-4 m, 15-90% lit; at most [`CITY_EMISSIVE_BUDGET`] emissive
    /// triangles; their luminance makes a facade's mean radiance 0.15-0.4 whatever the
    /// density), shop fronts standing on the ground (their bottom edge on it), and street
    /// lamps every 12-20 m on both sides of every street: posts carrying nested lamp heads
    /// (arm, housing, emitter facing down 1-5% of its size under the housing; one shared
    /// emitter mesh; mirrored heads on one side). Optional features (seed `k` forces number
    /// `k % 9`): 0 emissive-textured windows, 1 a moon (directional light) and lantern point
    /// lights, 2 sidewalk slabs (the shop fronts then stand on them), 3 uplights (small quads
    /// 1-5% of their size above the ground, facing up, lighting the facade at grazing
    /// angles), 4 signs (quads facing the facade 1-5% of their size away), 5 dense windows,
    /// 6 sparse windows, 7 canopies over the shop fronts with downlights under them, 8 a
    /// base-colour textured ground. Camera at eye height or up to 40 m up, 5-20 m beyond the
    /// end of a street, looking down it.
    City,
    /// One room, in metres: 4-7.5 m wide and deep, 2.5-3.4 m high, of 0.1 m thick slabs
    /// (floor, ceiling, back and side walls; the front open, or closed with a door), with up
    /// to four pieces of furniture in the middle (tables: nested nodes, a shared leg mesh,
    /// sometimes mirrored; boxes; double-sided partitions, some textured), often a textured
    /// rug and poster. The emitters go in slots on the walls (1.05 m up to 0.3 m under the
    /// ceiling) and on the floor in front of them. Optional emitters (seed `k` forces number
    /// `k % 9`): 0 a thin emissive box (unit cube scaled by its node, e.g. 2 x 0.05 x 1.5)
    /// 1-5% of its size under the ceiling, 1 a thin emissive box against a wall, 2 a wall
    /// washer (a quad facing the wall 1-5% of its size in front of it), 3 a fin (a quad
    /// sticking out of a wall, its front tilted 0-25 degrees towards the wall: grazing on both
    /// sides), 4 a quad standing on the floor (its bottom edge on it), 5 an emissive cube
    /// resting on the floor, 6 an emissive-textured panel on a wall, 7 punctual lights
    /// (point, spot; a window in a side wall with a directional sun through it), 8 a grid of
    /// small downlights under the ceiling and a front wall with a door (the camera inside).
    /// At least one of the ceiling lights or the punctual lights is always there; the total
    /// emitted power is about 0.5-1 times the room's inner area. Camera at the front (inside
    /// with a front wall), looking between the back wall and a gadget (the forced one when it
    /// is there).
    Room,
    /// A gallery of bays, in metres: 3-6 alcoves (2.2-3.2 m wide, 1.5-2.5 m deep, slab back
    /// and dividing walls, most with a slab ceiling) in a row on a ground plane, a building
    /// with lit windows behind them, wall-mounted lamp fixtures (nested, mirrored, a shared
    /// emitter mesh). Each bay holds one or two of the room's emitter gadgets; seed `k`
    /// forces gadget `k % 9` (0 ceiling box, 1 wall box, 2 wall washer, 3 fin, 4 quad
    /// standing on the floor, 5 cube on the floor, 6 textured panel, 7 spot light and a point
    /// light, 8 downlight grid) into bay 0, the other bays get the others in turn. A
    /// double-sided screen stands beside the row. Camera in front of the first one or two
    /// bays, looking into them.
    Mixed,
}

impl TestSceneKind {
    /// Every kind, in the order of the CLI's list.
    pub const ALL: [TestSceneKind; 3] = [
        TestSceneKind::City,
        TestSceneKind::Room,
        TestSceneKind::Mixed,
    ];

    /// The kind's name on the command line and in reports.
    pub const fn name(self) -> &'static str {
        match self {
            TestSceneKind::City => "city",
            TestSceneKind::Room => "room",
            TestSceneKind::Mixed => "mixed",
        }
    }

    /// One line saying what the kind contains (the CLI's help).
    pub const fn description(self) -> &'static str {
        match self {
            TestSceneKind::City => {
                "city blocks at night: lit windows and shop fronts, street lamps, signs"
            }
            TestSceneKind::Room => {
                "a slab-walled room with emitters close to its walls, floor and ceiling"
            }
            TestSceneKind::Mixed => {
                "a row of alcoves, each with emitter gadgets, before a lit building"
            }
        }
    }
}

impl fmt::Display for TestSceneKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A test-scene kind name that is not one of `city room mixed`.
#[derive(Clone, Debug, thiserror::Error, PartialEq, Eq)]
#[error("unknown test scene kind `{0}`: expected one of city, room, mixed")]
pub struct ParseTestSceneKindError(pub String);

impl FromStr for TestSceneKind {
    type Err = ParseTestSceneKindError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TestSceneKind::ALL
            .into_iter()
            .find(|kind| kind.name() == s)
            .ok_or_else(|| ParseTestSceneKindError(s.to_owned()))
    }
}

/// The randomised test scene of `kind` drawn from `seed` (see the module documentation and
/// [`TestSceneKind`]). Deterministic: the same arguments give the same glTF bytes.
pub fn test_scene(kind: TestSceneKind, seed: u64) -> GltfBuilder {
    let mut g = Gen::new(kind, seed);
    match kind {
        TestSceneKind::City => city(&mut g, None),
        TestSceneKind::Room => room(&mut g),
        TestSceneKind::Mixed => mixed(&mut g),
    }
    g.b
}

/// An emitter count outside [`CITY_EMITTERS`].
#[derive(Clone, Debug, thiserror::Error, PartialEq, Eq)]
#[error(
    "a test city has {lo} to {hi} emitters, not {0}",
    lo = CITY_EMITTERS.start(),
    hi = CITY_EMITTERS.end()
)]
pub struct CityEmittersError(pub usize);

/// A [`TestSceneKind::City`] of about `emitters` emissive quads (within a few percent: the
/// lamps, shop fronts and the lit share of the window slots are drawn), its layout and window
/// style drawn from `seed`, with the same features, materials, gaps and placements as
/// [`test_scene`]'s cities (the seed's forced feature included). The window style is
/// denser than theirs (1.2-1.8 m apart, towers 12-120 m high) and the grid of blocks as
/// large as the count needs (about 3 x 3 blocks for 10,000, 12 x 12 for 100,000). A city of
/// a given seed and count is not [`test_scene`]'s city of that seed: they are drawn
/// differently.
pub fn test_city(seed: u64, emitters: usize) -> Result<GltfBuilder, CityEmittersError> {
    if !CITY_EMITTERS.contains(&emitters) {
        return Err(CityEmittersError(emitters));
    }
    let mut g = Gen::new(TestSceneKind::City, seed);
    city(&mut g, Some(emitters));
    Ok(g.b)
}
