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

use restir_scene::generate::GltfBuilder;

use city::city;
use mixed::mixed;
use room::room;
use state::Gen;

mod city;
mod density;
mod facade;
mod gadgets;
mod kind;
mod limits;
mod mixed;
mod room;
mod state;

pub use kind::{ParseTestSceneKindError, TestSceneKind};
pub use limits::{CITY_EMISSIVE_BUDGET, CITY_EMITTERS, GAP_FLOOR, GAP_PRECISION};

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
