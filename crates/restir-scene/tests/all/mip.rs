//! Texture::mip_chain: sizes, box filtering in linear light, odd sizes.

use restir_scene::Texture;

fn texture(width: u32, height: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Texture {
    Texture {
        width,
        height,
        texels: (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect(),
    }
}

fn sizes(chain: &[Texture]) -> Vec<(u32, u32)> {
    chain.iter().map(|t| (t.width, t.height)).collect()
}

#[test]
fn levels_halve_rounding_down_to_1x1() {
    let t = texture(8, 8, |_, _| [1, 2, 3, 4]);
    assert_eq!(sizes(&t.mip_chain(true)), [(8, 8), (4, 4), (2, 2), (1, 1)]);
    let t = texture(5, 3, |_, _| [1, 2, 3, 4]);
    assert_eq!(sizes(&t.mip_chain(false)), [(5, 3), (2, 1), (1, 1)]);
    let t = texture(1, 8, |_, _| [1, 2, 3, 4]);
    assert_eq!(sizes(&t.mip_chain(false)), [(1, 8), (1, 4), (1, 2), (1, 1)]);
    let t = texture(1, 1, |_, _| [1, 2, 3, 4]);
    assert_eq!(t.mip_chain(true), vec![t.clone()]);
    for chain in [
        t.mip_chain(true),
        texture(7, 12, |x, y| [x as u8, y as u8, 0, 9]).mip_chain(true),
    ] {
        for level in &chain {
            assert_eq!(level.texels.len(), (level.width * level.height) as usize);
        }
    }
    // Level 0 is the texture itself.
    let t = texture(6, 4, |x, y| [x as u8 * 40, y as u8 * 60, 7, 255]);
    assert_eq!(t.mip_chain(true)[0], t);
}

#[test]
fn a_constant_texture_stays_constant() {
    for (w, h) in [(16, 16), (7, 5), (13, 1), (2, 9)] {
        for srgb in [true, false] {
            for value in [
                [0, 0, 0, 0],
                [200, 17, 99, 128],
                [255, 255, 255, 255],
                [1, 2, 250, 3],
            ] {
                let chain = texture(w, h, |_, _| value).mip_chain(srgb);
                for level in &chain {
                    assert!(
                        level.texels.iter().all(|&t| t == value),
                        "{w}x{h} srgb {srgb}: {:?}",
                        level.texels
                    );
                }
            }
        }
    }
}

#[test]
fn a_checker_averages_in_linear_light_when_srgb() {
    // Black and white texels, alpha 0 and 255 in a checker.
    let checker = texture(2, 2, |x, y| {
        if (x + y) % 2 == 0 {
            [0, 0, 0, 0]
        } else {
            [255, 255, 255, 255]
        }
    });
    // sRGB: linear mean 0.5 encodes to 0.7354 * 255 = 187.5 -> 188; alpha stays linear.
    assert_eq!(
        checker.mip_chain(true)[1].texels,
        vec![[188, 188, 188, 128]]
    );
    // Raw data: the plain mean 127.5 -> 128.
    assert_eq!(
        checker.mip_chain(false)[1].texels,
        vec![[128, 128, 128, 128]]
    );
}

#[test]
fn odd_sizes_weight_the_exact_footprint() {
    // 3 x 1 raw: one destination texel covering all three at weight 1/3 each.
    let t = texture(3, 1, |x, _| [[0, 90, 255][x as usize], 0, 0, 255]);
    let chain = t.mip_chain(false);
    assert_eq!(sizes(&chain), [(3, 1), (1, 1)]);
    assert_eq!(chain[1].texels, vec![[115, 0, 0, 255]]); // (0 + 90 + 255) / 3 = 115
                                                         // 5 x 1 -> 2 x 1: texel 0 covers [0, 2.5): weights 0.4, 0.4, 0.2.
    let t = texture(5, 1, |x, _| [[250, 0, 100, 0, 50][x as usize], 0, 0, 0]);
    assert_eq!(
        t.mip_chain(false)[1].texels,
        // 0.4 * 250 + 0.4 * 0 + 0.2 * 100; 0.2 * 100 + 0.4 * 0 + 0.4 * 50
        vec![[120, 0, 0, 0], [40, 0, 0, 0]]
    );
    // The mean over a non-power-of-two texture is kept down to 1 x 1 (raw data).
    let t = texture(37, 23, |x, y| [((x * 7 + y * 13) % 256) as u8, 0, 0, 0]);
    let mean = t.texels.iter().map(|t| t[0] as f64).sum::<f64>() / t.texels.len() as f64;
    let last = t.mip_chain(false).pop().unwrap();
    assert_eq!((last.width, last.height), (1, 1));
    assert!(
        (last.texels[0][0] as f64 - mean).abs() <= 2.0,
        "{mean} vs {:?}",
        last.texels
    );
}

#[test]
fn the_chain_is_linear_in_the_texel_count() {
    // Every level at most a quarter of the previous one (in texels, up to rounding), so the
    // chain holds under 4/3 of the texels plus one per level; 1024 x 1024 takes well under a
    // second even unoptimised.
    let t = texture(1024, 1000, |x, y| {
        [(x % 256) as u8, (y % 256) as u8, 0, 255]
    });
    let start = std::time::Instant::now();
    let chain = t.mip_chain(true);
    let seconds = start.elapsed().as_secs_f64();
    let total: usize = chain.iter().map(|l| l.texels.len()).sum();
    assert!(total <= t.texels.len() * 4 / 3 + chain.len(), "{total}");
    assert_eq!(chain.len(), 11);
    assert!(seconds < 5.0, "{seconds} s");
}
