//! The shadow rays each mode traces, counted on the GPU (`RenderOutput::rays`), against what
//! `--bias` documents per pixel per reuse pass of K neighbours: post-mis at most K, pairwise
//! at most 2K, mis at most K(K+1), and with visibility only in the shading one ray in all.

use crate::common;

use restir_gpu::{
    BiasMode, Method, RayCounts, RenderSettings, Renderer, RestirSettings, Shading, Visibility,
};
use restir_scene::lights::LightTable;

const SIZE: u32 = 32;
const SPP: u32 = 3;
const K: u32 = 4;

fn render(r: &mut Renderer, method: Method) -> RayCounts {
    let s = RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: SPP,
        method,
        ..Default::default()
    };
    r.render(&s, &mut |_| {}).expect("render").rays
}

fn restir(bias: BiasMode, visibility: Visibility) -> Method {
    Method::Restir(RestirSettings {
        bias,
        visibility,
        spatial_passes: 1,
        neighbors: K,
        radius: 6.0,
        reuse_iterations: false,
        shading: Shading::Selected,
        ..Default::default()
    })
}

#[test]
fn each_mode_traces_the_rays_it_documents() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cornell-box-4.gltf");
    let scene = restir_scene::load_path(std::path::Path::new(path)).unwrap();
    let mut r = Renderer::new(common::gpu(), &scene, &LightTable::build(&scene)).unwrap();
    let pixel_iterations = (SIZE * SIZE * SPP) as f64;
    let per_pixel = |rays: RayCounts| rays.shadow as f64 / pixel_iterations;

    // nee: one camera ray, at most one shadow ray and one BSDF ray per pixel.
    let nee = render(&mut r, Method::Nee);
    let closest = nee.closest as f64 / pixel_iterations;
    assert!(
        closest > 1.3 && closest <= 2.0,
        "nee: {closest} closest rays per pixel"
    );
    assert!(
        per_pixel(nee) > 0.5 && per_pixel(nee) <= 1.0,
        "nee: {nee:?}"
    );

    let post = per_pixel(render(&mut r, restir(BiasMode::PostMis, Visibility::Reuse)));
    let pairwise = per_pixel(render(
        &mut r,
        restir(BiasMode::Pairwise, Visibility::Reuse),
    ));
    let mis = per_pixel(render(&mut r, restir(BiasMode::Mis, Visibility::Reuse)));
    let shade_only = per_pixel(render(
        &mut r,
        restir(BiasMode::Pairwise, Visibility::Shade),
    ));
    eprintln!(
        "shadow rays per pixel per iteration (1 pass x {K}): post-mis {post:.2}, pairwise \
         {pairwise:.2}, mis {mis:.2}, pairwise with visibility in the shading {shade_only:.2}"
    );
    // The visibility pass traces at most one; the reuse pass the mode's own.
    let k = K as f64;
    assert!(post > 1.0 && post <= 1.0 + k, "post-mis {post}");
    assert!(
        pairwise > post && pairwise <= 1.0 + 2.0 * k,
        "pairwise {pairwise}"
    );
    assert!(mis > pairwise && mis <= 1.0 + k * (k + 1.0), "mis {mis}");
    assert!(
        shade_only > 0.5 && shade_only <= 1.0,
        "shade only {shade_only}"
    );
}
