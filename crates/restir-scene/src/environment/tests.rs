//! Statistical and round-trip tests of the environment light; each states what it measures.

use std::f64::consts::PI as PI64;
use std::path::PathBuf;

use glam::Vec3;
use restir_math::Pcg32;

use super::*;

/// A W x H map of random radiance in [0, 1)^3 with one texel `bright` times brighter than
/// the maximum, and (when `holes`) a black row and a few black texels.
fn test_map(w: u32, h: u32, bright: (u32, u32), factor: f32, holes: bool, seed: u32) -> Vec<Vec3> {
    let mut rng = Pcg32::new(seed);
    let mut texels: Vec<Vec3> = (0..w * h)
        .map(|_| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()))
        .collect();
    if holes {
        for x in 0..w {
            texels[(2 * w + x) as usize] = Vec3::ZERO;
        }
        for i in [5, 17, 40, 41] {
            texels[i] = Vec3::ZERO;
        }
    }
    texels[(bright.1 * w + bright.0) as usize] = Vec3::splat(factor);
    texels
}

fn env(w: u32, h: u32, texels: Vec<Vec3>, degrees: f32) -> Environment {
    Environment::from_texels(w, h, texels, 1.0, degrees).unwrap()
}

/// Uniform direction on the sphere from two uniforms.
fn uniform_sphere(u: f32, v: f32) -> Vec3 {
    let y = 1.0 - 2.0 * u;
    let r = (1.0 - y * y).max(0.0).sqrt();
    let phi = 2.0 * PI * v;
    Vec3::new(r * phi.cos(), y, r * phi.sin())
}

/// Midpoint quadrature of the integral of `f` over the sphere, `n_theta` x `n_phi` cells in
/// world (theta from +Y, phi about +Y). With n_theta a multiple of H and n_phi one of W,
/// every texel (of any rotation about +Y) holds exactly the same number of phi samples, so a
/// function constant per texel in phi is integrated exactly in phi.
fn quadrature(n_theta: usize, n_phi: usize, f: impl Fn(Vec3) -> f64) -> f64 {
    let (d_theta, d_phi) = (PI64 / n_theta as f64, 2.0 * PI64 / n_phi as f64);
    let mut sum = 0.0;
    for i in 0..n_theta {
        let theta = (i as f64 + 0.5) * d_theta;
        let mut row = 0.0;
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) * d_phi;
            let d = Vec3::new(
                (theta.sin() * phi.cos()) as f32,
                theta.cos() as f32,
                (theta.sin() * phi.sin()) as f32,
            );
            row += f(d);
        }
        sum += row * theta.sin() * d_theta * d_phi;
    }
    sum
}

/// The exact integral over the sphere of the luminance of a nearest-texel map: each texel is
/// a band (2 pi / W) (cos theta_top - cos theta_bottom) of solid angle.
fn exact_luminance_integral(e: &Environment) -> f64 {
    let (w, h) = (e.width as usize, e.height as usize);
    let mut sum = 0.0;
    for y in 0..h {
        let band = ((y as f64 * PI64 / h as f64).cos() - ((y + 1) as f64 * PI64 / h as f64).cos())
            * 2.0
            * PI64
            / w as f64;
        for x in 0..w {
            sum += luminance(e.texels[y * w + x]) as f64 * band;
        }
    }
    sum
}

