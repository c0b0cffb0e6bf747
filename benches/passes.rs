//! GPU time per pass, from the renderer's timestamp queries, and wall time per frame.
//!
//! One criterion group per pass, named like the pass everywhere else (the WGSL file in
//! `shaders/passes/`, its descriptor in `crates/restir-gpu/src/passes.rs`, the pipeline label
//! and the timing span): primary_rays, nee, initial_ris, visibility, iteration_reuse,
//! spatial_reuse, shade, accumulate. Each is measured with `iter_custom`: the routine renders N
//! iterations and returns the GPU time that pass took over them (`RenderOutput::gpu_ms`), so
//! the time criterion reports is **GPU time of that pass per frame iteration**, not wall time.
//!
//! The passes are `restir_gpu::passes::ALL`, and each is timed in the frame of the first of
//! nee and ris whose schedule records it (the cheapest method that records the pass with the
//! same inputs, since a pass's cost depends only on what it reads); a pass only restir records
//! is timed in each of its two restir frames, since they run it differently.
//! - primary_rays and accumulate do the same work under every method: timed under nee.
//! - nee: under nee. initial_ris and visibility run before any reuse, identically under ris and
//!   restir: timed under ris, with the default 8 candidates.
//! - shade: under ris (the selected sample after the visibility pass, no ray).
//! - light_tiles and spatial_reuse: under `restir`, the defaults (pairwise, one spatial pass
//!   of 4 neighbours, visibility only in the shading, so spatial_reuse traces no ray), and
//!   spatial_reuse again under `restir mis 2x5`.
//! - iteration_reuse: under `restir mis 2x5` only, the restir with visibility in the reuse of
//!   the first sessions: MIS bias correction, 32 candidates, 2 spatial passes x 5 neighbours
//!   in a 30-pixel radius, reuse across iterations with M cap 20, shading the inputs (so that
//!   spatial_reuse includes the selection-averaged estimate and shade traces no shadow ray).
//! - The summary names each timing by pass and frame, e.g. "spatial_reuse (restir)".
//!
//! What one unit (one criterion iteration) is: the GPU time of that pass in one frame
//! iteration. Every pass but spatial_reuse is one dispatch per iteration; `spatial_reuse` runs
//! `spatial_passes` times per iteration, so under `restir mis 2x5` its unit is all
//! **2 dispatches** of one iteration.
//! `iteration_reuse` runs only from iteration 1 on (iteration 0 has no history): the routine
//! renders N + 1 iterations and returns the time of the N reuse dispatches.
//!
//! - path_start, path_extend, path_shade and path_shadow (the path tracer of `--max-depth`):
//!   under nee with max depth 3 (`BENCH_MAX_DEPTH`). Their unit is all the dispatches of one
//!   iteration: path_extend and path_shade run 3 times (bounces 0-2), path_shadow twice.
//!
//! The group `frame` measures the wall time of one whole iteration (recording, submission, GPU
//! work, wait, timestamp readback) per frame (nee, ris, restir, restir mis 2x5), so their
//! ratios come from one run; see `frame_wall_time` for how iteration 0 (restir without a
//! history) is kept out of it.
//!
//! Scenes: the bundled Cornell box (1 emitter) and the 400-light stage (`many-lights.gltf`), at
//! 128x128 by default so that a whole `cargo bench --bench passes` on lavapipe (2 CPU cores)
//! takes a few minutes. `RESTIR_BENCH_SIZE=WxH` sets the size for a real GPU, e.g.
//! `RESTIR_BENCH_SIZE=1920x1080 cargo bench --bench passes`. After criterion's own report the
//! bench prints a summary table: the mean per unit over every sample it took (warm-up included).
//!
//! `RESTIR_BENCH_BVH=bvh2|cwbvh` picks the BVH layout the renderers traverse [default: the
//! renderer's default, cwbvh].
//!
//! No Vulkan adapter, or an adapter without timestamp queries, is a loud failure, never a skip
//! and never a table of zeros.

mod common;

use std::{collections::BTreeMap, time::Duration};

