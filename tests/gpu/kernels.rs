//! GPU-vs-CPU tests of the sampling kernels: the WGSL side (`shaders/tests/kernels.wgsl` over
//! `shaders/lib/rng.wgsl`, `reservoir.wgsl` and `sample_light_index` of `lights.wgsl`) must
//! compute what the CPU reference crate `restir-math` computes, on the same inputs:
//! - `rng_sequence`: `Pcg32::for_pixel` + 8 `next_u32` + 8 `next_f32`, bit for bit, for every
//!   thread of several (iteration, seed, stream) triples;
//! - `alias_sample`: the scene's power-proportional alias table sampled with the same two
//!   uniforms picks the same light, 0 mismatches, and the GPU's picks pass a chi-square test
//!   against the lights' power;
//! - `reservoir_stream`: two reservoirs streamed over random weights (zeros included), merged,
//!   finalised with p_hat(y) = 1 + y: the same selected light, w_sum, M and W.
//!
//! The CPU crate is the reference. No Vulkan adapter is a loud failure, never a skip.

use crate::common;

use std::sync::{Arc, OnceLock};
use std::time::Instant;

use glam::{Mat4, Vec3, Vec4};
use restir_gpu::{testing::KernelRunner, GpuContext};
use restir_math::{Pcg32, Reservoir};
use restir_scene::{lights::LightTable, Camera, Material, Scene};

/// The test-kernel file of `shaders/tests/`.
const KERNELS: &str = "kernels";
/// `@workgroup_size` of every entry of `kernels.wgsl`.
const WORKGROUP: u32 = 64;
/// `RNG_DRAWS` of `kernels.wgsl`: draws of each kind per thread.
const RNG_DRAWS: usize = 8;
/// Lights of the many-lights scene.
const LIGHTS: usize = 200;
/// What `reservoir_stream` writes for an empty reservoir.
use crate::common::{chi_square_quantile, pooled_chi_square};
use restir_gpu::constants::NO_LIGHT;

/// One device for all the tests of this binary.
fn gpu() -> Arc<GpuContext> {
    static CTX: OnceLock<Arc<GpuContext>> = OnceLock::new();
    CTX.get_or_init(|| {
        Arc::new(GpuContext::new().expect(
            "the GPU kernel tests need a Vulkan adapter: install mesa-vulkan-drivers \
             (lavapipe); VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json forces it",
        ))
    })
    .clone()
}

fn workgroups(threads: usize) -> u32 {
    (threads as u32).div_ceil(WORKGROUP)
}

/// `LIGHTS` emissive triangles, one material each, whose powers (pi * area * luminance) span
/// about five decades: emission 10^[-2, 2] (log-uniform) times areas 0.5..8, colours varied.
fn many_lights_scene() -> Scene {
    let mut rng = Pcg32::new(2024);
    let mut triangles = Vec::with_capacity(LIGHTS);
    let mut materials = Vec::with_capacity(LIGHTS);
    for i in 0..LIGHTS {
        let centre = Vec3::new(
            (i % 20) as f32 * 3.0,
            (i / 20) as f32 * 3.0,
            4.0 * rng.next_f32(),
        );
        let size = 1.0 + 3.0 * rng.next_f32();
        let positions = [
            centre,
            centre + Vec3::new(size, 0.0, 0.1 * rng.next_f32()),
            centre + Vec3::new(0.3 * rng.next_f32(), size, 0.0),
        ];
        triangles.push(common::flat_triangle(positions, i as u32));
        let scale = 10f32.powf(4.0 * rng.next_f32() - 2.0);
        let tint = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) + 0.05;
        materials.push(Material {
            base_color: Vec4::new(0.5, 0.5, 0.5, 1.0),
            emission: tint * scale,
            ..Default::default()
        });
    }
    Scene {
        environment: None,
        triangles,
        materials,
        textures: vec![],
        punctual_lights: vec![],
        camera: Camera {
            world_from_camera: Mat4::from_translation(Vec3::new(30.0, 15.0, 80.0)),
            yfov: Camera::DEFAULT_YFOV,
        },
        camera_is_default: false,
        camera_animation: None,
        warnings: vec![],
    }
}

/// The kernel runner over the many-lights scene, and its light table.
fn runner() -> (KernelRunner, LightTable) {
    let scene = many_lights_scene();
    let lights = LightTable::build(&scene);
    assert_eq!(lights.len(), LIGHTS, "every triangle of the scene emits");
    let runner = KernelRunner::new(gpu(), &scene, &lights).expect("uploading the test scene");
    (runner, lights)
}