/// Mean and standard error of the mean.
fn mean_and_error(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

fn check_cdf(cdf: &[f32], n: usize) {
    assert_eq!(cdf.len(), n + 1);
    assert_eq!(cdf[0], 0.0);
    assert_eq!(cdf[n], 1.0);
    assert!(cdf.windows(2).all(|p| p[0] <= p[1]), "not nondecreasing");
}

#[test]
fn tables_have_the_documented_shape() {
    let e = env(16, 8, test_map(16, 8, (3, 5), 1000.0, true, 1), 37.0);
    check_cdf(&e.marginal_cdf, 8);
    for y in 0..8 {
        check_cdf(e.row_cdf(y), 16);
    }
    assert_eq!(e.conditional_cdf.len(), 8 * 17);
    assert_eq!(e.texel_probability.len(), 16 * 8);
    // The black row 2 has probability 0 and a uniform conditional.
    assert_eq!(e.marginal_cdf[3] - e.marginal_cdf[2], 0.0);
    assert_eq!(e.row_cdf(2)[8], 0.5);
    for (i, &p) in e.texel_probability.iter().enumerate() {
        let (x, y) = (i % 16, i / 16);
        let row = e.marginal_cdf[y + 1] - e.marginal_cdf[y];
        assert_eq!(p, row * (e.row_cdf(y)[x + 1] - e.row_cdf(y)[x]));
        assert_eq!(p == 0.0, luminance(e.texels[i]) == 0.0, "texel {x},{y}");
    }
    let sum: f64 = e.texel_probability.iter().map(|&p| p as f64).sum();
    assert!((sum - 1.0).abs() < 1e-5, "probabilities sum to {sum}");
    // Proportional to luminance * sin(theta_y): the bright texel against a dim one.
    let ratio = |a: usize, b: usize| e.texel_probability[a] as f64 / e.texel_probability[b] as f64;
    let expected = |a: usize, b: usize| {
        luminance(e.texels[a]) as f64 * row_sin_theta(a / 16, 8)
            / (luminance(e.texels[b]) as f64 * row_sin_theta(b / 16, 8))
    };
    for (a, b) in [(5 * 16 + 3, 0), (5 * 16 + 3, 7 * 16 + 9), (1, 6 * 16 + 2)] {
        assert!((ratio(a, b) / expected(a, b) - 1.0).abs() < 1e-4);
    }
}

#[test]
fn cdf_lookup_agrees_with_a_linear_scan() {
    let mut rng = Pcg32::new(9);
    for n in 1..40usize {
        // Random weights with zero-width intervals, first and last included.
        let weights: Vec<f64> = (0..n)
            .map(|i| {
                if i == 0 || i == n - 1 || rng.next_f32() < 0.3 {
                    0.0
                } else {
                    rng.next_f64()
                }
            })
            .collect();
        let cdf = cdf_from_weights(&weights);
        check_cdf(&cdf, n);
        let mut us: Vec<f32> = (0..200).map(|_| rng.next_f32()).collect();
        us.extend(cdf.iter().copied().filter(|&c| c < 1.0));
        us.extend([0.0, ONE_MINUS_EPSILON]);
        for u in us {
            let (i, f) = cdf_lookup(&cdf, u);
            let count = cdf[1..].iter().filter(|&&c| c <= u).count();
            assert_eq!(i, count.min(n - 1), "n {n} u {u}");
            assert!(
                cdf[i] <= u && u < cdf[i + 1],
                "zero-width interval {i} for u {u}"
            );
            assert!((0.0..1.0).contains(&f));
            let back = cdf[i] + f * (cdf[i + 1] - cdf[i]);
            assert!((back - u).abs() <= 2e-7, "fraction {f} of {i} for u {u}");
        }
    }
    assert_eq!(cdf_lookup(&[0.0, 1.0], 1.0), (0, ONE_MINUS_EPSILON));
    assert_eq!(cdf_lookup(&[0.0], 0.5), (0, 0.0));
}

/// The pdf integrates to 1 over the sphere; a planted pdf that uses the row centre's
/// sin(theta_y) instead of the point's sin(theta) is off by ~(pi/H)^2/24 = 0.6% and fails.
#[test]
fn pdf_integrates_to_one() {
    let e = env(16, 8, test_map(16, 8, (3, 5), 1000.0, true, 2), 37.0);
    let integral = quadrature(8 * 64, 16 * 64, |d| e.pdf(d) as f64);
    assert!(
        (integral - 1.0).abs() < 1e-3,
        "pdf integrates to {integral}"
    );
    let planted = quadrature(8 * 64, 16 * 64, |d| {
        let (x, y) = e.texel_of_direction(d);
        let p = e.texel_probability[(y * 16 + x) as usize] as f64;
        p * 16.0 * 8.0 / (2.0 * PI64 * PI64 * row_sin_theta(y as usize, 8))
    });
    eprintln!("pdf integral {integral}, planted {planted}");
    assert!(
        (planted - 1.0).abs() > 3e-3,
        "planted pdf integrates to {planted}"
    );
}

/// 200k samples binned by texel against `texel_probability` (chi-square), each sample's pdf
/// against `pdf(direction)`; a planted distribution without the sin(theta_y) factor fails.
#[test]
fn sampling_follows_the_texel_probabilities() {
    let (w, h) = (16u32, 8u32);
    let e = env(w, h, test_map(w, h, (3, 5), 1000.0, true, 3), 37.0);
    let n = 200_000;
    let mut counts = vec![0u64; (w * h) as usize];
    let mut rng = Pcg32::new(4);
    let mut pdf_mismatch = 0;
    for _ in 0..n {
        let (d, pdf) = e.sample(rng.next_f32(), rng.next_f32()).unwrap();
        assert!((d.length() - 1.0).abs() < 1e-5);
        let (x, y) = e.texel_of_direction(d);
        counts[(y * w + x) as usize] += 1;
        if (e.pdf(d) / pdf - 1.0).abs() > 1e-3 {
            pdf_mismatch += 1;
        }
    }
    assert!(
        pdf_mismatch < n / 1000,
        "{pdf_mismatch} samples whose pdf != pdf(dir)"
    );
    let chi_square = |probability: &dyn Fn(usize) -> f64| -> (f64, usize) {
        let (mut chi, mut bins) = (0.0, 0usize);
        let (mut small_expected, mut small_count) = (0.0, 0.0);
        for (i, &c) in counts.iter().enumerate() {
            let expected = probability(i) * n as f64;
            if expected == 0.0 {
                assert_eq!(c, 0, "a sample in texel {i} of probability 0");
            } else if expected < 5.0 {
                small_expected += expected;
                small_count += c as f64;
            } else {
                chi += (c as f64 - expected).powi(2) / expected;
                bins += 1;
            }
        }
        if small_expected > 0.0 {
            chi += (small_count - small_expected).powi(2) / small_expected;
            bins += 1;
        }
        (chi, bins - 1)
    };
    let (chi, dof) = chi_square(&|i| e.texel_probability[i] as f64);
    let limit = dof as f64 + 5.0 * (2.0 * dof as f64).sqrt();
    assert!(dof > 90 && chi < limit, "chi-square {chi} with {dof} dof");
    let lum_total: f64 = e.texels.iter().map(|&t| luminance(t) as f64).sum();
    let (planted, _) = chi_square(&|i| luminance(e.texels[i]) as f64 / lum_total);
    eprintln!("chi-square {chi} dof {dof} limit {limit} planted {planted}");
    assert!(
        planted > 3.0 * limit,
        "planted distribution: chi-square {planted}"
    );
}

/// E[Y(L(w)) / pdf(w)] over 200k samples equals the quadrature integral of Y(L) within
/// 4 standard errors (and the quadrature equals the exact band sum).
#[test]
fn importance_estimate_matches_the_integral() {
    let e = env(16, 8, test_map(16, 8, (3, 5), 1000.0, true, 5), 37.0);
    let exact = exact_luminance_integral(&e);
    let quad = quadrature(8 * 128, 16 * 16, |d| luminance(e.radiance(d)) as f64);
    assert!(
        (quad / exact - 1.0).abs() < 1e-5,
        "quadrature {quad} exact {exact}"
    );
    let mut rng = Pcg32::new(6);
    let values: Vec<f64> = (0..200_000)
        .map(|_| {
            let (d, pdf) = e.sample(rng.next_f32(), rng.next_f32()).unwrap();
            luminance(e.radiance(d)) as f64 / pdf as f64
        })
        .collect();
    let (mean, error) = mean_and_error(&values);
    eprintln!("estimate {mean} +- {error}, quadrature {quad}, exact {exact}");
    assert!(
        (mean - quad).abs() < 4.0 * error,
        "estimate {mean} +- {error}, integral {quad}"
    );
    // The power is pi r^2 times this integral (row-centre quadrature: within ~(pi/H)^2/24).
    let power = e.power(2.0) / (PI64 * 4.0);
    assert!(
        (power / quad - 1.0).abs() < 0.01,
        "power {power} integral {quad}"
    );
}

/// One texel 1000x the rest: importance sampling's variance of the estimate of the integral
/// of luminance is at least 10x lower than uniform sphere sampling's at the same count.
#[test]
fn importance_sampling_beats_uniform_sampling() {
    let (w, h) = (16u32, 8u32);
    let mut texels = vec![Vec3::ONE; (w * h) as usize];
    texels[(5 * w + 3) as usize] = Vec3::splat(1000.0);
    let e = env(w, h, texels, 20.0);
    let exact = exact_luminance_integral(&e);
    let n = 50_000;
    let mut rng = Pcg32::new(7);
    let importance: Vec<f64> = (0..n)
        .map(|_| {
            let (d, pdf) = e.sample(rng.next_f32(), rng.next_f32()).unwrap();
            luminance(e.radiance(d)) as f64 / pdf as f64
        })
        .collect();
    let uniform: Vec<f64> = (0..n)
        .map(|_| {
            let d = uniform_sphere(rng.next_f32(), rng.next_f32());
            luminance(e.radiance(d)) as f64 * 4.0 * PI64
        })
        .collect();
    let (mi, ei) = mean_and_error(&importance);
    let (mu, eu) = mean_and_error(&uniform);
    assert!(
        (mi - exact).abs() < 4.0 * ei,
        "importance {mi} +- {ei} vs {exact}"
    );
    assert!(
        (mu - exact).abs() < 4.0 * eu,
        "uniform {mu} +- {eu} vs {exact}"
    );
    let ratio = (eu / ei).powi(2);
    eprintln!("importance {mi} +- {ei}, uniform {mu} +- {eu}, exact {exact}, ratio {ratio}");
    assert!(
        ratio >= 10.0,
        "variance ratio uniform / importance = {ratio}"
    );
}

#[test]
fn rotation_turns_the_map_about_y() {
    let mut rng = Pcg32::new(8);
    for degrees in [0.0, 37.0, 90.0, -150.0, 720.5] {
        let e = env(4, 2, vec![Vec3::ONE; 8], degrees);
        for _ in 0..1000 {
            let d = uniform_sphere(rng.next_f32(), rng.next_f32());
            assert!((e.to_world(e.to_map(d)) - d).length() < 1e-6);
            assert!((e.to_map(e.to_world(d)) - d).length() < 1e-6);
        }
    }
    // +90 degrees moves the map's centre (map-space -Z) to -X.
    let (w, h) = (16u32, 8u32);
    let texels = test_map(w, h, (8, 4), 1000.0, false, 9);
    let e0 = env(w, h, texels.clone(), 0.0);
    let e90 = env(w, h, texels, 90.0);
    assert!((e90.to_world(Vec3::NEG_Z) - Vec3::NEG_X).length() < 1e-6);
    assert!((e0.to_world(Vec3::NEG_Z) - Vec3::NEG_Z).length() < 1e-6);
    assert_eq!(e0.texel_of_direction(Vec3::NEG_Z), (8, 4));
    assert_eq!(e90.texel_of_direction(Vec3::NEG_X), (8, 4));
    // The brightest direction (the bright texel's centre) turns by 90 degrees about +Y:
    // (x, y, z) -> (z, y, -x).
    let centre = map_to_direction(8.5 / 16.0, 4.5 / 8.0);
    let (d0, d90) = (e0.to_world(centre), e90.to_world(centre));
    assert!((d90 - Vec3::new(d0.z, d0.y, -d0.x)).length() < 1e-6);
    // Horizontally 90 degrees apart, turned counter-clockwise seen from +Y (right-handed).
    let (h0, h90) = (Vec3::new(d0.x, 0.0, d0.z), Vec3::new(d90.x, 0.0, d90.z));
    assert!(h0.dot(h90).abs() < 1e-6 && h0.cross(h90).y > 0.1);
    assert_eq!(e0.radiance(d0), Vec3::splat(1000.0));
    assert_eq!(e90.radiance(d90), Vec3::splat(1000.0));
    // Everywhere: the rotated map seen along R(d) is the original seen along d.
    let mut same = 0;
    for _ in 0..10_000 {
        let d = uniform_sphere(rng.next_f32(), rng.next_f32());
        if e90.radiance(Vec3::new(d.z, d.y, -d.x)) == e0.radiance(d) {
            same += 1;
        }
    }
    assert!(same > 9_990, "{same} of 10000 directions agree");
}

#[test]
fn sample_coordinates_inverts_sample() {
    let e = env(16, 8, test_map(16, 8, (3, 5), 30.0, true, 10), 37.0);
    let mut rng = Pcg32::new(11);
    let mut checked = 0;
    for _ in 0..20_000 {
        let d = uniform_sphere(rng.next_f32(), rng.next_f32());
        if e.pdf(d) == 0.0 {
            continue;
        }
        checked += 1;
        let (u, v) = e.sample_coordinates(d);
        let (back, pdf) = e.sample(u, v).unwrap();
        assert!((back - d).length() < 1e-4, "{d} -> ({u}, {v}) -> {back}");
        assert!((pdf / e.pdf(d) - 1.0).abs() < 1e-3);
    }
    assert!(checked > 15_000);
    for _ in 0..20_000 {
        let (u, v) = (rng.next_f32(), rng.next_f32());
        let (d, _) = e.sample(u, v).unwrap();
        if d.y.abs() > 0.9999 {
            continue; // acos loses t's precision at the poles
        }
        let (bu, bv) = e.sample_coordinates(d);
        assert!(
            (bu - u).abs() < 1e-5 && (bv - v).abs() < 1e-4,
            "({u}, {v}) -> ({bu}, {bv})"
        );
    }
}

#[test]
fn constant_map_is_nearly_uniform_on_the_sphere() {
    let rgb = Vec3::new(0.5, 1.0, 2.0);
    let e = Environment::constant(rgb, 3.0);
    assert_eq!((e.width, e.height), (64, 32));
    assert!((e.mean_radiance() - rgb * 3.0).length() < 1e-5);
    let y = luminance(rgb * 3.0) as f64;
    let power = e.power(2.0);
    let expected = PI64 * 4.0 * 4.0 * PI64 * y;
    eprintln!("constant map power / expected = {}", power / expected);
    assert!(
        (power / expected - 1.0).abs() < 0.005,
        "{power} vs {expected}"
    );
    let uniform = 1.0 / (4.0 * PI64);
    let mut rng = Pcg32::new(12);
    for _ in 0..10_000 {
        let d = uniform_sphere(rng.next_f32(), rng.next_f32());
        let (_, row) = e.texel_of_direction(d);
        let sin_theta = (1.0 - (d.y as f64).powi(2)).sqrt();
        let pdf = e.pdf(d) as f64;
        // Per row: pdf = sin(theta_y) / (4 pi sin(theta)) up to the row sum's midpoint error.
        let shape = uniform * row_sin_theta(row as usize, 32) / sin_theta;
        assert!(
            (pdf / shape - 1.0).abs() < 2e-3,
            "pdf {pdf} vs {shape} at {d}"
        );
        if d.y.abs() < 0.3 {
            assert!(
                (pdf / uniform - 1.0).abs() < 0.02,
                "pdf {pdf} near the equator"
            );
        }
    }
    // At a row centre it is 1 / (4 pi).
    let centre = map_to_direction(0.3, 20.5 / 32.0);
    assert!((e.pdf(centre) as f64 / uniform - 1.0).abs() < 0.005);
    // Rejected input gives a black map through `constant`, an error through `try_constant`.
    assert_eq!(Environment::constant(Vec3::NAN, 1.0).power(1.0), 0.0);
    assert_eq!(Environment::constant(rgb, -1.0).power(1.0), 0.0);
    assert!(Environment::try_constant(rgb, 2.0).is_ok());
    assert!(matches!(
        Environment::try_constant(Vec3::new(1.0, f32::INFINITY, 0.0), 1.0),
        Err(EnvironmentError::NonFinite { x: 0, y: 0, .. })
    ));
}

#[test]
fn black_map_samples_texels_uniformly_with_zero_power() {
    let e = Environment::constant(Vec3::ZERO, 1.0);
    assert_eq!(e.power(10.0), 0.0);
    let p = 1.0 / (64.0 * 32.0);
    assert!(e.texel_probability.iter().all(|&q| (q - p).abs() < 1e-9));
    assert!(e.sample(0.3, 0.7).is_some());
    // Negative texels are clamped to 0.
    let e = env(2, 1, vec![Vec3::new(-1.0, 2.0, -3.0), Vec3::ONE], 0.0);
    assert_eq!(e.texels[0], Vec3::new(0.0, 2.0, 0.0));
}

/// A fresh folder under the system's temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("restir-env-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_maps(dir: &std::path::Path, w: u32, h: u32, texels: &[Vec3]) -> (PathBuf, PathBuf) {
    let hdr = dir.join("map.HDR");
    let pixels: Vec<image::Rgb<f32>> = texels.iter().map(|t| image::Rgb(t.to_array())).collect();
    let file = std::io::BufWriter::new(std::fs::File::create(&hdr).unwrap());
    image::codecs::hdr::HdrEncoder::new(file)
        .encode(&pixels, w as usize, h as usize)
        .unwrap();
    let exr = dir.join("map.exr");
    let flat: Vec<f32> = texels.iter().flat_map(|t| t.to_array()).collect();
    image::Rgb32FImage::from_raw(w, h, flat)
        .unwrap()
        .save(&exr)
        .unwrap();
    (hdr, exr)
}

