//! Regions of the image and the tiles a render is split into so that every per-pixel buffer
//! fits the device's limits (docs/DESIGN.md, "Tiles and regions").
//!
//! A render covers a [`Region`] of the full image (the whole image unless one is asked for).
//! The region is cut into tiles; each tile is rendered with all its iterations before the
//! next, into buffers sized for the largest tile, and its accumulated pixels are copied to the
//! host. Spatial reuse reads neighbours up to the reuse radius away, so a tile's buffers also
//! hold an *apron* of pixels around it (clipped to the full image): the apron is traced and
//! resampled like the tile, only never written out, and a pixel at a tile border finds the
//! neighbours it would find in an untiled render.

use serde::Serialize;

/// A rectangle of pixels of the full image, `[x0, x1) x [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Region {
    /// The whole `width` x `height` image.
    pub fn full(width: u32, height: u32) -> Self {
        Self {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    pub fn pixels(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    pub fn is_empty(&self) -> bool {
        self.x1 <= self.x0 || self.y1 <= self.y0
    }

    /// Whether the region lies inside a `width` x `height` image.
    pub fn inside(&self, width: u32, height: u32) -> bool {
        self.x1 <= width && self.y1 <= height
    }

    /// This region grown by `margin` pixels on every side, clipped to `bounds`.
    pub fn grown(&self, margin: u32, bounds: Region) -> Region {
        Region {
            x0: self.x0.saturating_sub(margin).max(bounds.x0),
            y0: self.y0.saturating_sub(margin).max(bounds.y0),
            x1: self.x1.saturating_add(margin).min(bounds.x1),
            y1: self.y1.saturating_add(margin).min(bounds.y1),
        }
    }

    /// Strip `index` of `count` horizontal strips of a `width` x `height` image: rows
    /// `[index H / count, (index + 1) H / count)`, so strips differ by at most one row.
    pub fn strip(width: u32, height: u32, index: u32, count: u32) -> Region {
        let row = |i: u32| (i as u64 * height as u64 / count as u64) as u32;
        Region {
            x0: 0,
            y0: row(index),
            x1: width,
            y1: row(index + 1),
        }
    }
}

impl std::fmt::Display for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

/// One tile: the pixels it writes out, and the pixels its buffers hold (the tile and its
/// apron, clipped to the full image).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub inner: Region,
    pub outer: Region,
}

/// How a region is cut into tiles.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct TilePlan {
    #[serde(skip)]
    pub tiles: Vec<Tile>,
    /// Tiles in all.
    pub count: usize,
    /// The size of a tile without its apron (the last row and column may be smaller).
    pub tile_width: u32,
    pub tile_height: u32,
    /// Apron pixels on each side of a tile.
    pub apron: u32,
    /// The per-pixel buffers' size in pixels (the largest tile with its apron).
    pub buffer_width: u32,
    pub buffer_height: u32,
}

impl TilePlan {
    /// Tiles of `region` (of a `full_width` x `full_height` image) with `apron` pixels around
    /// each, such that no tile's buffers exceed `max_pixels` pixels. Of the grids that fit,
    /// the one that traces the fewest pixels (tiles and aprons) is chosen, the one with fewer
    /// tiles among equals: one tile when the region fits, then full-width strips, then a grid.
    /// The apron is at most a third of the side of the largest square buffer (so that it is
    /// never wider than the tile it surrounds) and is narrowed further until a tile fits; only
    /// a limit far below any device's narrows it.
    pub fn new(
        region: Region,
        full_width: u32,
        full_height: u32,
        apron: u32,
        max_pixels: u64,
    ) -> Self {
        let max_pixels = max_pixels.max(1);
        let mut apron = apron.min(((max_pixels as f64).sqrt() / 3.0) as u32);
        loop {
            if let Some(plan) = Self::with_apron(region, full_width, full_height, apron, max_pixels)
            {
                return plan;
            }
            apron /= 2;
        }
    }

