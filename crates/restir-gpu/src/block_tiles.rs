//! Light tiles per screen block from the light BVH (`--light-sampler bvh` with light tiles):
//! the host side of shaders/passes/light_block_tiles.wgsl and shaders/lib/block_tiles.wgsl,
//! whose header says how the tiles are drawn and why RIS over them stays unbiased.
//!
//! The blocks are those of the full image (BLOCK_SIDE x BLOCK_SIDE pixels from its top-left
//! corner), so that a render cut into tiles draws, block for block, what the whole render
//! draws. The frame's buffers cover a region of the image whose corner need not lie on the
//! block grid: [`BlockGrid`] is the grid of the blocks it touches, and `light_tiles` holds a
//! header record and BLOCK_TILE_ENTRIES samples for each.

use crate::constants::{BLOCK_SIDE, BLOCK_TILE_ENTRIES};
use crate::tiles::Region;

/// The image blocks that a region of the image touches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BlockGrid {
    /// The first block (block coordinates).
    pub origin: [u32; 2],
    /// Blocks across and down.
    pub size: [u32; 2],
}

impl BlockGrid {
    /// The blocks `region` touches (the shader's block_grid_origin and block_grid_width).
    pub fn of(region: Region) -> Self {
        let first = |a: u32| a / BLOCK_SIDE;
        let last = |a: u32, b: u32| (b.max(a + 1) - 1) / BLOCK_SIDE;
        Self {
            origin: [first(region.x0), first(region.y0)],
            size: [
                last(region.x0, region.x1) - first(region.x0) + 1,
                last(region.y0, region.y1) - first(region.y0) + 1,
            ],
        }
    }

    pub fn blocks(&self) -> u64 {
        self.size[0] as u64 * self.size[1] as u64
    }

    /// The most blocks a `width` x `height` region can touch, wherever it lies.
    pub fn most_blocks(width: u32, height: u32) -> u64 {
        let most = |n: u32| (n.max(1) - 1) / BLOCK_SIDE + 2;
        most(width) as u64 * most(height) as u64
    }
}

/// Records of `light_tiles` (LightTileSample) that the block tiles of a `width` x `height`
/// frame need: a header and the samples per block.
pub fn records(width: u32, height: u32) -> u64 {
    BlockGrid::most_blocks(width, height) * (BLOCK_TILE_ENTRIES as u64 + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_covers_exactly_the_blocks_a_region_touches() {
        for (x0, y0, x1, y1) in [(0, 0, 64, 64), (3, 5, 20, 9), (8, 8, 16, 16), (7, 0, 9, 1)] {
            let r = Region { x0, y0, x1, y1 };
            let g = BlockGrid::of(r);
            // Every pixel's block lies in the grid, and every block of the grid holds one.
            let mut seen = std::collections::HashSet::new();
            for y in y0..y1 {
                for x in x0..x1 {
                    let b = [x / BLOCK_SIDE - g.origin[0], y / BLOCK_SIDE - g.origin[1]];
                    assert!(b[0] < g.size[0] && b[1] < g.size[1], "{r}: pixel {x},{y}");
                    seen.insert(b);
                }
            }
            assert_eq!(seen.len() as u64, g.blocks(), "{r}");
            assert!(
                g.blocks() <= BlockGrid::most_blocks(r.width(), r.height()),
                "{r}"
            );
        }
        // The worst placement of a region of 9 x 1 pixels touches 2 x 1 blocks; 17 x 1, 3.
        assert_eq!(
            BlockGrid::of(Region {
                x0: 7,
                y0: 0,
                x1: 16,
                y1: 1
            })
            .size,
            [2, 1]
        );
        assert_eq!(
            BlockGrid::of(Region {
                x0: 7,
                y0: 0,
                x1: 24,
                y1: 1
            })
            .size,
            [3, 1]
        );
        assert!(BlockGrid::most_blocks(17, 1) >= 3);
    }
}