#[test]
fn loads_hdr_and_exr_maps() {
    let dir = temp_dir("load");
    let (w, h) = (8u32, 4u32);
    let mut rng = Pcg32::new(13);
    let texels: Vec<Vec3> = (0..w * h)
        .map(|_| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0 + 0.01)
        .collect();
    let (hdr, exr) = write_maps(&dir, w, h, &texels);
    for (path, tolerance) in [(&hdr, 0.01), (&exr, 1e-6)] {
        let e = Environment::load(path, 1.0, 0.0).unwrap();
        let scaled = Environment::load(path, 2.5, 45.0).unwrap();
        assert_eq!((e.width, e.height), (w, h));
        assert!((scaled.rotation - 45f32.to_radians()).abs() < 1e-7);
        for (i, t) in texels.iter().enumerate() {
            let (got, s) = (e.texels[i], scaled.texels[i]);
            let rel = ((got - *t).abs() / t.max_element()).max_element();
            assert!(
                rel < tolerance,
                "{} texel {i}: {got} vs {t}",
                path.display()
            );
            assert!((s - got * 2.5).length() <= 1e-5 * s.length());
        }
    }
    // A truncated file is a decode error naming the file.
    for path in [&hdr, &exr] {
        let bytes = std::fs::read(path).unwrap();
        let cut = dir.join(format!(
            "cut.{}",
            path.extension().unwrap().to_string_lossy()
        ));
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let err = Environment::load(&cut, 1.0, 0.0).unwrap_err();
        assert!(matches!(err, EnvironmentError::Decode { .. }), "{err}");
        assert!(err.to_string().contains("cut."), "{err}");
    }
    // A NaN texel in an .exr names the file and the pixel.
    let mut bad = texels.clone();
    bad[w as usize + 3] = Vec3::new(0.0, f32::NAN, 0.0);
    let bad_dir = temp_dir("nan");
    let (_, bad_exr) = write_maps(&bad_dir, w, h, &bad);
    let err = Environment::load(&bad_exr, 1.0, 0.0).unwrap_err();
    assert!(
        matches!(&err, EnvironmentError::InFile { error, .. }
            if matches!(**error, EnvironmentError::NonFinite { x: 3, y: 1, .. })),
        "{err}"
    );
    assert!(err.to_string().contains("(3, 1)"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&bad_dir).unwrap();
}

#[test]
fn bad_input_is_an_error_saying_what_is_wrong() {
    let dir = temp_dir("errors");
    let missing = Environment::load(&dir.join("missing.hdr"), 1.0, 0.0).unwrap_err();
    assert!(
        matches!(missing, EnvironmentError::NotFound { .. }),
        "{missing}"
    );
    assert!(
        missing.to_string().contains("missing.hdr") && missing.to_string().contains("not found")
    );
    let png = dir.join("map.png");
    std::fs::write(&png, b"not an image").unwrap();
    let err = Environment::load(&png, 1.0, 0.0).unwrap_err();
    assert!(
        matches!(err, EnvironmentError::UnsupportedExtension { .. }),
        "{err}"
    );
    assert!(err.to_string().contains(".hdr or .exr") && err.to_string().contains("2x height"));
    let folder = dir.join("folder.exr");
    std::fs::create_dir_all(&folder).unwrap();
    let err = Environment::load(&folder, 1.0, 0.0).unwrap_err();
    assert!(matches!(err, EnvironmentError::Read { .. }), "{err}");
    let garbage = dir.join("garbage.hdr");
    std::fs::write(&garbage, b"#?RADIANCE\nnonsense").unwrap();
    let err = Environment::load(&garbage, 1.0, 0.0).unwrap_err();
    assert!(matches!(err, EnvironmentError::Decode { .. }), "{err}");

    let nan = vec![
        Vec3::ONE,
        Vec3::ONE,
        Vec3::new(f32::NAN, 0.0, 0.0),
        Vec3::ONE,
    ];
    let err = Environment::from_texels(2, 2, nan, 1.0, 0.0).unwrap_err();
    assert!(
        matches!(err, EnvironmentError::NonFinite { x: 0, y: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("(0, 1)") && err.to_string().contains("NaN or infinite"));
    let ones = || vec![Vec3::ONE; 4];
    let err = Environment::from_texels(2, 2, ones(), -1.0, 0.0).unwrap_err();
    assert!(matches!(err, EnvironmentError::Scale { .. }) && err.to_string().contains(">= 0"));
    let err = Environment::from_texels(2, 2, ones(), f32::NAN, 0.0).unwrap_err();
    assert!(matches!(err, EnvironmentError::Scale { .. }), "{err}");
    let err = Environment::from_texels(2, 2, ones(), 1.0, f32::INFINITY).unwrap_err();
    assert!(matches!(err, EnvironmentError::Rotation { .. }), "{err}");
    let err = Environment::from_texels(0, 2, vec![], 1.0, 0.0).unwrap_err();
    assert!(matches!(err, EnvironmentError::Empty { .. }), "{err}");
    let err = Environment::from_texels(2, 2, vec![Vec3::ONE; 3], 1.0, 0.0).unwrap_err();
    assert!(
        matches!(err, EnvironmentError::TexelCount { count: 3, .. }),
        "{err}"
    );
    let huge = vec![Vec3::splat(f32::MAX); 4];
    let err = Environment::from_texels(2, 2, huge, 10.0, 0.0).unwrap_err();
    assert!(
        matches!(err, EnvironmentError::Overflow { x: 0, y: 0, .. }),
        "{err}"
    );
    // Not 2:1 is fine.
    assert!(Environment::from_texels(3, 5, vec![Vec3::ONE; 15], 1.0, 0.0).is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}