/// |a - b| <= tol * |b| (so exact equality when b is 0), also true for equal bits.
fn close(a: f32, b: f32, tol: f32) -> bool {
    a.to_bits() == b.to_bits() || (a - b).abs() <= tol * b.abs()
}

#[test]
fn rng_matches_cpu_bit_for_bit() {
    const THREADS: usize = 16_384;
    let start = Instant::now();
    let (runner, _) = runner();
    // (iteration, seed, stream): the renderer's small values and the extremes of u32.
    let keys = [
        (0u32, 0u32, 0u32),
        (1, 12_345, 3),
        (977, 0xdead_beef, 7),
        (u32::MAX, u32::MAX, u32::MAX),
    ];
    for (iteration, seed, stream) in keys {
        let input = [iteration, seed, stream, THREADS as u32];
        let gpu: Vec<u32> = runner
            .run(
                KERNELS,
                "rng_sequence",
                &input,
                THREADS * 2 * RNG_DRAWS,
                workgroups(THREADS),
            )
            .expect("rng_sequence");
        let mut mismatches = Vec::new();
        for i in 0..THREADS {
            let mut rng = Pcg32::for_pixel(i as u32, iteration, seed, stream);
            let mut cpu = [0u32; 2 * RNG_DRAWS];
            for word in &mut cpu[..RNG_DRAWS] {
                *word = rng.next_u32();
            }
            for word in &mut cpu[RNG_DRAWS..] {
                *word = rng.next_f32().to_bits();
            }
            let got = &gpu[i * 2 * RNG_DRAWS..(i + 1) * 2 * RNG_DRAWS];
            for (d, (&g, &c)) in got.iter().zip(&cpu).enumerate() {
                if g != c {
                    mismatches.push((i, d, g, c));
                }
            }
        }
        assert!(
            mismatches.is_empty(),
            "key (iteration {iteration}, seed {seed}, stream {stream}): {} of {} words differ; \
             first (thread, draw, gpu, cpu; draws 8.. are f32 bits): {:x?}",
            mismatches.len(),
            THREADS * 2 * RNG_DRAWS,
            &mismatches[..mismatches.len().min(8)]
        );
    }
    eprintln!(
        "rng on {}: {} threads x {} keys x {} words equal in {:.2?}",
        runner.ctx.adapter_description(),
        THREADS,
        keys.len(),
        2 * RNG_DRAWS,
        start.elapsed()
    );
}

#[test]
fn alias_table_matches_cpu_and_follows_power() {
    const SAMPLES: usize = 1 << 20;
    // Standard normal upper quantile for alpha = 1e-3.
    const Z_ALPHA: f64 = 3.090_232;
    let start = Instant::now();
    let (runner, lights) = runner();
    let table = lights.alias.as_ref().expect("the scene has lights");
    let power_span = lights.power.iter().cloned().fold(0.0, f64::max)
        / lights.power.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(power_span > 1e4, "the powers span only {power_span:.0}x");

    let mut rng = Pcg32::new(99);
    let mut uniforms: Vec<f32> = (0..2 * SAMPLES).map(|_| rng.next_f32()).collect();
    // The edges of [0, 1): the first and last column, accept and reject at the extremes.
    let largest_below_one = 1.0 - f32::EPSILON / 2.0;
    let edges = [
        (0.0, 0.0),
        (0.0, largest_below_one),
        (largest_below_one, 0.0),
        (largest_below_one, largest_below_one),
    ];
    for (k, (u1, u2)) in edges.into_iter().enumerate() {
        uniforms[2 * k] = u1;
        uniforms[2 * k + 1] = u2;
    }
    let input: Vec<u32> = uniforms.iter().map(|u| u.to_bits()).collect();
    let gpu: Vec<u32> = runner
        .run(
            KERNELS,
            "alias_sample",
            &input,
            SAMPLES,
            workgroups(SAMPLES),
        )
        .expect("alias_sample");

    let mut mismatches = Vec::new();
    let mut counts = vec![0u64; LIGHTS];
    for (i, &g) in gpu.iter().enumerate() {
        let c = table.sample(uniforms[2 * i], uniforms[2 * i + 1]);
        if g != c {
            mismatches.push((i, uniforms[2 * i], uniforms[2 * i + 1], g, c));
        }
        if let Some(n) = counts.get_mut(g as usize) {
            *n += 1;
        }
    }
    assert!(
        mismatches.is_empty(),
        "{} of {SAMPLES} alias samples differ; first (sample, u1, u2, gpu, cpu): {:?}",
        mismatches.len(),
        &mismatches[..mismatches.len().min(8)]
    );

    // The GPU's picks against the pmf the lights' power implies (not the table's own pmf,
    // so a table that is wrong on both sides still fails).
    let total: f64 = lights.power.iter().sum();
    let expected: Vec<f64> = lights
        .power
        .iter()
        .map(|p| SAMPLES as f64 * p / total)
        .collect();
    let (chi2, cells) = pooled_chi_square(&counts, &expected);
    let dof = cells - 1;
    let quantile = chi_square_quantile(dof, Z_ALPHA);
    eprintln!(
        "alias: {SAMPLES} samples over {LIGHTS} lights (power span {power_span:.1e}) equal; \
         chi2 = {chi2:.1} with {dof} dof ({cells} cells after pooling), 0.999 quantile \
         {quantile:.1}; {:.2?}",
        start.elapsed()
    );
    assert!(dof >= 100, "only {cells} cells after pooling");
    assert!(
        chi2 < quantile,
        "GPU light picks do not follow the power: chi2 = {chi2:.1}, {dof} dof, 0.999 quantile \
         {quantile:.1}"
    );
}

