//! `restir bench-rays`: ray throughput of every traversal on the same rays, in one run.
//!
//! Three ray sets, generated on the CPU from the scene's camera, one ray per pixel:
//! - primary: camera rays through jittered pixel positions (coherent);
//! - shadow: from each primary hit to a light point drawn from the power pmf, ending just
//!   short of it, answered as occlusion queries (what nee and the reuse passes trace);
//! - incoherent: from each primary hit in a uniformly random direction of the hemisphere the
//!   camera sees (closest hit).
//!
//! Rows: the WGSL BVH2 and CWBVH traversals (at each measured workgroup shape), the hardware
//! ray queries (`hw`, where the device has them: the same kernel with hw.wgsl's traverse), and
//! obvhs' CPU traversal of the two trees over the same rays on all cores, the anchor on a
//! machine whose GPU is a CPU rasteriser. Every GPU answer is checked against the CPU answer
//! for the same tree (for hw, the BVH2 whose leaf order its BLAS is fed in): a disagreement is
//! reported in the table. hw's closest hits on another triangle at the CPU's hit point (a
//! shared edge) are counted as ties, not mismatches.

use std::{path::PathBuf, sync::Arc, time::Instant};

use anyhow::{bail, Result};
use clap::Args;
use glam::{Vec2, Vec3};
use restir_bvh::{BuildQuality, BvhLayout, GpuBvh};
use restir_gpu::{
    constants::NO_HIT,
    raytrace::{Query, RayTracer, TraceRay},
    GpuContext,
};
use restir_math::Pcg32;
use restir_scene::{
    lights::{LightSource, LightTable},
    PunctualKind, Scene,
};
use serde::Serialize;

use crate::scene;

