//! Tiled rendering and regions on lavapipe (docs/DESIGN.md, "Tiles and regions").
//!
//! - A render cut into tiles (forced small with `max_tile_pixels`) is bit for bit the untiled
//!   render for nee and ris, whose pixels are independent, and for restir without reuse
//!   across iterations, whose spatial reuse reads the tile's apron: a pixel at a tile border
//!   finds the neighbours it finds untiled. A region of the image is bit for bit that part of
//!   the full render. Both hold with indirect light (max depth 3: nee, restir). Without the
//!   apron (planted), restir's tiled render differs.
//! - With reuse across iterations a pixel's history reaches beyond any apron, so there the
//!   test is statistical: the error of pixels at tile borders, against a high-spp reference,
//!   is that of the untiled render at the same pixels, within noise; a planted tiling without
//!   apron fails it.
//! - Images over llvmpipe's 128 MiB storage binding limit render: 1920 x 1080 and 3840 x 2160
//!   with nee and restir, 1 spp, finite. A 1080p render agrees with the same scene at a
//!   quarter of the pixels, by the mean and by a 2 x 2 box down-sampling.

use crate::common;

use restir_gpu::{
    Method, PlantedBias, Region, RenderOutput, RenderSettings, Renderer, RestirSettings,
};
use restir_scene::lights::{luminance, LightTable};

fn stage() -> restir_scene::Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/many-lights.gltf");
    restir_scene::load_path(std::path::Path::new(path)).expect("the bundled stage")
}

#[allow(dead_code)]
fn cornell_box() -> restir_scene::Scene {
    restir_scene::load_slice(restir::cli::DEFAULT_SCENE, None).expect("the bundled box")
}

fn renderer(scene: &restir_scene::Scene) -> Renderer {
    Renderer::new(common::gpu(), scene, &LightTable::build(scene)).expect("renderer")
}

fn render(r: &mut Renderer, s: &RenderSettings) -> RenderOutput {
    s.validate().expect("valid settings");
    r.render(s, &mut |_| {}).expect("render")
}

/// Every channel of every pixel, as bits.
fn bits(o: &RenderOutput) -> Vec<u32> {
    let mut v: Vec<u32> = o.mean.iter().flatten().map(|x| x.to_bits()).collect();
    v.extend(o.variance.iter().flatten().map(|x| x.to_bits()));
    v.extend(o.albedo.iter().flatten().map(|x| x.to_bits()));
    v.extend(o.normal.iter().flatten().map(|x| x.to_bits()));
    v.extend(o.depth.iter().map(|x| x.to_bits()));
    v
}

/// `full`'s pixels in `region`, as a render of that region would hold them.
fn crop(full: &RenderOutput, region: Region) -> RenderOutput {
    let mut out = full.clone();
    let index = |x: u32, y: u32| (y * full.width + x) as usize;
    let pixels =
        || (region.y0..region.y1).flat_map(move |y| (region.x0..region.x1).map(move |x| (x, y)));
    out.width = region.width();
    out.height = region.height();
    out.origin = [region.x0, region.y0];
    out.mean = pixels().map(|(x, y)| full.mean[index(x, y)]).collect();
    out.variance = pixels().map(|(x, y)| full.variance[index(x, y)]).collect();
    out.albedo = pixels().map(|(x, y)| full.albedo[index(x, y)]).collect();
    out.normal = pixels().map(|(x, y)| full.normal[index(x, y)]).collect();
    out.depth = pixels().map(|(x, y)| full.depth[index(x, y)]).collect();
    out
}

/// Pixels of `a` and `b` whose bits differ.
fn differing_pixels(a: &RenderOutput, b: &RenderOutput) -> usize {
    assert_eq!((a.width, a.height), (b.width, b.height));
    (0..a.mean.len())
        .filter(|&i| {
            a.mean[i].map(f32::to_bits) != b.mean[i].map(f32::to_bits)
                || a.variance[i].map(f32::to_bits) != b.variance[i].map(f32::to_bits)
        })
        .count()
}

/// restir with a radius small enough for tiles of a small image to have interior pixels.
fn small_radius_restir(spatial_passes: u32) -> RestirSettings {
    RestirSettings {
        radius: 6.0,
        spatial_passes,
        ..Default::default()
    }
}

