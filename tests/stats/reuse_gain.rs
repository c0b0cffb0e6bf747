//! Spatial reuse's variance reduction where light sampling is the only hard part: a
//! Lambertian plane under 100 small white emitters of varied power and nothing that casts a
//! shadow. There the figures hold with room to spare: at equal spp relMSE(ris) <=
//! relMSE(nee) / 3 and relMSE(restir: mis, 2 passes x 5 neighbours) <= relMSE(nee) / 10, and
//! each spatial pass lowers it further. (On the 400-light stage of coloured lights,
//! tests/stats/compare.rs, restir reaches 1/10 of nee only by shading the inputs.)
//! Images are point-sampled at the pixel centres so that only light transport is measured.

use crate::common;

use glam::Vec3;
use restir_gpu::{Method, RenderSettings, Renderer, RestirSettings};
use restir_lab::compare::rel_mse;
use restir_scene::{
    generate::{look_at, GltfBuilder, MaterialDesc},
    lights::LightTable,
};

fn scene() -> restir_scene::Scene {
    let mut b = GltfBuilder::new();
    let plane = b.material(&MaterialDesc::diffuse("plane", Vec3::splat(0.5)));
    let h = 10.0;
    b.quad(
        "plane",
        [
            Vec3::new(-h, 0.0, -h),
            Vec3::new(-h, 0.0, h),
            Vec3::new(h, 0.0, h),
            Vec3::new(h, 0.0, -h),
        ],
        plane,
    );
    b.camera(0.7, look_at(Vec3::new(0.0, 4.0, 4.0), Vec3::ZERO, Vec3::Y));
    let mut rng = restir_math::Pcg32::new(3);
    for k in 0..100 {
        let le = Vec3::splat(1.0 + 20.0 * rng.next_f32());
        let m = b.material(&MaterialDesc::emitter(
            &format!("light_{k}"),
            le,
            Vec3::ZERO,
        ));
        let (x, y, z) = (
            12.0 * rng.next_f32() - 6.0,
            6.0 + rng.next_f32(),
            12.0 * rng.next_f32() - 6.0,
        );
        let a = 0.15;
        // Counter-clockwise seen from below: facing the plane.
        let corners = [
            Vec3::new(x - a, y, z - a),
            Vec3::new(x + a, y, z - a),
            Vec3::new(x + a, y, z + a),
            Vec3::new(x - a, y, z + a),
        ];
        b.quad(&format!("light_{k}"), corners, m);
    }
    restir_scene::load_slice(b.to_gltf_embedded().as_bytes(), None).unwrap()
}

#[test]
fn spatial_reuse_divides_the_error_where_visibility_does_not_dominate() {
    let scene = scene();
    let mut r = Renderer::new(common::gpu(), &scene, &LightTable::build(&scene)).unwrap();
    let base = RenderSettings {
        width: 64,
        height: 64,
        spp: 8,
        seed: 5,
        method: Method::Restir(RestirSettings {
            radius: 10.0,
            reuse_iterations: false,
            ..common::classic_restir()
        }),
        pixel_centers: true,
        ..Default::default()
    };
    let reference = r
        .render(
            &RenderSettings {
                spp: 4096,
                seed: 999,
                method: Method::Nee,
                ..base.clone()
            },
            &mut |_| {},
        )
        .unwrap()
        .mean;
    let mut rel = |s: RenderSettings| rel_mse(&r.render(&s, &mut |_| {}).unwrap().mean, &reference);
    let nee = rel(RenderSettings {
        method: Method::Nee,
        ..base.clone()
    });
    let ris = rel(RenderSettings {
        method: Method::Ris { candidates: 32 },
        ..base.clone()
    });
    let mut one_pass = base.clone();
    one_pass.restir_mut().unwrap().spatial_passes = 1;
    let one_pass = rel(one_pass);
    let two_passes = rel(base.clone());
    eprintln!("relMSE: nee {nee:.3e}, ris {ris:.3e}, restir 1 pass {one_pass:.3e}, 2 passes {two_passes:.3e}");
    assert!(ris <= nee / 3.0, "ris {ris} vs nee {nee}");
    assert!(two_passes <= nee / 10.0, "restir {two_passes} vs nee {nee}");
    assert!(
        one_pass < ris / 2.0 && two_passes < one_pass,
        "each pass helps: {ris} {one_pass} {two_passes}"
    );
}