/// One thread's input of `reservoir_stream`: 2n (weight, uniform) pairs, then the merge
/// uniform.
struct StreamInput {
    candidates: Vec<(f32, f32)>,
    merge_u: f32,
}

/// What the kernel writes per thread: (selected light or NO_LIGHT, w_sum, M, W).
#[derive(Clone, Copy, Debug, PartialEq)]
struct StreamOutput {
    light: u32,
    w_sum: f32,
    m: f32,
    big_w: f32,
}

/// The CPU side of `reservoir_stream`, exactly as its doc says: candidates 0..n into `a`,
/// n..2n into `b` (candidate c as light c), `a.merge(b.sample, b.w_sum, b.m, merge_u)`,
/// `finalize_ris(1 + selected)`.
fn cpu_stream(input: &StreamInput, n: usize) -> StreamOutput {
    let mut a = Reservoir::<u32>::empty();
    let mut b = Reservoir::<u32>::empty();
    for (c, &(w, u)) in input.candidates.iter().enumerate() {
        let r = if c < n { &mut a } else { &mut b };
        r.update(c as u32, w, u);
    }
    a.merge(b.sample, b.w_sum, b.m, input.merge_u);
    let light = a.sample.unwrap_or(NO_LIGHT);
    a.finalize_ris(1.0 + light as f32);
    StreamOutput {
        light,
        w_sum: a.w_sum,
        m: a.m,
        big_w: a.big_w,
    }
}

#[test]
fn reservoirs_match_cpu() {
    const THREADS: usize = 8_192;
    const N: usize = 24;
    let start = Instant::now();
    let (runner, _) = runner();
    let mut rng = Pcg32::new(7);
    let inputs: Vec<StreamInput> = (0..THREADS)
        .map(|t| {
            // Every 16th thread has an all-zero first half, second half, or both.
            let zero_a = t % 16 == 1 || t % 16 == 3;
            let zero_b = t % 16 == 2 || t % 16 == 3;
            let candidates = (0..2 * N)
                .map(|c| {
                    let forced_zero = if c < N { zero_a } else { zero_b };
                    let w = if forced_zero || rng.next_f32() < 0.3 {
                        0.0
                    } else {
                        // Normal floats over ~10 decades: 2^[-16, 16) times [1, 2).
                        (1.0 + rng.next_f32()) * (32.0 * rng.next_f32() - 16.0).exp2()
                    };
                    let u = if c % 11 == 5 { 0.0 } else { rng.next_f32() };
                    (w, u)
                })
                .collect();
            StreamInput {
                candidates,
                merge_u: rng.next_f32(),
            }
        })
        .collect();
    let mut words = vec![N as u32, THREADS as u32];
    for input in &inputs {
        for &(w, u) in &input.candidates {
            words.extend([w.to_bits(), u.to_bits()]);
        }
        words.push(input.merge_u.to_bits());
    }
    let gpu: Vec<u32> = runner
        .run(
            KERNELS,
            "reservoir_stream",
            &words,
            4 * THREADS,
            workgroups(THREADS),
        )
        .expect("reservoir_stream");

    let mut mismatches = Vec::new();
    let (mut from_b, mut empty, mut bitwise) = (0, 0, 0);
    for (t, input) in inputs.iter().enumerate() {
        let g = StreamOutput {
            light: gpu[4 * t],
            w_sum: f32::from_bits(gpu[4 * t + 1]),
            m: f32::from_bits(gpu[4 * t + 2]),
            big_w: f32::from_bits(gpu[4 * t + 3]),
        };
        let c = cpu_stream(input, N);
        let ok = g.light == c.light
            && close(g.w_sum, c.w_sum, 1e-6)
            && close(g.m, c.m, 1e-6)
            && close(g.big_w, c.big_w, 1e-6);
        if !ok {
            mismatches.push((t, g, c));
        }
        bitwise += usize::from(
            g.w_sum.to_bits() == c.w_sum.to_bits() && g.big_w.to_bits() == c.big_w.to_bits(),
        );
        from_b += usize::from(c.light != NO_LIGHT && c.light >= N as u32);
        empty += usize::from(c.light == NO_LIGHT);
    }
    assert!(
        mismatches.is_empty(),
        "{} of {THREADS} reservoirs differ; first (thread, gpu, cpu): {:?}",
        mismatches.len(),
        &mismatches[..mismatches.len().min(4)]
    );
    // The streams exercise every branch: merges that take b's sample, and empty reservoirs.
    assert!(from_b > THREADS / 4, "only {from_b} merges took b's sample");
    assert_eq!(
        empty,
        THREADS / 16,
        "the all-zero threads, and only those, stay empty"
    );
    eprintln!(
        "reservoirs: {THREADS} threads x 2 x {N} candidates equal ({bitwise} bit for bit, \
         {from_b} took b's sample, {empty} empty) in {:.2?}",
        start.elapsed()
    );
}