use criterion::{BenchmarkId, Criterion, SamplingMode};
use restir_gpu::{
    passes, schedule::schedule, BiasMode, Method, RenderOutput, RenderSettings, Renderer,
    RestirSettings, Shading, Visibility,
};
use restir_scene::lights::LightTable;

/// The frames timed, by label: nee, ris and restir with their defaults, and restir with the
/// visibility in the reuse of the header (`restir mis 2x5`).
fn methods() -> [(&'static str, Method); 4] {
    [
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("restir", Method::restir()),
        (
            "restir mis 2x5",
            Method::Restir(RestirSettings {
                candidates: 32,
                spatial_passes: SPATIAL_PASSES,
                neighbors: NEIGHBORS,
                bias: BiasMode::Mis,
                reuse_iterations: true,
                shading: Shading::Inputs,
                visibility: Visibility::Reuse,
                light_tiles: false,
                ..Default::default()
            }),
        ),
    ]
}

/// One timed pass: the pass, the label of the frame it is timed in, that frame's method and
/// max depth.
#[derive(Clone, Copy)]
struct Timed {
    pass: &'static str,
    frame: &'static str,
    method: Method,
    max_depth: u32,
}

impl Timed {
    /// The name of this timing in the summary and criterion's id.
    fn label(&self) -> String {
        if self.max_depth > 1 {
            format!("{} ({}, depth {})", self.pass, self.frame, self.max_depth)
        } else {
            format!("{} ({})", self.pass, self.frame)
        }
    }
}

/// The max depth the path tracer's passes are timed at.
const BENCH_MAX_DEPTH: u32 = 3;

/// Every pass with the frame it is timed in (see the header): the first of nee and ris (at
/// max depth 1) that records it; else each restir frame that records it (the defaults and
/// `restir mis 2x5` run different reuse passes); else nee at max depth `BENCH_MAX_DEPTH`
/// for the path tracer's passes.
fn timed_passes() -> Vec<Timed> {
    let records = |t: &Timed| {
        let s = RenderSettings {
            method: t.method,
            max_depth: t.max_depth,
            ..Default::default()
        };
        schedule(&s, 1)
            .iter()
            .any(|step| step.pass().map(|p| p.name) == Some(t.pass))
    };
    let mut out = Vec::new();
    for pass in passes::ALL {
        let frames = methods().map(|(frame, method)| Timed {
            pass: pass.name,
            frame,
            method,
            max_depth: 1,
        });
        let baseline = frames[..2].iter().copied().find(records);
        let restir: Vec<Timed> = frames[2..].iter().copied().filter(records).collect();
        let path = Timed {
            pass: pass.name,
            frame: "nee",
            method: Method::Nee,
            max_depth: BENCH_MAX_DEPTH,
        };
        match (baseline, restir.is_empty()) {
            (Some(t), _) => out.push(t),
            (None, false) => out.extend(restir),
            (None, true) if records(&path) => out.push(path),
            _ => panic!("no method records the pass {}", pass.name),
        }
    }
    out
}

const SCENES: [(&str, &str); 2] = [
    ("cornell-box", "assets/cornell-box.gltf"),
    ("many-lights", "assets/many-lights.gltf"),
];

const DEFAULT_SIZE: (u32, u32) = (128, 128);
const SPATIAL_PASSES: u32 = 2;
const NEIGHBORS: u32 = 5;

/// Iterations rendered per scene and method before any measurement: llvmpipe compiles a shader
/// at its first dispatch, not at pipeline creation, and criterion's `--quick` mode has no
/// warm-up of its own.
const PRE_WARM_ITERATIONS: u32 = 3;

/// The BVH layout the renderers traverse: `RESTIR_BENCH_BVH=bvh2|cwbvh` [default: the
/// renderer's default], so that two runs give the per-pass times of both.
fn bvh_layout() -> restir_gpu::constants::BvhLayout {
    std::env::var("RESTIR_BENCH_BVH").map_or_else(
        |_| Default::default(),
        |s| {
            s.parse()
                .unwrap_or_else(|e| panic!("RESTIR_BENCH_BVH: {e}"))
        },
    )
}

fn main() {
    let mut criterion = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();

    let (width, height) = common::bench_size(DEFAULT_SIZE);
    let ctx = common::gpu();
    if !ctx.timestamps {
        panic!(
            "the adapter `{}` has no timestamp queries (wgpu::Features::TIMESTAMP_QUERY): the \
             per-pass benches report GPU time and cannot run without them",
            ctx.adapter_description()
        );
    }
    eprintln!(
        "adapter: {}, BVH: {}\nsize: {width}x{height}, restir: {:?} bias, {SPATIAL_PASSES} spatial \
         passes x {NEIGHBORS} neighbours, reuse across iterations",
        ctx.adapter_description(),
        bvh_layout(),
        BiasMode::Mis,
    );

    let mut scenes: Vec<(&'static str, Renderer)> = SCENES
        .iter()
        .map(|&(name, file)| {
            let path = common::asset(file);
            let scene = restir::cli::load_scene(Some(&path))
                .unwrap_or_else(|e| panic!("loading {}: {e:#}", path.display()));
            let lights = LightTable::build(&scene);
            let mut renderer = Renderer::with_bvh(ctx.clone(), &scene, &lights, bvh_layout())
                .unwrap_or_else(|e| panic!("building the renderer for {name}: {e}"));
            for (_, method) in methods() {
                render(
                    &mut renderer,
                    width,
                    height,
                    (method, 1),
                    PRE_WARM_ITERATIONS,
                );
            }
            for max_depth in [1, BENCH_MAX_DEPTH] {
                let frame = (Method::Nee, max_depth);
                render(&mut renderer, width, height, frame, PRE_WARM_ITERATIONS);
            }
            (name, renderer)
        })
        .collect();

    let size = format!("{width}x{height}");
    // (bench, scene) -> (total time, total units), bench = a pass or `frame/<method>`: the
    // summary printed at the end.
    let mut summary: BTreeMap<(String, &str), (Duration, u64)> = BTreeMap::new();

    for timed in timed_passes() {
        let mut group = criterion.benchmark_group(timed.pass);
        group.sampling_mode(SamplingMode::Flat);
        for &mut (scene, ref mut renderer) in scenes.iter_mut() {
            let total = summary.entry((timed.label(), scene)).or_default();
            let id = format!("{scene}/{}", timed.frame.replace(' ', "-"));
            group.bench_function(BenchmarkId::new(id, &size), |b| {
                b.iter_custom(|units| {
                    let frame = (timed.method, timed.max_depth);
                    let t = pass_gpu_time(renderer, width, height, timed.pass, frame, units);
                    total.0 += t;
                    total.1 += units;
                    t
                })
            });
        }
        group.finish();
    }

    let mut group = criterion.benchmark_group("frame");
    group.sampling_mode(SamplingMode::Flat);
    for &mut (scene, ref mut renderer) in scenes.iter_mut() {
        for (frame, method) in methods() {
            let total = summary
                .entry((format!("frame/{frame}"), scene))
                .or_default();
            group.bench_function(
                BenchmarkId::new(frame.replace(' ', "-"), format!("{scene}/{size}")),
                |b| {
                    b.iter_custom(|units| {
                        let t = frame_wall_time(renderer, width, height, (method, 1), units);
                        total.0 += t;
                        total.1 += units;
                        t
                    })
                },
            );
        }
    }
    group.finish();

    criterion.final_summary();
    print_summary(&summary, &size);
}

fn settings(
    width: u32,
    height: u32,
    (method, max_depth): (Method, u32),
    spp: u32,
) -> RenderSettings {
    RenderSettings {
        width,
        height,
        spp,
        method,
        max_depth,
        ..RenderSettings::default()
    }
}

/// Renders `spp` iterations; fails loudly on any error and on a render without GPU timings.
/// `frame`: the method and the max depth.
fn render(
    renderer: &mut Renderer,
    width: u32,
    height: u32,
    frame: (Method, u32),
    spp: u32,
) -> RenderOutput {
    let method = frame.0;
    let s = settings(width, height, frame, spp);
    s.validate()
        .unwrap_or_else(|e| panic!("bench settings are invalid: {e}"));
    let out = renderer
        .render(&s, &mut |_| {})
        .unwrap_or_else(|e| panic!("rendering {spp} iterations of {}: {e}", method.name()));
    assert_eq!(out.iterations, spp, "the render stopped early");
    if out.gpu_ms.is_empty() {
        panic!(
            "the render returned no GPU timings although the adapter `{}` reports timestamp \
             queries: the per-pass benches cannot report GPU time",
            renderer.ctx.adapter_description()
        );
    }
    out
}

/// GPU time of `pass` over `units` units (see the header for what a unit is).
fn pass_gpu_time(
    renderer: &mut Renderer,
    width: u32,
    height: u32,
    pass: &str,
    frame: (Method, u32),
    units: u64,
) -> Duration {
    let method = frame.0;
    if units == 0 {
        return Duration::ZERO;
    }
    let units = u32::try_from(units).expect("criterion asked for over 2^32 iterations");
    // iteration_reuse has no dispatch in iteration 0.
    let spp = if pass == "iteration_reuse" {
        units + 1
    } else {
        units
    };
    let gpu_ms = render(renderer, width, height, frame, spp).gpu_ms;
    let ms = *gpu_ms.get(pass).unwrap_or_else(|| {
        panic!(
            "{} recorded no timestamp span `{pass}` (spans: {:?})",
            method.name(),
            gpu_ms.keys().collect::<Vec<_>>()
        )
    });
    Duration::from_secs_f64(ms / 1000.0)
}

/// Wall time of `units` whole iterations of `method`: a render of `units + 1` iterations minus
/// a render of 1. The difference is `units` iterations that all follow iteration 0 (so restir's
/// all reuse a history), with the renderer's per-submission cost shared out over them however
/// it batches iterations into submissions; the one-off work of a render cancels.
fn frame_wall_time(
    renderer: &mut Renderer,
    width: u32,
    height: u32,
    frame: (Method, u32),
    units: u64,
) -> Duration {
    if units == 0 {
        return Duration::ZERO;
    }
    let units = u32::try_from(units).expect("criterion asked for over 2^32 iterations");
    let first = render(renderer, width, height, frame, 1).render_seconds;
    let all = render(renderer, width, height, frame, units + 1).render_seconds;
    // Noise could make a difference of one cheap iteration negative; criterion needs >= 0.
    Duration::from_secs_f64((all - first).max(0.0))
}

fn print_summary(summary: &BTreeMap<(String, &str), (Duration, u64)>, size: &str) {
    let mean_ms = |bench: &str, scene: &str| -> Option<f64> {
        let &(t, n) = summary.get(&(bench.to_string(), scene))?;
        (n > 0).then(|| t.as_secs_f64() * 1000.0 / n as f64)
    };
    let scenes: Vec<&str> = SCENES.iter().map(|&(name, _)| name).collect();
    let cell = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |ms| format!("{ms:.3}"));

    println!("\nsummary at {size}: mean over every sample taken (warm-up included)");
    print!("{:<34}", "GPU ms per unit");
    for s in &scenes {
        print!("{s:>18}");
    }
    println!();
    for timed in timed_passes() {
        let label = timed.label();
        print!("{label:<34}");
        for s in &scenes {
            print!("{:>18}", cell(mean_ms(&label, s)));
        }
        println!();
    }
    print!("{:<34}", "frame wall ms (ratio to nee)");
    for s in &scenes {
        print!("{s:>18}");
    }
    println!();
    for (frame, _) in methods() {
        print!("{frame:<34}");
        for s in &scenes {
            let ms = mean_ms(&format!("frame/{frame}"), s);
            let nee = mean_ms("frame/nee", s);
            let text = match (ms, nee) {
                (Some(ms), Some(nee)) if nee > 0.0 => format!("{ms:.2} ({:.1}x)", ms / nee),
                _ => cell(ms),
            };
            print!("{text:>18}");
        }
        println!();
    }
}