#[derive(Args, Debug)]
pub struct BenchRaysArgs {
    /// The scene (.gltf or .glb). Without one (and without --generated-triangles), the
    /// bundled many-light stage.
    #[arg(conflicts_with = "generated_triangles")]
    pub scene: Option<PathBuf>,
    /// Instead of a file: the many-light stage with spheres on its floor, at least this many
    /// triangles in all (e.g. 1000000).
    #[arg(long)]
    pub generated_triangles: Option<usize>,
    /// Rays per set: one per pixel of a WIDTH x HEIGHT image.
    #[arg(long, default_value_t = 256)]
    pub width: u32,
    #[arg(long, default_value_t = 256)]
    pub height: u32,
    /// Rounds of measurement: each round traces every set once with every traversal, in
    /// turn, so that a drift of the machine's speed affects every row alike; the table shows
    /// the median round.
    #[arg(long, default_value_t = 7)]
    pub rounds: u32,
    /// CPU threads of the obvhs rows [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Also measure the GPU traversals at the 64 x 1 and 32 x 1 workgroup shapes.
    #[arg(long)]
    pub workgroups: bool,
    /// Also build the BVHs at every obvhs build preset: build seconds and GPU shadow-ray
    /// throughput of each.
    #[arg(long)]
    pub build_presets: bool,
    /// Write the rows as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// The three ray sets, each laid out as the image (a pixel whose camera ray missed has no
/// shadow or incoherent ray).
pub struct RaySets {
    pub width: u32,
    pub primary: Vec<TraceRay>,
    pub shadow: Vec<TraceRay>,
    pub incoherent: Vec<TraceRay>,
}

impl RaySets {
    /// (name, rays, query) of each set.
    pub fn sets(&self) -> [(&'static str, &[TraceRay], Query); 3] {
        [
            ("primary", &self.primary, Query::Closest),
            ("shadow", &self.shadow, Query::Occluded),
            ("incoherent", &self.incoherent, Query::Closest),
        ]
    }
}

/// The ray origin pushed off a surface (Wächter and Binder, Ray Tracing Gems ch. 6), as
/// `offset_ray_origin` in shaders/lib/math.wgsl.
fn offset_origin(p: Vec3, n: Vec3) -> Vec3 {
    let offset = |p: f32, n: f32| {
        if p.abs() < 1.0 / 32.0 {
            p + n / 65536.0
        } else {
            let i = (256.0 * n) as i32;
            f32::from_bits((p.to_bits() as i32 + if p < 0.0 { -i } else { i }) as u32)
        }
    };
    Vec3::new(offset(p.x, n.x), offset(p.y, n.y), offset(p.z, n.z))
}

fn ray(origin: Vec3, direction: Vec3, tmax: f32) -> TraceRay {
    TraceRay {
        origin: [origin.x, origin.y, origin.z, 0.0],
        direction: [direction.x, direction.y, direction.z, tmax],
    }
}

/// A point on light `source` for the shadow ray from `p`: (direction, distance).
fn light_direction(scene: &Scene, source: LightSource, p: Vec3, u: Vec2) -> (Vec3, f32) {
    match source {
        LightSource::Triangle { triangle } => {
            let t = &scene.triangles[triangle as usize].positions;
            let su = u.x.sqrt();
            let (b0, b1) = (1.0 - su, u.y * su);
            let q = b0 * t[0] + b1 * t[1] + (1.0 - b0 - b1) * t[2];
            ((q - p).normalize_or_zero(), (q - p).length())
        }
        LightSource::Punctual { index } => {
            let l = &scene.punctual_lights[index as usize];
            match l.kind {
                PunctualKind::Directional => (-l.direction.normalize_or_zero(), f32::MAX),
                _ => (
                    (l.position - p).normalize_or_zero(),
                    (l.position - p).length(),
                ),
            }
        }
        LightSource::Environment => {
            match scene.environment.as_ref().and_then(|e| e.sample(u.x, u.y)) {
                Some((d, _)) => (d, f32::MAX),
                None => (Vec3::Y, f32::MAX),
            }
        }
    }
}

/// The rays of one run, generated from the camera and the CPU traversal of `bvh`.
pub fn generate_rays(
    scene: &Scene,
    lights: &LightTable,
    bvh: &GpuBvh,
    gpu_triangles: &[[Vec3; 3]],
    width: u32,
    height: u32,
    seed: u32,
) -> RaySets {
    let c = &scene.camera;
    let tan_half = (0.5 * c.yfov).tan();
    let aspect = width as f32 / height as f32;
    let mut sets = RaySets {
        width,
        primary: Vec::new(),
        shadow: Vec::new(),
        incoherent: Vec::new(),
    };
    for pixel in 0..width * height {
        let mut rng = Pcg32::new(seed.wrapping_mul(0x9E37_79B9) ^ pixel);
        let film = Vec2::new(
            (pixel % width) as f32 + rng.next_f32(),
            (pixel / width) as f32 + rng.next_f32(),
        );
        let ndc = Vec2::new(
            (2.0 * film.x / width as f32 - 1.0) * aspect * tan_half,
            (1.0 - 2.0 * film.y / height as f32) * tan_half,
        );
        let d = (c.forward() + ndc.x * c.right() + ndc.y * c.up()).normalize();
        sets.primary.push(ray(c.position(), d, f32::MAX));
        let Some((tri, t)) = bvh.closest_hit(gpu_triangles, c.position(), d, f32::MAX) else {
            sets.shadow.push(TraceRay::NONE);
            sets.incoherent.push(TraceRay::NONE);
            continue;
        };
        let [p0, p1, p2] = gpu_triangles[tri as usize];
        let mut n = (p1 - p0).cross(p2 - p0).normalize_or_zero();
        if n.dot(d) > 0.0 {
            n = -n;
        }
        let origin = offset_origin(c.position() + t * d, n);
        sets.shadow.push(match &lights.alias {
            Some(alias) => {
                let i = alias.sample(rng.next_f32(), rng.next_f32());
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                let (wi, distance) = light_direction(scene, lights.sources[i as usize], origin, u);
                let tmax = if distance >= f32::MAX {
                    f32::MAX
                } else {
                    distance * (1.0 - 1e-4)
                };
                ray(origin, wi, tmax)
            }
            None => TraceRay::NONE,
        });
        let (z, phi) = (rng.next_f32(), 2.0 * std::f32::consts::PI * rng.next_f32());
        let r = (1.0 - z * z).max(0.0).sqrt();
        let (t1, t2) = n.any_orthonormal_pair();
        let wi = z * n + r * phi.cos() * t1 + r * phi.sin() * t2;
        sets.incoherent.push(ray(origin, wi, f32::MAX));
    }
    sets
}

/// obvhs' CPU traversal of `bvh` over `rays` on `threads` threads: the answers (as the GPU
/// kernel gives them) and the wall seconds.
pub fn cpu_trace(
    bvh: &GpuBvh,
    gpu_triangles: &[[Vec3; 3]],
    rays: &[TraceRay],
    query: Query,
    threads: usize,
) -> (Vec<u32>, f64) {
    let mut out = vec![0u32; rays.len()];
    let answer = |r: &TraceRay| -> u32 {
        if !r.is_some() {
            return if query == Query::Closest { NO_HIT } else { 0 };
        }
        let o = Vec3::from_slice(&r.origin[..3]);
        let d = Vec3::from_slice(&r.direction[..3]);
        match query {
            Query::Closest => bvh
                .closest_hit(gpu_triangles, o, d, r.direction[3])
                .map_or(NO_HIT, |(t, _)| t),
            Query::Occluded => bvh.any_hit(gpu_triangles, o, d, r.direction[3]) as u32,
        }
    };
    let start = Instant::now();
    // Chunks of 256 rays, dealt round-robin: neighbouring rays cost about the same, so every
    // thread gets a similar share of each region of the image.
    const CHUNK: usize = 256;
    let threads = threads.max(1);
    let mut per_thread: Vec<Vec<(usize, &mut [u32])>> = (0..threads).map(|_| Vec::new()).collect();
    for (k, chunk) in out.chunks_mut(CHUNK).enumerate() {
        per_thread[k % threads].push((k * CHUNK, chunk));
    }
    std::thread::scope(|s| {
        for work in per_thread {
            let answer = &answer;
            s.spawn(move || {
                for (first, chunk) in work {
                    for (j, slot) in chunk.iter_mut().enumerate() {
                        *slot = answer(&rays[first + j]);
                    }
                }
            });
        }
    });
    (out, start.elapsed().as_secs_f64())
}

/// One row of the table.
#[derive(Debug, Serialize)]
pub struct Row {
    pub traversal: String,
    pub layout: BvhLayout,
    /// Million rays per second: primary, shadow, incoherent.
    pub mrays_per_s: [f64; 3],
    /// Answers that differ from obvhs' CPU traversal of the same tree (GPU rows).
    pub mismatches: Option<usize>,
    /// hw rows: closest hits on another triangle that holds the CPU's hit point.
    pub ties: Option<usize>,
    /// obvhs' build; for hw, plus the device's acceleration-structure build.
    pub build_seconds: f64,
}

#[derive(Debug, Serialize)]
pub struct Report {
    pub scene: String,
    pub triangles: usize,
    pub rays_per_set: [usize; 3],
    pub adapter: String,
    pub cpu_threads: usize,
    pub rows: Vec<Row>,
    /// (layout, preset, build seconds, GPU shadow Mrays/s), with --build-presets.
    pub build_presets: Vec<(BvhLayout, &'static str, f64, f64)>,
    /// Why a traversal has no rows (hw on a device without ray queries).
    pub notes: Vec<String>,
}

/// The workgroup shapes measured: the passes' own first.
const SHAPES: [[u32; 2]; 3] = [[8, 8], [64, 1], [32, 1]];

/// Runs the benchmark and returns its report.
pub fn measure(args: &BenchRaysArgs) -> Result<Report> {
    if args.width == 0 || args.height == 0 {
        bail!("--width and --height must be at least 1");
    }
    let (scene, name) = match (&args.scene, args.generated_triangles) {
        (_, Some(n)) => (
            restir_scene::generate::dense_stage(n)?,
            format!("generated stage with spheres (>= {n} triangles)"),
        ),
        (Some(p), None) => (scene::load_scene(Some(p))?, p.display().to_string()),
        (None, None) => (
            restir_scene::load_slice(include_bytes!("../assets/many-lights.gltf"), None)?,
            "bundled many-lights stage".to_string(),
        ),
    };
    let lights = LightTable::build(&scene);
    let ctx = Arc::new(GpuContext::new()?);
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let shapes: &[[u32; 2]] = if args.workgroups {
        &SHAPES
    } else {
        &SHAPES[..1]
    };

    let mut notes = Vec::new();
    let layouts: Vec<BvhLayout> = BvhLayout::ALL
        .into_iter()
        .filter(|l| {
            let runs = !l.is_hardware() || ctx.ray_queries;
            if !runs {
                notes.push(format!(
                    "no hw rows: {}",
                    restir_gpu::GpuError::NoRayQuery {
                        adapter: ctx.adapter_info.name.clone()
                    }
                ));
            }
            runs
        })
        .collect();
    let mut tracers = layouts
        .iter()
        .map(|&layout| RayTracer::new(ctx.clone(), &scene, &lights, layout))
        .collect::<Result<Vec<_>, _>>()?;
    // One set of rays for every row, generated from the first tree.
    let sets = generate_rays(
        &scene,
        &lights,
        &tracers[0].scene().bvh,
        &tracers[0].scene().gpu_triangles,
        args.width,
        args.height,
        args.seed,
    );
    let rays_per_set = sets.sets().map(|(_, r, _)| active(r));
    // The rows: (tracer, Some(workgroup shape)) for the GPU, (tracer, None) for the CPU.
    let mut plan: Vec<(usize, Option<[u32; 2]>)> = Vec::new();
    for t in 0..tracers.len() {
        plan.extend(shapes.iter().map(|&s| (t, Some(s))));
    }
    // obvhs' CPU rows, one per tree (hw's CPU twin is the BVH2's).
    plan.extend(
        (0..tracers.len())
            .filter(|&t| !layouts[t].is_hardware())
            .map(|t| (t, None)),
    );
    // seconds[row][set]: one entry per round.
    let mut seconds = vec![[Vec::new(), Vec::new(), Vec::new()]; plan.len()];
    let mut mismatches = vec![0usize; plan.len()];
    let mut ties = vec![0usize; plan.len()];
    for (k, (_, rays, query)) in sets.sets().into_iter().enumerate() {
        let lists = tracers
            .iter()
            .map(|t| t.upload(rays, sets.width))
            .collect::<Result<Vec<_>, _>>()?;
        let cpu_answers: Vec<Vec<u32>> = tracers
            .iter()
            .map(|t| {
                cpu_trace(
                    &t.scene().bvh,
                    &t.scene().gpu_triangles,
                    rays,
                    query,
                    threads,
                )
                .0
            })
            .collect();
        for round in 0..args.rounds.max(1) {
            for (row, &(t, shape)) in plan.iter().enumerate() {
                let tracer = &mut tracers[t];
                let (answers, s) = match shape {
                    Some(shape) => tracer.trace(&lists[t], query, shape, 1)?,
                    None => cpu_trace(
                        &tracer.scene().bvh,
                        &tracer.scene().gpu_triangles,
                        rays,
                        query,
                        threads,
                    ),
                };
                if round == 0 && shape.is_some() {
                    let scene = tracer.scene();
                    for (i, (a, b)) in answers.iter().zip(&cpu_answers[t]).enumerate() {
                        if a == b {
                            continue;
                        }
                        if layouts[t].is_hardware()
                            && query == Query::Closest
                            && is_tie(&scene.bvh, &scene.gpu_triangles, &rays[i], *a)
                        {
                            ties[row] += 1;
                        } else {
                            mismatches[row] += 1;
                        }
                    }
                }
                seconds[row][k].push(s);
            }
        }
    }
    let rows: Vec<Row> = plan
        .iter()
        .enumerate()
        .map(|(row, &(t, shape))| Row {
            traversal: match shape {
                Some(s) if layouts[t].is_hardware() => {
                    format!("WGSL ray query, {}x{}", s[0], s[1])
                }
                Some(s) => format!("WGSL, {}x{}", s[0], s[1]),
                None => format!("obvhs CPU, {threads} threads"),
            },
            layout: tracers[t].scene().bvh.layout,
            mrays_per_s: std::array::from_fn(|k| {
                rays_per_set[k] as f64 / median(&seconds[row][k]) / 1e6
            }),
            mismatches: shape.map(|_| mismatches[row]),
            ties: (shape.is_some() && layouts[t].is_hardware()).then_some(ties[row]),
            build_seconds: tracers[t].scene().bvh.build_seconds
                + tracers[t]
                    .scene()
                    .accel
                    .as_ref()
                    .map_or(0.0, |a| a.build_seconds),
        })
        .collect();

    let mut build_presets = Vec::new();
    if args.build_presets {
        for layout in BvhLayout::SOFTWARE {
            for quality in BuildQuality::ALL {
                let mut tracer =
                    RayTracer::with_quality(ctx.clone(), &scene, &lights, layout, quality)?;
                let list = tracer.upload(&sets.shadow, sets.width)?;
                let (_, seconds) =
                    tracer.trace(&list, Query::Occluded, SHAPES[0], args.rounds.max(1))?;
                build_presets.push((
                    layout,
                    quality.name(),
                    tracer.scene().bvh.build_seconds,
                    list.active as f64 / seconds / 1e6,
                ));
            }
        }
    }
    Ok(Report {
        scene: name,
        triangles: scene.triangles.len(),
        rays_per_set,
        adapter: ctx.adapter_description(),
        cpu_threads: threads,
        rows,
        build_presets,
        notes,
    })
}

/// Whether the GPU's closest hit `gpu` on `ray` is another triangle than the CPU's that holds
/// the CPU's hit point.
fn is_tie(bvh: &GpuBvh, gpu_triangles: &[[Vec3; 3]], ray: &TraceRay, gpu: u32) -> bool {
    let o = Vec3::from_slice(&ray.origin[..3]);
    let d = Vec3::from_slice(&ray.direction[..3]);
    let Some(tri) = gpu_triangles.get(gpu as usize) else {
        return false;
    };
    bvh.closest_hit(gpu_triangles, o, d, ray.direction[3])
        .is_some_and(|(_, t)| {
            let p = o + d * t;
            restir_bvh::touches(tri, p, 1e-5 * (1.0 + p.abs().max_element()))
        })
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn active(rays: &[TraceRay]) -> usize {
    rays.iter().filter(|r| r.is_some()).count()
}

/// The report as the command prints it.
pub fn table(r: &Report) -> String {
    let mut s = format!(
        "{} ({} triangles), {}\nrays per set: primary {}, shadow {}, incoherent {}\n\n",
        r.scene, r.triangles, r.adapter, r.rays_per_set[0], r.rays_per_set[1], r.rays_per_set[2]
    );
    s.push_str("| traversal | BVH | primary Mrays/s | shadow Mrays/s | incoherent Mrays/s | mismatches | build s |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for row in &r.rows {
        let mut mismatches = row.mismatches.map_or("-".to_string(), |m| m.to_string());
        if let Some(t) = row.ties.filter(|&t| t > 0) {
            mismatches.push_str(&format!(" ({t} ties)"));
        }
        s.push_str(&format!(
            "| {} | {} | {:.2} | {:.2} | {:.2} | {} | {:.3} |\n",
            row.traversal,
            row.layout,
            row.mrays_per_s[0],
            row.mrays_per_s[1],
            row.mrays_per_s[2],
            mismatches,
            row.build_seconds
        ));
    }
    for note in &r.notes {
        s.push_str(&format!("\n{note}\n"));
    }
    if !r.build_presets.is_empty() {
        s.push_str("\n| BVH | obvhs preset | build s | WGSL shadow Mrays/s |\n|---|---|---|---|\n");
        for (layout, preset, build, mrays) in &r.build_presets {
            s.push_str(&format!(
                "| {layout} | {preset} | {build:.3} | {mrays:.2} |\n"
            ));
        }
    }
    s
}

/// The `bench-rays` subcommand.
pub fn run(args: BenchRaysArgs) -> Result<()> {
    let report = measure(&args)?;
    print!("{}", table(&report));
    let mismatches: usize = report.rows.iter().filter_map(|r| r.mismatches).sum();
    if let Some(path) = &args.json {
        crate::output::write_json(path, &report)?;
    }
    if mismatches > 0 {
        bail!("{mismatches} GPU answers differ from obvhs' CPU traversal of the same tree");
    }
    Ok(())
}