fn settings(width: u32, height: u32, spp: u32, method: Method) -> RenderSettings {
    RenderSettings {
        width,
        height,
        spp,
        seed: 7,
        method,
        ..Default::default()
    }
}

#[test]
fn tiles_and_regions_are_bitwise_the_untiled_render() {
    let scene = stage();
    let mut r = renderer(&scene);
    let (w, h) = (144, 96);
    let methods = [
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("restir (the defaults)", Method::restir()),
        ("restir (r 6)", Method::Restir(small_radius_restir(1))),
        (
            "restir (r 6, 2 passes)",
            Method::Restir(small_radius_restir(2)),
        ),
        ("nee, max depth 3", Method::Nee),
        (
            "restir (r 6), max depth 3",
            Method::Restir(small_radius_restir(1)),
        ),
    ];
    for (name, method) in methods {
        // The path tracer's random streams are keyed by the full-image pixel too.
        let max_depth = if name.ends_with("max depth 3") { 3 } else { 1 };
        let base = RenderSettings {
            max_depth,
            ..settings(w, h, 3, method)
        };
        let full = render(&mut r, &base);
        assert_eq!(full.tiles.as_ref().unwrap().count, 1);
        // Tiles of 32 x 32 pixels and their apron.
        let side = 32 + 2 * base.apron() as u64;
        let tiled_settings = RenderSettings {
            max_tile_pixels: Some(side * side),
            ..base.clone()
        };
        let tiled = render(&mut r, &tiled_settings);
        let plan = tiled.tiles.clone().unwrap();
        assert!(
            plan.count >= 4,
            "{name}: {} tiles of {} x {}",
            plan.count,
            plan.tile_width,
            plan.tile_height
        );
        assert_eq!(
            differing_pixels(&tiled, &full),
            0,
            "{name}: {} tiles differ from the untiled render",
            plan.count
        );
        assert_eq!(bits(&tiled), bits(&full), "{name}: AOVs");
        // Regions: an uneven strip, a window in the middle, a corner.
        for region in [
            Region::strip(w, h, 3, 7),
            Region {
                x0: 17,
                y0: 11,
                x1: 60,
                y1: 50,
            },
            Region {
                x0: 80,
                y0: 0,
                x1: 96,
                y1: 9,
            },
        ] {
            let part = render(
                &mut r,
                &RenderSettings {
                    region: Some(region),
                    ..tiled_settings.clone()
                },
            );
            assert_eq!((part.full_width, part.full_height), (w, h));
            assert_eq!(
                bits(&part),
                bits(&crop(&full, region)),
                "{name}: region {region} differs from that part of the full render"
            );
        }
    }

    // Without the apron, a tile's border pixels lose their neighbours across the border.
    let planted = Method::Restir(RestirSettings {
        planted: PlantedBias {
            no_apron: true,
            ..Default::default()
        },
        ..small_radius_restir(1)
    });
    let base = settings(w, h, 3, planted);
    let full = render(&mut r, &base);
    let tiled = render(
        &mut r,
        &RenderSettings {
            max_tile_pixels: Some(32 * 32),
            ..base
        },
    );
    let differ = differing_pixels(&tiled, &full);
    assert!(
        differ > 200,
        "planted: tiles without an apron differ in only {differ} pixels"
    );
}

/// Per pixel, the luminance's mean and sample variance over independent renders.
fn mean_and_variance(runs: &[RenderOutput]) -> (Vec<f64>, Vec<f64>) {
    let n = runs.len() as f64;
    let lum =
        |o: &RenderOutput, i: usize| luminance(glam::Vec3::from_slice(&o.mean[i][..3])) as f64;
    (0..runs[0].mean.len())
        .map(|i| {
            let mean = runs.iter().map(|o| lum(o, i)).sum::<f64>() / n;
            let var = runs.iter().map(|o| (lum(o, i) - mean).powi(2)).sum::<f64>() / (n - 1.0);
            (mean, var)
        })
        .unzip()
}