    fn with_apron(
        region: Region,
        full_width: u32,
        full_height: u32,
        apron: u32,
        max_pixels: u64,
    ) -> Option<Self> {
        let full = Region::full(full_width, full_height);
        let (w, h) = (region.width(), region.height());
        let grown = region.grown(apron, full);
        // The sum and the largest of the outer extents of the tiles of size `t` along one
        // axis: [lo, hi) of the image [0, bound).
        let spans = |lo: u32, hi: u32, t: u32, bound: u32| {
            let (mut sum, mut max) = (0u64, 0u64);
            let mut a = lo;
            while a < hi {
                let b = (a + t).min(hi);
                let extent = (b + apron).min(bound) - a.saturating_sub(apron);
                sum += extent as u64;
                max = max.max(extent as u64);
                a = b;
            }
            (sum, max)
        };
        let mut best: Option<(u64, u32, u32, u32)> = None;
        for nx in 1..=w {
            let tw = w.div_ceil(nx);
            if nx > 1 && w.div_ceil(nx - 1) == tw {
                continue;
            }
            let (sum_w, bw) = spans(region.x0, region.x1, tw, full_width);
            let rows = max_pixels / bw;
            let th = if rows >= grown.height() as u64 {
                h
            } else if rows > 2 * apron as u64 {
                (rows - 2 * apron as u64).min(h as u64) as u32
            } else {
                continue;
            };
            let ny = h.div_ceil(th);
            let th = h.div_ceil(ny);
            let (sum_h, bh) = spans(region.y0, region.y1, th, full_height);
            if bw * bh > max_pixels {
                continue;
            }
            let cost = sum_w * sum_h;
            let tiles = w.div_ceil(tw) * ny;
            if best.is_none_or(|(c, _, _, n)| cost < c || (cost == c && tiles < n)) {
                best = Some((cost, tw, th, tiles));
            }
        }
        let (_, tw, th, _) = best?;
        let (nx, ny) = (w.div_ceil(tw), h.div_ceil(th));
        let mut tiles = Vec::with_capacity((nx * ny) as usize);
        for j in 0..ny {
            for i in 0..nx {
                let inner = Region {
                    x0: region.x0 + i * tw,
                    y0: region.y0 + j * th,
                    x1: (region.x0 + (i + 1) * tw).min(region.x1),
                    y1: (region.y0 + (j + 1) * th).min(region.y1),
                };
                if !inner.is_empty() {
                    tiles.push(Tile {
                        inner,
                        outer: inner.grown(apron, full),
                    });
                }
            }
        }
        let buffer_width = tiles.iter().map(|t| t.outer.width()).max()?;
        let buffer_height = tiles.iter().map(|t| t.outer.height()).max()?;
        if buffer_width as u64 * buffer_height as u64 > max_pixels {
            return None;
        }
        Some(Self {
            count: tiles.len(),
            tiles,
            tile_width: tw,
            tile_height: th,
            apron,
            buffer_width,
            buffer_height,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pixel of `region` is in exactly one tile's inner region, every outer region is
    /// its inner region grown by the apron and clipped, and no buffer exceeds the limit.
    fn check(plan: &TilePlan, region: Region, full: Region, max_pixels: u64) {
        let mut covered = vec![0u8; region.pixels() as usize];
        for t in &plan.tiles {
            assert_eq!(t.outer, t.inner.grown(plan.apron, full));
            assert!(plan.buffer_width as u64 * plan.buffer_height as u64 <= max_pixels);
            assert!(t.outer.pixels() <= max_pixels, "{t:?} over {max_pixels}");
            assert!(t.outer.width() <= plan.buffer_width && t.outer.height() <= plan.buffer_height);
            for y in t.inner.y0..t.inner.y1 {
                for x in t.inner.x0..t.inner.x1 {
                    covered[((y - region.y0) * region.width() + x - region.x0) as usize] += 1;
                }
            }
        }
        assert!(
            covered.iter().all(|&c| c == 1),
            "a pixel covered {:?} times",
            covered.iter().find(|&&c| c != 1)
        );
        assert_eq!(plan.count, plan.tiles.len());
    }

    #[test]
    fn a_region_that_fits_is_one_tile() {
        let full = Region::full(256, 256);
        let plan = TilePlan::new(full, 256, 256, 30, 1 << 20);
        assert_eq!(
            plan.tiles,
            vec![Tile {
                inner: full,
                outer: full
            }]
        );
        assert_eq!((plan.buffer_width, plan.buffer_height), (256, 256));
    }

    #[test]
    fn tiles_cover_the_region_once_within_the_limit() {
        for (w, h, apron, max) in [
            (1920, 1080, 30, 1_677_721u64),
            (3840, 2160, 30, 1_677_721),
            (3840, 2160, 0, 2_097_152),
            (256, 256, 30, 64 * 64),
            (257, 131, 7, 3000),
            (100, 3, 0, 10),
            (5, 5, 100, 1),
            (96, 96, 12, 48 * 48),
        ] {
            let full = Region::full(w, h);
            let plan = TilePlan::new(full, w, h, apron, max);
            check(&plan, full, full, max);
            // A region of the image, with its apron reaching outside it.
            let region = Region {
                x0: w / 5,
                y0: h / 3,
                x1: w - w / 7,
                y1: h - h / 4,
            };
            let plan = TilePlan::new(region, w, h, apron, max);
            check(&plan, region, full, max);
        }
    }

    #[test]
    fn full_hd_under_llvmpipe_limits() {
        // 128 MiB over the 64-byte accumulator: 1080p fits in one tile.
        let plan = TilePlan::new(Region::full(1920, 1080), 1920, 1080, 30, (128 << 20) / 64);
        assert_eq!(plan.count, 1);
        // Over the 80-byte G-buffer entry of old: two halves side by side (an apron of
        // 2 x 1080 pixels, where two strips would have 2 x 1920).
        let plan = TilePlan::new(Region::full(1920, 1080), 1920, 1080, 30, (128 << 20) / 80);
        assert_eq!(plan.count, 2);
        assert_eq!((plan.tile_width, plan.tile_height), (960, 1080));
        assert_eq!((plan.buffer_width, plan.buffer_height), (990, 1080));
        // Without an apron, strips and columns trace the same pixels; the fewest tiles win.
        let plan = TilePlan::new(Region::full(1920, 1080), 1920, 1080, 0, (128 << 20) / 80);
        assert_eq!(plan.count, 2);
    }

    #[test]
    fn small_limits_give_square_tiles() {
        let plan = TilePlan::new(Region::full(96, 96), 96, 96, 12, 48 * 48);
        assert_eq!(
            (plan.tile_width, plan.tile_height, plan.count),
            (24, 24, 16)
        );
        // An apron that would leave tiles narrower than itself is narrowed.
        let plan = TilePlan::new(Region::full(5, 5), 5, 5, 100, 1);
        assert_eq!((plan.apron, plan.count), (0, 25));
        let plan = TilePlan::new(Region::full(64, 64), 64, 64, 30, 1024);
        assert_eq!((plan.apron, plan.tile_width, plan.count), (10, 13, 30));
    }

    #[test]
    fn strips_split_rows_evenly() {
        let strips: Vec<Region> = (0..7).map(|i| Region::strip(10, 100, i, 7)).collect();
        assert_eq!(strips[0].y0, 0);
        assert_eq!(strips[6].y1, 100);
        for pair in strips.windows(2) {
            assert_eq!(pair[0].y1, pair[1].y0);
        }
        assert!(strips.iter().all(|s| s.height() == 14 || s.height() == 15));
    }
}
