//! GPU milliseconds per pass per iteration for a few configurations, each rendered once to warm
//! the driver's shader cache and then measured: a quick look at where a frame's time goes.
//! `cargo run --release --example profile -- [SCENE] [WxH] [SPP] [bvh2|cwbvh|hw|both]`; with
//! `both`, every configuration is measured with each software layout (bvh2, cwbvh) in turn.

use std::{path::PathBuf, sync::Arc};

use restir_gpu::{
    constants::BvhLayout, BiasMode, GpuContext, Method, RenderSettings, Renderer, RestirSettings,
    Shading, Visibility,
};
use restir_scene::lights::LightTable;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_path = PathBuf::from(args.first().map_or("assets/many-lights.gltf", |s| s));
    let (width, height) = args
        .get(1)
        .and_then(|s| s.split_once('x'))
        .map_or((128, 128), |(w, h)| {
            (w.parse().unwrap(), h.parse().unwrap())
        });
    let spp: u32 = args.get(2).map_or(8, |s| s.parse().unwrap());
    let layouts: Vec<BvhLayout> = match args.get(3).map(String::as_str) {
        Some("both") => BvhLayout::SOFTWARE.to_vec(),
        Some(s) => vec![s.parse().unwrap()],
        None => vec![BvhLayout::default()],
    };
    let scene = restir_scene::load_path(&scene_path).expect("load the scene");
    let ctx = Arc::new(GpuContext::new().expect("a Vulkan adapter"));
    let lights = LightTable::build(&scene);
    let mut renderers: Vec<Renderer> = layouts
        .iter()
        .map(|&l| Renderer::with_bvh(ctx.clone(), &scene, &lights, l).expect("renderer"))
        .collect();
    // The defaults (pairwise, visibility only in the shading), and the visibility-in-reuse
    // configuration of the first sessions (MIS, 2 x 5 neighbours, reuse across iterations).
    let classic = Method::Restir(RestirSettings {
        bias: BiasMode::Mis,
        candidates: 32,
        spatial_passes: 2,
        neighbors: 5,
        visibility: Visibility::Reuse,
        shading: Shading::Inputs,
        reuse_iterations: true,
        light_tiles: false,
        ..Default::default()
    });
    let configs = [
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("restir", Method::restir()),
        ("restir mis 2x5", classic),
    ];
    for (name, method) in configs {
        for r in renderers.iter_mut() {
            let s = RenderSettings {
                width,
                height,
                spp,
                method,
                ..Default::default()
            };
            r.render(
                &RenderSettings {
                    spp: 2,
                    ..s.clone()
                },
                &mut |_| {},
            )
            .unwrap();
            let out = r.render(&s, &mut |_| {}).unwrap();
            let per_it = |ms: f64| ms / out.iterations as f64;
            let total: f64 = out.gpu_ms.values().sum();
            let passes: Vec<String> = out
                .gpu_ms
                .iter()
                .map(|(k, v)| format!("{k} {:.1}", per_it(*v)))
                .collect();
            println!(
                "{name:<16} {:<5} {:>8.1} ms/it GPU, {:>8.1} ms/it wall: {}",
                r.scene.bvh.layout,
                per_it(total),
                out.render_seconds * 1000.0 / out.iterations as f64,
                passes.join(", ")
            );
        }
    }
}
