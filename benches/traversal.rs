//! Ray throughput of every traversal on the same rays: the WGSL BVH2 and CWBVH traversals,
//! and obvhs' CPU traversal of the same two trees on all cores.
//!
//! Criterion groups `traversal/<scene>/<set>`, one function per traversal, with the throughput
//! in rays: criterion reports rays per second. Sets, one ray per pixel of a 256 x 256 image
//! (see `restir::bench_rays`): primary camera rays (closest hit), shadow rays from the primary
//! hits to lights drawn from the power pmf (occlusion), incoherent rays from the primary hits
//! in uniform hemisphere directions (closest hit). Scenes: the bundled many-light stage and the
//! generated stage with spheres of at least a million triangles. The BVH build time of each
//! layout is printed first. `restir bench-rays` prints the same measurements as one table;
//! `RESTIR_BENCH_SIZE=WxH` sets the image size.
//!
//! No Vulkan adapter is a loud failure, never a skip.

mod common;

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, SamplingMode, Throughput};
use restir::bench_rays::{cpu_trace, generate_rays};
use restir_bvh::BvhLayout;
use restir_gpu::raytrace::RayTracer;
use restir_scene::{lights::LightTable, Scene};

fn main() {
    let mut criterion = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .configure_from_args();
    let (width, height) = common::bench_size((256, 256));
    let ctx = common::gpu();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    eprintln!(
        "adapter: {}, CPU threads: {threads}",
        ctx.adapter_description()
    );
    let stage = restir::cli::load_scene(Some(&common::asset("assets/many-lights.gltf")))
        .expect("the bundled stage");
    let dense = restir_scene::generate::dense_stage(1_000_000).expect("the generated scene");
    let scenes: [(&str, Scene); 2] = [("stage", stage), ("1m-triangles", dense)];

    for (name, scene) in &scenes {
        let lights = LightTable::build(scene);
        // hw where the device has ray queries.
        let mut tracers: Vec<RayTracer> = BvhLayout::ALL
            .iter()
            .filter(|l| !l.is_hardware() || ctx.ray_queries)
            .map(|&layout| RayTracer::new(ctx.clone(), scene, &lights, layout).expect("upload"))
            .collect();
        for t in &tracers {
            eprintln!(
                "{name}: {} triangles, {} BVH built in {:.3} s, {} levels",
                scene.triangles.len(),
                t.scene().bvh.layout,
                t.scene().bvh.build_seconds,
                t.scene().bvh.max_depth
            );
        }
        let first = &tracers[0].scene();
        let sets = generate_rays(
            scene,
            &lights,
            &first.bvh,
            &first.gpu_triangles,
            width,
            height,
            1,
        );
        for (set, rays, query) in sets.sets() {
            let active = rays.iter().filter(|r| r.is_some()).count();
            let mut group = criterion.benchmark_group(format!("traversal/{name}/{set}"));
            group.sampling_mode(SamplingMode::Flat);
            group.throughput(Throughput::Elements(active as u64));
            for tracer in tracers.iter_mut() {
                let layout = tracer.scene().bvh.layout;
                let list = tracer.upload(rays, sets.width).expect("upload the rays");
                group.bench_function(BenchmarkId::new("wgsl", layout), |b| {
                    b.iter_custom(|n| {
                        let (_, s) = tracer
                            .trace(&list, query, [8, 8], n as u32)
                            .expect("trace the rays");
                        Duration::from_secs_f64(s * n as f64)
                    })
                });
                if layout.is_hardware() {
                    // Its CPU twin is the BVH2's, benchmarked already.
                    continue;
                }
                let (bvh, tris) = (&tracer.scene().bvh, &tracer.scene().gpu_triangles);
                group.bench_function(
                    BenchmarkId::new(format!("obvhs-cpu-{threads}-threads"), layout),
                    |b| {
                        b.iter_custom(|n| {
                            (0..n)
                                .map(|_| {
                                    Duration::from_secs_f64(
                                        cpu_trace(bvh, tris, rays, query, threads).1,
                                    )
                                })
                                .sum()
                        })
                    },
                );
            }
            group.finish();
        }
    }
}
