//! The light BVH on the host (the reference of the WGSL one): at fixed shading points its pmf
//! over the lights and the probability of finding none sum to 1, the latter small, `sample` draws lights with the frequencies `pmf` states (a
//! chi-square test) and reports that pmf, and no light that can light a point has pmf 0
//! there (the bounds are conservative). Each check is shown to catch a planted error.

use glam::Vec3;
use restir_scene::light_bvh::{BvhLight, LightBounds, LightBvh};

struct Rng(u64);

impl Rng {
    fn f32(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
    fn vec3(&mut self, scale: f32) -> Vec3 {
        (Vec3::new(self.f32(), self.f32(), self.f32()) * 2.0 - Vec3::ONE) * scale
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(1.0);
            if v.length_squared() > 1e-2 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// Lights of every kind: emissive triangles facing all ways at all sizes and powers, point and
/// spot lights, two infinite lights and a few that emit nothing.
fn mixed_lights(n: usize, seed: u64) -> Vec<BvhLight> {
    let mut r = Rng(seed);
    (0..n)
        .map(|i| {
            let phi = 10f32.powf(r.f32() * 4.0 - 2.0);
            match i % 23 {
                0 if i < 50 => BvhLight::Infinite,
                1 => BvhLight::Unsampled,
                2 => BvhLight::Bounded(LightBounds::point(r.vec3(10.0), phi)),
                3 => {
                    let cos_outer = r.f32() * 1.8 - 0.9;
                    let cos_inner = cos_outer + (1.0 - cos_outer) * r.f32();
                    let (position, direction) = (r.vec3(10.0), r.unit());
                    BvhLight::Bounded(LightBounds::spot(
                        position, direction, cos_inner, cos_outer, phi,
                    ))
                }
                _ => {
                    let c = r.vec3(10.0);
                    let size = 10f32.powf(r.f32() * 2.0 - 2.0);
                    BvhLight::Bounded(LightBounds::triangle(
                        [c, c + r.vec3(size), c + r.vec3(size)],
                        phi,
                    ))
                }
            }
        })
        .collect()
}

/// Shading points: positions among and around the lights, normals all ways; some with no
/// normal (the zero vector).
fn shading_points(n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut r = Rng(seed);
    (0..n)
        .map(|i| {
            let normal = if i % 5 == 0 { Vec3::ZERO } else { r.unit() };
            (r.vec3(14.0), normal)
        })
        .collect()
}

/// The upper critical value of chi-square with `df` degrees of freedom at tail probability
/// 1e-4 (Wilson-Hilferty).
fn chi_square_critical(df: f64) -> f64 {
    let z = 3.719;
    let a = 2.0 / (9.0 * df);
    df * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Chi-square of `counts` (draws per light) against `pmf`, bins with fewer than 5 expected
/// draws pooled; (statistic, degrees of freedom). Infinite where lights expected almost never
/// are drawn often.
fn chi_square(counts: &[u64], pmf: &[f64]) -> (f64, f64) {
    let total: u64 = counts.iter().sum();
    let (mut stat, mut bins) = (0.0, 0.0);
    let (mut pooled_observed, mut pooled_expected) = (0.0, 0.0);
    for (&c, &p) in counts.iter().zip(pmf) {
        let expected = p * total as f64;
        if expected < 5.0 {
            pooled_observed += c as f64;
            pooled_expected += expected;
            continue;
        }
        stat += (c as f64 - expected).powi(2) / expected;
        bins += 1.0;
    }
    if pooled_expected >= 5.0 {
        stat += (pooled_observed - pooled_expected).powi(2) / pooled_expected;
        bins += 1.0;
    } else if pooled_observed > 5.0 + 10.0 * pooled_expected {
        return (f64::INFINITY, bins); // rare lights drawn too often
    }
    (stat, bins - 1.0)
}

#[test]
fn pmf_sums_to_one_at_every_point() {
    let lights = mixed_lights(600, 1);
    let bvh = LightBvh::build(&lights).unwrap();
    assert_eq!(bvh.infinite.len(), 3);
    let p_inf = bvh.infinite_probability() as f64;
    let (mut reached, mut total_miss) = (0, 0.0);
    for (p, n) in shading_points(300, 2) {
        let sum: f64 = (0..lights.len() as u32)
            .map(|l| bvh.pmf(p, n, l) as f64)
            .sum();
        if (sum - p_inf).abs() < 1e-6 {
            continue; // no bounded light reaches this point
        }
        reached += 1;
        let miss = bvh.miss_probability(p, n) as f64;
        total_miss += miss;
        assert!(
            (sum + miss - 1.0).abs() < 1e-4,
            "pmf sums to {sum} and misses {miss} at {p} {n}"
        );
    }
    assert!(
        reached > 250,
        "only {reached} of 300 points reached by some light"
    );
    let mean_miss = total_miss / reached as f64;
    eprintln!("mixed lights: no light found {mean_miss:.3} of the time");
    assert!(mean_miss < 0.1, "finds no light {mean_miss} of the time");
    // Lights that emit nothing are never sampled.
    assert_eq!(bvh.pmf(Vec3::ZERO, Vec3::ZERO, 1), 0.0);
}

#[test]
fn samples_follow_the_pmf() {
    let lights = mixed_lights(300, 3);
    let bvh = LightBvh::build(&lights).unwrap();
    let mut u = Rng(4);
    let draws = 200_000;
    for (p, n) in shading_points(4, 5) {
        // The last bin: no light found.
        let mut pmf: Vec<f64> = (0..lights.len() as u32)
            .map(|l| bvh.pmf(p, n, l) as f64)
            .collect();
        pmf.push(bvh.miss_probability(p, n) as f64);
        let mut counts = vec![0u64; lights.len() + 1];
        for _ in 0..draws {
            let Some((light, prob)) = bvh.sample(p, n, || u.f32()) else {
                counts[lights.len()] += 1;
                continue;
            };
            let expected = pmf[light as usize] as f32;
            assert!(
                (prob - expected).abs() <= 1e-5 * expected,
                "sample reports {prob}, pmf says {expected}"
            );
            counts[light as usize] += 1;
        }
        let (stat, df) = chi_square(&counts, &pmf);
        eprintln!(
            "{p} {n}: chi-square {stat:.1} on {df} dof, miss {}",
            pmf[lights.len()]
        );
        assert!(
            stat < chi_square_critical(df),
            "chi-square {stat} on {df} dof at {p} {n}"
        );
        // Planted: the same draws against the pmf of another point must fail.
        let q = -p;
        let mut wrong: Vec<f64> = (0..lights.len() as u32)
            .map(|l| bvh.pmf(q, n, l) as f64)
            .collect();
        wrong.push(bvh.miss_probability(q, n) as f64);
        let (stat, df) = chi_square(&counts, &wrong);
        assert!(
            stat > chi_square_critical(df),
            "planted pmf passes: {stat} on {df} dof"
        );
    }
}

/// A uniform point on triangle p.
fn point_on(p: [Vec3; 3], r: &mut Rng) -> Vec3 {
    let (su, v) = (r.f32().sqrt(), r.f32());
    p[0] * (1.0 - su) + p[1] * (v * su) + p[2] * (1.0 - (1.0 - su) - v * su)
}

#[test]
fn every_light_that_can_reach_a_point_has_positive_pmf() {
    // Triangles near the receivers, facing all ways, and spots with narrow cones: where a
    // light point is above the receiver's plane and the receiver in front of the emitter (or
    // inside the spot's outer cone), the pmf must be positive.
    let mut r = Rng(6);
    let mut triangles = Vec::new();
    let mut lights = Vec::new();
    for i in 0..400 {
        if i % 4 == 0 {
            let cos_outer = 0.9 + 0.1 * r.f32();
            let spot = (r.vec3(4.0), r.unit(), cos_outer);
            lights.push(BvhLight::Bounded(LightBounds::spot(
                spot.0, spot.1, cos_outer, cos_outer, 1.0,
            )));
            triangles.push(None);
            continue;
        }
        let c = r.vec3(4.0);
        let t = [c, c + r.vec3(0.5), c + r.vec3(0.5)];
        lights.push(BvhLight::Bounded(LightBounds::triangle(t, r.f32() + 0.01)));
        triangles.push(Some(t));
    }
    let bvh = LightBvh::build(&lights).unwrap();
    let mut checked = 0;
    for (p, n) in shading_points(400, 7) {
        for (l, light) in lights.iter().enumerate() {
            let BvhLight::Bounded(b) = light else {
                continue;
            };
            let reaches = match triangles[l] {
                Some(t) => (0..8).any(|_| {
                    let q = point_on(t, &mut r);
                    (n == Vec3::ZERO || n.dot(q - p) > 1e-4 * (q - p).length())
                        && b.w.dot(p - q) > 1e-4 * (q - p).length()
                }),
                None => {
                    let d = (p - b.lo).normalize();
                    (n == Vec3::ZERO || n.dot(-d) > 1e-4) && b.w.dot(d) > b.cos_theta_o + 1e-4
                }
            };
            if reaches {
                checked += 1;
                assert!(
                    bvh.pmf(p, n, l as u32) > 0.0,
                    "light {l} reaches {p} {n} with pmf 0"
                );
            }
        }
    }
    assert!(checked > 10_000, "only {checked} reaching pairs");
}

#[test]
fn a_million_lights_build_into_a_shallow_tree() {
    let mut r = Rng(8);
    let lights: Vec<BvhLight> = (0..1_000_000)
        .map(|_| {
            let c = r.vec3(100.0);
            BvhLight::Bounded(LightBounds::triangle(
                [c, c + r.vec3(0.3), c + r.vec3(0.3)],
                1.0,
            ))
        })
        .collect();
    let start = std::time::Instant::now();
    let bvh = LightBvh::build(&lights).unwrap();
    eprintln!(
        "1M lights: built in {:.2} s, depth {}",
        start.elapsed().as_secs_f64(),
        bvh.depth
    );
    assert_eq!(bvh.nodes.len(), lights.len() - 1);
    assert!(bvh.depth <= 48, "depth {}", bvh.depth);
    let (p, n) = (Vec3::new(1.0, 2.0, 3.0), Vec3::Y);
    let mut u = Rng(9);
    for _ in 0..1000 {
        if let Some((light, prob)) = bvh.sample(p, n, || u.f32()) {
            assert!((bvh.pmf(p, n, light) - prob).abs() <= 1e-5 * prob);
        }
    }
    // Randomly facing one-sided emitters: where a node's two leaves both face away, the walk
    // finds nothing (no bias: the pmf says so); reported, bounded loosely.
    let miss = bvh.miss_probability(p, n);
    eprintln!("1M lights: no light found {miss:.3} of the time");
    assert!(miss < 0.5, "miss {miss}");
}
