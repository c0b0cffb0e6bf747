//! Cities of a requested emitter count ([`super::test_city`]): the grid of blocks, the window
//! style and the share of lit windows that make a city of
//! [`TestSceneKind::City`](super::TestSceneKind::City)'s kind reach about `N` emissive quads.
//!
//! The window style is drawn from the seed within a denser range than the default city's
//! (spacing 1.2-1.8 m, floors 2.8-3.4 m, towers 12-120 m), the grid is the smallest one
//! whose expected window slots, lit at [`PLANNED_LIT`], hold what the other emitters leave of
//! `N`; once the lots are drawn their window slots are counted exactly and the lit share is
//! set so that the expected number of emissive quads is `N` (the lamps, shop fronts, uplights,
//! signs and downlights by their expectation). The count lands within a few percent of `N`.

use super::facade::Facade;
use super::state::Gen;

/// The share of window slots the grid is planned to light; the exact share then lies in
/// about 0.6-1, whatever the heights drawn.
pub(super) const PLANNED_LIT: f32 = 0.8;

/// Mean spacing of the street lamps (drawn 12-20 m along each street, both sides).
const MEAN_LAMP_SPACING: f32 = 16.0;

/// The density city's layout and window style.
#[derive(Clone, Copy, Debug)]
pub(super) struct Density {
    /// Emissive quads wanted.
    pub(super) target: usize,
    pub(super) nx: usize,
    pub(super) nz: usize,
    pub(super) spacing: f32,
    pub(super) floor_height: f32,
    /// Building heights, log-uniform between these (metres).
    pub(super) min_height: f32,
    pub(super) max_height: f32,
}

/// Window rows of a facade `height` high (as [`super::city::windows`] lays them out: from
/// `first` + half a floor, one per floor, each `window_height` tall, ending 0.5 m under the
/// roof).
pub(super) fn window_rows(height: f32, first: f32, floor_height: f32, window_height: f32) -> usize {
    let mut rows = 0;
    let mut y = first + 0.5 * floor_height;
    while y + 0.5 * window_height < height - 0.5 {
        rows += 1;
        y += floor_height;
    }
    rows
}

/// Window columns of a facade `width` wide.
pub(super) fn window_columns(width: f32, spacing: f32) -> usize {
    ((width - 0.6) / spacing).floor().max(0.0) as usize
}

/// Expected emissive quads of one facade besides its windows: shop fronts (70% of its 5 m
/// bays), canopy downlights (60% of the shops), uplights (60% of the bays) and a sign (60%
/// of the facades over 4 m), as the features ask.
pub(super) fn storefront_quads(width: f32, uplights: bool, signs: bool, canopies: bool) -> f32 {
    let bays = (width / 5.0).floor().max(1.0);
    let shops = 0.7 * bays;
    let mut n = shops;
    if canopies {
        n += 0.6 * shops;
    }
    if uplights {
        n += 0.6 * bays;
    }
    if signs && width > 4.0 {
        n += 0.6;
    }
    n
}

/// Expected street lamps (one emissive quad each) of an `nx` x `nz` grid of blocks
/// `pitch` apart (the city `ex` x `ez`).
pub(super) fn expected_lamps(nx: usize, nz: usize, ex: f32, ez: f32) -> f32 {
    let per_street = |length: f32| 2.0 * (length / MEAN_LAMP_SPACING).floor().max(1.0);
    (nz + 1) as f32 * per_street(ex) + (nx + 1) as f32 * per_street(ez)
}

impl Density {
    /// Draws the window style and picks the grid for `target` emissive quads with blocks of
    /// side `block` and streets `street` wide.
    pub(super) fn plan(g: &mut Gen, target: usize, block: f32, street: f32) -> Self {
        let spacing = g.rng.uniform(1.2, 1.8);
        let floor_height = g.rng.uniform(2.8, 3.4);
        let (min_height, max_height) = (12.0f32, 120.0f32);
        // Expected rows over the log-uniform heights (64 quantiles), windows about half a
        // floor tall, the first floor 4 m up (the shop floor).
        let rows: f32 = (0..64)
            .map(|k| {
                let h = min_height * (max_height / min_height).powf((k as f32 + 0.5) / 64.0);
                window_rows(h, 4.0, floor_height, 0.5 * floor_height) as f32
            })
            .sum::<f32>()
            / 64.0;
        // A block side is one lot (half the time) or two: setbacks 1.5-3 m from the street,
        // 0.6 m between lots.
        let setback = 2.25;
        let one = window_columns(block - 2.0 * setback, spacing) as f32;
        let two = 2.0 * window_columns(0.5 * block - setback - 0.6, spacing) as f32;
        let per_block = 4.0 * 0.5 * (one + two) * rows;
        let others_per_block = 4.0 * storefront_quads(block - 2.0 * setback, true, true, true);
        let pitch = block + street;
        let mut n = 1usize;
        let (nx, nz) = loop {
            let nx = (n as f32).sqrt().ceil() as usize;
            let nz = n.div_ceil(nx);
            let (ex, ez) = (nx as f32 * pitch - street, nz as f32 * pitch - street);
            let blocks = (nx * nz) as f32;
            let capacity = blocks * (PLANNED_LIT * per_block + others_per_block)
                + expected_lamps(nx, nz, ex, ez);
            if capacity >= target as f32 || n > 1 << 20 {
                break (nx, nz);
            }
            n += 1;
        };
        Self {
            target,
            nx,
            nz,
            spacing,
            floor_height,
            min_height,
            max_height,
        }
    }

    /// The share of window slots to light so that the city's expected emissive quads are
    /// [`Self::target`]: `facades` every street facade of the lots drawn, `others` the
    /// expected emitters that are not windows.
    pub(super) fn lit(
        &self,
        facades: &[Facade],
        first: f32,
        window_height: f32,
        others: f32,
    ) -> f32 {
        let slots: usize = facades
            .iter()
            .map(|f| {
                window_columns(f.width, self.spacing)
                    * window_rows(f.height, first, self.floor_height, window_height)
            })
            .sum();
        let wanted = (self.target as f32 - others).max(0.0);
        (wanted / slots.max(1) as f32).clamp(0.02, 1.0)
    }

    /// The most emissive triangles the city may have: far above the expected 2 x target, a
    /// guard only.
    pub(super) fn budget(&self) -> usize {
        2 * self.target + self.target / 2 + 3000
    }
}
