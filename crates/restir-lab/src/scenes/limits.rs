//! The generator's limits and shared dimensions: the smallest emitter-receiver gaps, the
//! cities' emitter budgets, the number of optional features per kind, the slab thickness.

/// The smallest gap (metres, before the world scale) between an emitter and the receiver it
/// faces or backs onto; smaller requested gaps are raised to it. Touching emitters (gap 0)
/// are placed exactly, not through this.
pub const GAP_FLOOR: f32 = 0.001;

/// The smallest emitter-receiver gap in world units, relative to 1 + the largest world
/// coordinate: 5.6 x Mitsuba 3's ray offset (8.9e-5 (1 + |p|)) and 16 x restir's (256 ulps).
pub const GAP_PRECISION: f32 = 5e-4;

/// The most emissive triangles a [`TestSceneKind::City`](super::TestSceneKind::City) scene has (windows stop there).
pub const CITY_EMISSIVE_BUDGET: usize = 18_000;

/// The fewest and the most emissive quads [`test_city`](super::test_city) makes.
pub const CITY_EMITTERS: std::ops::RangeInclusive<usize> = 1000..=1_000_000;

/// How many optional features each kind numbers (seed `k` forces feature `k % 9`).
pub(super) const FEATURES: u64 = 9;

/// Slab thickness of the rooms' and bays' walls, floors and ceilings (metres).
pub(super) const SLAB: f32 = 0.1;