/// The MIS weights of `shaders/lib/mis.wgsl` (what the reuse passes call) against
/// restir-math's `mis_weight` for every mode, over random inputs: 1 to MAX_INPUTS inputs,
/// confidences 0 to 39 (the canonical's at least 1), targets that are 0 with probability 1/4 (occluded or outside the
/// support) and else spread over six decades. Equal values are demanded (the GPU sums in the
/// same order), with a relative 1e-6 of room for a division the driver may round differently.
#[test]
fn mis_weights_match_cpu() {
    use restir_gpu::constants::{bias_code, MAX_INPUTS};
    use restir_math::gris::{mis_weight, BiasMode};
    const CASES: usize = 8192;
    let inputs = MAX_INPUTS as usize;
    let (runner, _) = runner();
    let mut rng = Pcg32::new(2024);
    let mut words = Vec::with_capacity(CASES * (3 + 2 * inputs));
    let mut cases = Vec::with_capacity(CASES);
    for c in 0..CASES {
        let mode = BiasMode::ALL[c % BiasMode::ALL.len()];
        let count = 1 + (rng.next_u32() as usize % inputs);
        let i = rng.next_u32() as usize % count;
        // M_0 >= 1: the canonical reservoir always holds its candidates.
        let m: Vec<f32> = (0..inputs)
            .map(|j| {
                (rng.next_f32() * 40.0)
                    .floor()
                    .max(if j == 0 { 1.0 } else { 0.0 })
            })
            .collect();
        let p: Vec<f32> = (0..inputs)
            .map(|_| {
                if rng.next_f32() < 0.25 {
                    0.0
                } else {
                    10f32.powf(rng.next_f32() * 6.0 - 3.0)
                }
            })
            .collect();
        words.extend([bias_code(mode), count as u32, i as u32]);
        words.extend(m.iter().map(|v| v.to_bits()));
        words.extend(p.iter().map(|v| v.to_bits()));
        cases.push((mode, count, i, m, p));
    }
    let gpu: Vec<f32> = runner
        .run(
            "mis_weights",
            "mis_weights",
            &words,
            CASES,
            workgroups(CASES),
        )
        .expect("mis_weights");
    let mut mismatches = Vec::new();
    for (c, (mode, count, i, m, p)) in cases.iter().enumerate() {
        let cpu = mis_weight(*mode, *i, &m[..*count], &p[..*count]);
        let equal = gpu[c] == cpu || (gpu[c].is_nan() && cpu.is_nan());
        if !equal && !close(gpu[c], cpu, 1e-6) {
            mismatches.push(format!(
                "{mode:?} i={i} of {count}: gpu {} cpu {cpu}",
                gpu[c]
            ));
        }
    }
    assert!(
        mismatches.is_empty(),
        "{} of {CASES} MIS weights differ:\n{}",
        mismatches.len(),
        mismatches[..mismatches.len().min(10)].join("\n")
    );
    // The cases exercise every branch: some weights are 0, some 1, most strictly between.
    let zeros = gpu.iter().filter(|&&w| w == 0.0).count();
    let between = gpu.iter().filter(|&&w| w > 0.0 && w < 1.0).count();
    assert!(
        zeros > CASES / 20 && between > CASES / 2,
        "{zeros} zeros, {between} in (0, 1)"
    );
}