#[test]
fn restir_with_reuse_across_iterations_leaves_no_seam_at_tile_borders() {
    const SEEDS: u32 = 12;
    // The same seeds for every configuration: what differs is the tiling alone.
    const TOLERANCE: f64 = 0.015;
    let scene = stage();
    let mut r = renderer(&scene);
    let restir = RestirSettings {
        reuse_iterations: true,
        ..small_radius_restir(1)
    };
    let base = settings(96, 96, 4, Method::Restir(restir));
    let planted = RestirSettings {
        planted: PlantedBias {
            no_apron: true,
            ..Default::default()
        },
        ..restir
    };
    // Independent runs of the untiled render, the tiled one and the planted one.
    let mut runs = |restir: RestirSettings, max_tile_pixels: Option<u64>| {
        let runs: Vec<RenderOutput> = (0..SEEDS)
            .map(|seed| {
                render(
                    &mut r,
                    &RenderSettings {
                        method: Method::Restir(restir),
                        max_tile_pixels,
                        seed,
                        ..base.clone()
                    },
                )
            })
            .collect();
        let plan = runs[0].tiles.clone().unwrap();
        (mean_and_variance(&runs), plan)
    };
    let (untiled, _) = runs(restir, None);

    let (tiled, plan) = runs(restir, Some(48 * 48));
    let (planted, _) = runs(planted, Some(48 * 48));

    assert!(plan.count >= 9, "{} tiles", plan.count);
    // Pixels within 3 of a border between tiles, and the others.
    let borders: Vec<(u32, bool)> = plan
        .tiles
        .iter()
        .flat_map(|t| [(t.inner.x0, true), (t.inner.y0, false)])
        .filter(|&(v, _)| v > 0)
        .collect();
    let width = base.width;
    let at_border = |i: usize| {
        let (x, y) = (i as u32 % width, i as u32 / width);
        borders.iter().any(|&(edge, vertical)| {
            let v = if vertical { x } else { y };
            v + 3 >= edge && v < edge + 3
        })
    };
    // The variance of a band of pixels relative to the untiled render's in the same band, and
    // the difference of their means in standard errors.
    let compare = |(mean, var): &(Vec<f64>, Vec<f64>), border: bool| {
        let pixels: Vec<usize> = (0..mean.len())
            .filter(|&i| at_border(i) == border)
            .collect();
        let sum = |v: &[f64]| pixels.iter().map(|&i| v[i]).sum::<f64>();
        let ratio = sum(var) / sum(&untiled.1);

        let se = ((sum(var) + sum(&untiled.1)) / SEEDS as f64).sqrt();
        (ratio, (sum(mean) - sum(&untiled.0)) / se)
    };
    let (border_ratio, border_z) = compare(&tiled, true);
    let (inside_ratio, inside_z) = compare(&tiled, false);
    let (planted_ratio, _) = compare(&planted, true);
    eprintln!(
        "variance tiled / untiled: {border_ratio:.4} at tile borders (means {border_z:.2} SE \
         apart), {inside_ratio:.4} inside tiles ({inside_z:.2} SE); planted without apron: \
         {planted_ratio:.4} at tile borders"
    );
    for (where_, ratio, z) in [
        ("at tile borders", border_ratio, border_z),
        ("inside tiles", inside_ratio, inside_z),
    ] {
        assert!(
            (ratio - 1.0).abs() < TOLERANCE && z.abs() < 3.0,
            "tiled restir {where_}: variance {ratio}x the untiled one's, mean {z} SE away"
        );
    }
    assert!(
        planted_ratio > 1.0 + TOLERANCE,
        "planted: tiles without an apron raise the variance at tile borders only {planted_ratio}x"
    );
}

