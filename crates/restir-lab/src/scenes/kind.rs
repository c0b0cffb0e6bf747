//! The kinds of test scene ([`TestSceneKind`]) and their names on the command line.

use std::fmt;
use std::str::FromStr;

/// The kinds of [`test_scene`](super::test_scene).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TestSceneKind {
    /// A city at night, in metres: 1 x 1 to 3 x 3 blocks of 18-34 m (streets 8-14 m wide)
    /// on a ground plane, each block split into 1-4 lots with a building (a box 6-45 m high,
    /// some mirrored) on each. Lit windows (one-sided quads facing the street, 1-5% of their
    /// size in front of the facade) on every street-facing facade, of a density the seed
    /// picks (spacing 1.2-4 m, 15-90% lit; at most [`CITY_EMISSIVE_BUDGET`](super::CITY_EMISSIVE_BUDGET) emissive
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
