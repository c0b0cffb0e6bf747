//! Mip chains of [`Texture`]s, for filtered texture lookups.

use glam::Vec4;

use crate::lights::decode_texel;
use crate::scene::Texture;

/// linear -> sRGB-encoded 8-bit code (the inverse of the loader's decode, rounded to the
/// nearest code, so a decoded code encodes back to itself).
fn linear_to_srgb(linear: f32) -> u8 {
    let l = linear.clamp(0.0, 1.0);
    let c = if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    to_code(c)
}

/// [0, 1] -> the nearest 8-bit code.
fn to_code(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// For each destination texel along one axis of `src` texels (halved to `dst`), the source
/// texels its box footprint covers and their weights (summing to 1). Destination texel `i`
/// covers the source interval `[i * src / dst, (i + 1) * src / dst)`; each source texel is
/// weighted by how much of it lies inside. An even size gives two texels of weight 1/2; an
/// odd size `2 dst + 1` gives three (the exact footprint of `src / dst` texels), so no texel
/// is dropped and the mean of the level is kept.
fn footprints(src: u32, dst: u32) -> Vec<Vec<(usize, f32)>> {
    let ratio = src as f64 / dst as f64;
    (0..dst)
        .map(|i| {
            let (lo, hi) = (i as f64 * ratio, (i + 1) as f64 * ratio);
            let first = lo.floor() as usize;
            let last = ((hi.ceil() as usize).min(src as usize)).max(first + 1);
            (first..last)
                .filter_map(|k| {
                    let overlap = (hi.min(k as f64 + 1.0) - lo.max(k as f64)).max(0.0);
                    (overlap > 0.0).then_some((k, (overlap / ratio) as f32))
                })
                .collect()
        })
        .collect()
}

impl Texture {
    /// The mip chain for filtered lookups: level 0 is a copy of `self`, each next level halves
    /// the width and the height (rounding down, at least 1) with a box filter, down to 1 x 1.
    /// Even sizes average 2 x 2 texels; an odd size averages the exact footprint (3 texels
    /// along that axis, the outer two weighted by their overlap), so the level's mean is kept.
    /// With `srgb` the RGB channels are averaged in linear light (sRGB-decoded, averaged,
    /// re-encoded) and alpha linearly; without, all four raw values are averaged (linear
    /// data: metallic-roughness and normal textures). Linear in the texel count: each level
    /// reads every texel of the level above at most a fixed number of times, and the levels
    /// shrink geometrically. An empty texture (0 texels) gives only level 0.
    pub fn mip_chain(&self, srgb: bool) -> Vec<Texture> {
        let mut chain = vec![self.clone()];
        let valid = |t: &Texture| {
            t.width > 0 && t.height > 0 && t.texels.len() == t.width as usize * t.height as usize
        };
        if !valid(self) {
            return chain;
        }
        let decode = |t: [u8; 4]| {
            if srgb {
                decode_texel(t)
            } else {
                Vec4::from_array(t.map(|c| c as f32)) / 255.0
            }
        };
        let encode = |v: Vec4| {
            if srgb {
                [
                    linear_to_srgb(v.x),
                    linear_to_srgb(v.y),
                    linear_to_srgb(v.z),
                    to_code(v.w),
                ]
            } else {
                v.to_array().map(to_code)
            }
        };
        let mut linear: Vec<Vec4> = self.texels.iter().map(|&t| decode(t)).collect();
        let (mut w, mut h) = (self.width, self.height);
        while w > 1 || h > 1 {
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let xs = footprints(w, nw);
            let ys = footprints(h, nh);
            let mut next = Vec::with_capacity(nw as usize * nh as usize);
            for y_taps in &ys {
                for x_taps in &xs {
                    let mut sum = Vec4::ZERO;
                    for &(y, wy) in y_taps {
                        let row = &linear[y * w as usize..(y + 1) * w as usize];
                        for &(x, wx) in x_taps {
                            sum += row[x] * (wx * wy);
                        }
                    }
                    next.push(sum);
                }
            }
            chain.push(Texture {
                width: nw,
                height: nh,
                texels: next.iter().map(|&v| encode(v)).collect(),
            });
            linear = next;
            (w, h) = (nw, nh);
        }
        chain
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footprints_cover_each_source_texel_once_in_all() {
        for src in 1..40u32 {
            let dst = (src / 2).max(1);
            let f = footprints(src, dst);
            assert_eq!(f.len(), dst as usize);
            let mut total = vec![0.0f32; src as usize];
            for taps in &f {
                assert!(taps.len() <= 3, "{src}: {taps:?}");
                let sum: f32 = taps.iter().map(|t| t.1).sum();
                assert!((sum - 1.0).abs() < 1e-6, "{src}: {taps:?}");
                for &(k, w) in taps {
                    total[k] += w;
                }
            }
            // Every source texel contributes dst / src of one destination texel in all.
            for t in total {
                assert!((t - dst as f32 / src as f32).abs() < 1e-6, "{src}");
            }
        }
        assert_eq!(
            footprints(4, 2),
            vec![vec![(0, 0.5), (1, 0.5)], vec![(2, 0.5), (3, 0.5)]]
        );
    }

    #[test]
    fn srgb_codes_round_trip() {
        for code in 0..=255u8 {
            assert_eq!(linear_to_srgb(decode_texel([code, 0, 0, 0]).x), code);
        }
    }
}
