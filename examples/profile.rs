//! GPU milliseconds per pass per iteration for a few configurations, each rendered once to warm
//! the driver's shader cache and then measured: a quick look at where a frame's time goes.
//! `cargo run --release --example profile -- [SCENE] [WxH] [SPP]`.

use std::{path::PathBuf, sync::Arc};

use restir_gpu::{
    BiasMode, GpuContext, Method, RenderSettings, Renderer, RestirSettings, Shading, Visibility,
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
    let scene = restir_scene::load_path(&scene_path).expect("load the scene");
    let ctx = Arc::new(GpuContext::new().expect("a Vulkan adapter"));
    let mut r = Renderer::new(ctx, &scene, &LightTable::build(&scene)).expect("renderer");
    let restir = |bias| {
        Method::Restir(RestirSettings {
            bias,
            ..Default::default()
        })
    };
    // The cheap end: 8 candidates, one pass of 4 neighbours, visibility only in the shading.
    let cheap = |bias| {
        Method::Restir(RestirSettings {
            bias,
            candidates: 8,
            spatial_passes: 1,
            neighbors: 4,
            visibility: Visibility::Shade,
            shading: Shading::Selected,
            reuse_iterations: false,
            ..Default::default()
        })
    };
    let configs = [
        ("nee", Method::Nee),
        ("ris", Method::ris()),
        ("ris 8", Method::Ris { candidates: 8 }),
        ("restir none", restir(BiasMode::None)),
        ("restir pairwise", restir(BiasMode::Pairwise)),
        ("restir mis", restir(BiasMode::Mis)),
        ("cheap pairwise", cheap(BiasMode::Pairwise)),
        ("cheap post-mis", cheap(BiasMode::PostMis)),
        ("cheap pairwise, light tiles", {
            let mut m = cheap(BiasMode::Pairwise);
            if let Method::Restir(r) = &mut m {
                r.light_tiles = true;
            }
            m
        }),
    ];
    for (name, method) in configs {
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
            "{name:<16} {:>8.1} ms/it GPU, {:>8.1} ms/it wall: {}",
            per_it(total),
            out.render_seconds * 1000.0 / out.iterations as f64,
            passes.join(", ")
        );
    }
}