#[test]
fn images_over_the_buffer_limit_render_in_tiles() {
    let scene = cornell_box();
    let mut r = renderer(&scene);
    let limit = common::gpu().storage_limit();
    eprintln!("one storage binding holds {limit} bytes");
    for (w, h) in [(1920, 1080), (3840, 2160)] {
        for method in [Method::Nee, Method::restir()] {
            let s = settings(w, h, 1, method);
            let out = render(&mut r, &s);
            let plan = out.tiles.as_ref().unwrap();
            if w as u64 * h as u64 > r.max_tile_pixels(&s) {
                assert!(
                    plan.count > 1,
                    "{w} x {h} in one tile over the limit {limit}"
                );
            }
            let bad = out
                .mean
                .iter()
                .filter(|p| !p.iter().all(|c| c.is_finite()))
                .count();
            assert_eq!(
                bad,
                0,
                "{w} x {h} {}: {bad} non-finite pixels",
                method.name()
            );
            assert_eq!(out.mean.len(), (w * h) as usize);
            eprintln!(
                "{w} x {h} {}: {} tiles of {} x {} in {:.1} s",
                method.name(),
                plan.count,
                plan.tile_width,
                plan.tile_height,
                out.render_seconds
            );
        }
    }
}

/// The luminance of pixel `i` of `o` and its squared standard error.
fn pixel(o: &RenderOutput, i: usize) -> (f64, f64) {
    let lum = luminance(glam::Vec3::from_slice(&o.mean[i][..3])) as f64;
    let var = luminance(glam::Vec3::from(o.variance[i])) as f64;
    (lum, var / o.iterations as f64)
}

/// A 1080p render against the same render at a quarter of the pixels with four times the
/// samples: each quarter-resolution pixel covers a 2 x 2 block of full-resolution ones.
/// Returns the image means' difference in standard errors and the share of quarter pixels
/// within 3 standard errors of their 2 x 2 block's average.
fn compare_with_quarter(hd: &RenderOutput, quarter: &RenderOutput) -> (f64, f64) {
    let image_mean = |o: &RenderOutput| {
        let n = o.mean.len() as f64;
        let (sum, var) = (0..o.mean.len())
            .map(|i| pixel(o, i))
            .fold((0.0, 0.0), |(s, v), (l, e)| (s + l, v + e));
        (sum / n, var / (n * n))
    };
    let (m_hd, v_hd) = image_mean(hd);
    let (m_q, v_q) = image_mean(quarter);
    let z_mean = (m_hd - m_q) / (v_hd + v_q).sqrt();
    let mut within = 0usize;
    for y in 0..quarter.height {
        for x in 0..quarter.width {
            let (q, q_var) = pixel(quarter, (y * quarter.width + x) as usize);
            let (mut b, mut b_var) = (0.0, 0.0);
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (l, v) = pixel(hd, ((2 * y + dy) * hd.width + 2 * x + dx) as usize);
                b += l / 4.0;
                b_var += v / 16.0;
            }
            let se = (b_var + q_var).sqrt();
            if (b - q).abs() <= 3.0 * se || (b - q).abs() <= 1e-6 * q.abs().max(1e-6) {
                within += 1;
            }
        }
    }
    (z_mean, within as f64 / quarter.mean.len() as f64)
}

#[test]
fn full_hd_agrees_with_a_quarter_of_its_pixels() {
    let scene = cornell_box();
    let mut r = renderer(&scene);
    let hd = render(&mut r, &settings(1920, 1080, 4, Method::Nee));
    let quarter = render(&mut r, &settings(960, 540, 16, Method::Nee));
    let (z, within) = compare_with_quarter(&hd, &quarter);
    eprintln!(
        "1080p against 960 x 540: means {z:.2} SE apart, {:.2}% of 2 x 2 blocks within 3 SE",
        100.0 * within
    );
    assert!(
        z.abs() < 3.0,
        "the image means are {z} standard errors apart"
    );
    assert!(
        within > 0.99,
        "only {:.2}% of 2 x 2 blocks agree within 3 SE",
        100.0 * within
    );
    // Planted: the quarter image point-sampled at pixel centres (no box filter).
    let planted = render(
        &mut r,
        &RenderSettings {
            pixel_centers: true,
            ..settings(960, 540, 16, Method::Nee)
        },
    );
    let (z, within) = compare_with_quarter(&hd, &planted);
    eprintln!(
        "planted: means {z:.2} SE apart, {:.2}% within 3 SE",
        100.0 * within
    );
    assert!(
        within <= 0.99 || z.abs() >= 3.0,
        "planted: a point-sampled image passes"
    );
}
