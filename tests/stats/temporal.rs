//! Reuse across frames (`RenderSettings::temporal`, shaders/passes/temporal_reuse.wgsl) on
//! lavapipe:
//! - back-projection: with a camera that moves and turns between two frames, the previous
//!   film position that each pixel's motion vector gives is where the previous camera saw the
//!   same world point (exact up to float error); a planted wrong matrix (this frame's camera
//!   in place of the previous one) fails;
//! - disocclusion: where the camera moves past an occluder, no pixel of the newly seen wall
//!   reuses the history of the occluder that hid it; a planted reuse without the depth and
//!   normal test does;
//! - unbiasedness per frame: the last frame of a camera move, averaged over 64 independent
//!   runs of the whole sequence, agrees with a high-spp nee render of that frame (mean within
//!   0.5%, >= 99% of the pixels within 3 SE, block by block), for the default restir and for
//!   the classic configuration with mis; the biased mode `none` fails the same check.

use crate::common;

use crate::common::estimate::{self, Estimate};
use glam::{Mat4, Quat, Vec2, Vec3};
use restir_gpu::{
    BiasMode, Method, PlantedBias, RenderOutput, RenderSettings, Renderer, RestirSettings,
};
use restir_scene::{lights::LightTable, Camera, PunctualKind, PunctualLight, Scene};

/// The ray through film position `film` (pixels of a `w` x `h` image) of `c`, as
/// shaders/lib/camera.wgsl's camera_ray.
fn film_ray(c: &Camera, film: Vec2, w: u32, h: u32) -> (Vec3, Vec3) {
    let tan_half = (0.5 * c.yfov).tan();
    let aspect = w as f32 / h as f32;
    let ndc = Vec2::new(
        (2.0 * film.x / w as f32 - 1.0) * aspect * tan_half,
        (1.0 - 2.0 * film.y / h as f32) * tan_half,
    );
    let d = (c.forward() + ndc.x * c.right() + ndc.y * c.up()).normalize();
    (c.position(), d)
}

/// The closest hit (distance, triangle) of a ray among `tris` (Moller-Trumbore).
fn closest(tris: &[[Vec3; 3]], o: Vec3, d: Vec3) -> Option<(f32, usize)> {
    let mut best: Option<(f32, usize)> = None;
    for (i, [a, b, c]) in tris.iter().enumerate() {
        let (e1, e2) = (*b - *a, *c - *a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            continue;
        }
        let s = o - *a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 1e-4 && best.is_none_or(|(bt, _)| t < bt) {
            best = Some((t, i));
        }
    }
    best
}

fn quad(center: Vec3, half: Vec2) -> [[Vec3; 3]; 2] {
    let (x, y) = (Vec3::X * half.x, Vec3::Y * half.y);
    let [a, b, c, d] = [
        center - x - y,
        center + x - y,
        center + x + y,
        center - x + y,
    ];
    [[a, b, c], [a, c, d]]
}

/// A wall at z = -6 facing the camera, an occluder square at z = -3 in front of it, and a
/// point light between them: the triangles 0-1 are the wall, 2-3 the occluder.
fn wall_and_occluder() -> (Vec<[Vec3; 3]>, Scene) {
    let mut tris = quad(Vec3::new(0.0, 0.0, -6.0), Vec2::splat(8.0)).to_vec();
    tris.extend(quad(Vec3::new(0.0, 0.0, -3.0), Vec2::splat(0.7)));
    let mut scene = common::scene_from_triangles(&tris);
    scene.punctual_lights.push(PunctualLight {
        kind: PunctualKind::Point,
        position: Vec3::new(1.0, 2.0, -1.0),
        direction: Vec3::NEG_Z,
        intensity: Vec3::splat(20.0),
    });
    (tris, scene)
}

fn camera(position: Vec3, yaw_degrees: f32) -> Camera {
    Camera {
        world_from_camera: Mat4::from_rotation_translation(
            Quat::from_rotation_y(yaw_degrees.to_radians()),
            position,
        ),
        yfov: 0.8,
    }
}

const SIZE: u32 = 64;

/// Two frames through the wall scene, the camera moved by `shift` along x and turned by
/// `yaw` degrees in between; returns the second frame (with its motion vectors).
fn two_frames(restir: RestirSettings, planted: PlantedBias, shift: f32, yaw: f32) -> RenderOutput {
    let (_, scene) = wall_and_occluder();
    let lights = LightTable::build(&scene);
    let mut renderer = Renderer::new(common::gpu(), &scene, &lights).unwrap();
    let mut s = RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: 1,
        pixel_centers: true,
        temporal: true,
        method: Method::Restir(RestirSettings { planted, ..restir }),
        ..Default::default()
    };
    renderer.set_camera(camera(Vec3::ZERO, 0.0));
    let first = renderer.render(&s, &mut |_| {}).unwrap();
    assert!(first.motion.iter().all(|m| *m == [0.0, 0.0]));
    assert!(
        first.history_inputs.iter().all(|&h| h == 0.0),
        "frame 0 has no history"
    );
    renderer.set_camera(camera(Vec3::new(shift, 0.0, 0.0), yaw));
    s.frame = 1;
    renderer.render(&s, &mut |_| {}).unwrap()
}

/// Per pixel of frame 1 that sees the scene: the world point it sees, and where the previous
/// camera's ray through the film position of its motion vector lands.
fn back_projected_points(out: &RenderOutput, shift: f32, yaw: f32) -> Vec<(Vec3, Vec3)> {
    let (tris, _) = wall_and_occluder();
    let (now, before) = (
        camera(Vec3::new(shift, 0.0, 0.0), yaw),
        camera(Vec3::ZERO, 0.0),
    );
    let mut points = Vec::new();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let film = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let (o, d) = film_ray(&now, film, SIZE, SIZE);
            let Some((t, _)) = closest(&tris, o, d) else {
                continue;
            };
            let point = o + t * d;
            let m = out.motion[(y * SIZE + x) as usize];
            let (o, d) = film_ray(&before, film + Vec2::from(m), SIZE, SIZE);
            // Seen by the previous camera where it is not hidden there (then the back-
            // projected ray stops at the occluder: a disocclusion, tested apart).
            if let Some((t, _)) = closest(&tris, o, d) {
                if (o + t * d - before.position()).length() + 1e-2
                    >= (point - before.position()).length()
                {
                    points.push((point, o + t * d));
                }
            }
        }
    }
    points
}

fn worst_relative_error(points: &[(Vec3, Vec3)], from: Vec3) -> f32 {
    points
        .iter()
        .map(|(p, q)| (*p - *q).length() / (*p - from).length())
        .fold(0.0, f32::max)
}

#[test]
fn the_motion_vectors_back_project_onto_the_same_world_point() {
    let (shift, yaw) = (0.5, 4.0);
    let restir = RestirSettings::default();
    let out = two_frames(restir, PlantedBias::default(), shift, yaw);
    let points = back_projected_points(&out, shift, yaw);
    assert!(
        points.len() > (SIZE * SIZE * 9 / 10) as usize,
        "{} pixels",
        points.len()
    );
    let from = Vec3::new(shift, 0.0, 0.0);
    let worst = worst_relative_error(&points, from);
    eprintln!("back-projection: worst error {worst:.2e} of the distance");
    assert!(
        worst < 1e-4,
        "back-projection misses by {worst:.2e} of the distance"
    );
    // Planted: this frame's camera as the previous one (the motion is then zero).
    let planted = PlantedBias {
        static_reprojection: true,
        ..Default::default()
    };
    let wrong = two_frames(restir, planted, shift, yaw);
    let worst = worst_relative_error(&back_projected_points(&wrong, shift, yaw), from);
    eprintln!("planted: worst error {worst:.2e}");
    assert!(
        worst > 1e-2,
        "the planted matrix went unnoticed ({worst:.2e})"
    );
}

/// (pixels of the wall that the previous frame's pixel saw as the occluder, and of those
/// how many admitted history; wall pixels seen in both frames, and how many admitted it).
fn disocclusion_counts(planted: PlantedBias) -> (usize, usize, usize, usize) {
    let (shift, yaw) = (0.6, 0.0);
    // Only the back-projected pixel's history (one neighbour), no spatial reuse: every
    // admitted history reservoir is the one of the pixel that saw this point before.
    let restir = RestirSettings {
        spatial_passes: 0,
        neighbors: 1,
        ..Default::default()
    };
    let out = two_frames(restir, planted, shift, yaw);
    let (tris, _) = wall_and_occluder();
    let (now, before) = (
        camera(Vec3::new(shift, 0.0, 0.0), yaw),
        camera(Vec3::ZERO, 0.0),
    );
    let (mut disoccluded, mut ghosts, mut kept, mut reused) = (0, 0, 0, 0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let i = (y * SIZE + x) as usize;
            let film = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let (o, d) = film_ray(&now, film, SIZE, SIZE);
            let Some((_, hit)) = closest(&tris, o, d) else {
                continue;
            };
            let previous = (film + Vec2::from(out.motion[i])).floor();
            if hit >= 2
                || previous.cmplt(Vec2::ZERO).any()
                || previous.cmpge(Vec2::splat(SIZE as f32)).any()
            {
                continue; // the occluder itself, or out of the previous image
            }
            // What the previous frame's pixel there saw (pixel centres).
            let (o, d) = film_ray(&before, previous + 0.5, SIZE, SIZE);
            let admitted = out.history_inputs[i] > 0.0;
            match closest(&tris, o, d) {
                Some((_, seen)) if seen >= 2 => {
                    disoccluded += 1;
                    ghosts += admitted as usize;
                }
                Some(_) => {
                    kept += 1;
                    reused += admitted as usize;
                }
                None => {}
            }
        }
    }
    (disoccluded, ghosts, kept, reused)
}

#[test]
fn a_disoccluded_pixel_reuses_no_history_of_the_surface_that_hid_it() {
    let (disoccluded, ghosts, kept, reused) = disocclusion_counts(PlantedBias::default());
    eprintln!(
        "disoccluded {disoccluded} pixels, {ghosts} reused history; {reused} of {kept} \
         pixels seen in both frames reused it"
    );
    assert!(
        disoccluded >= 30,
        "the move disoccludes only {disoccluded} pixels"
    );
    assert_eq!(
        ghosts, 0,
        "disoccluded pixels reused the occluder's history"
    );
    assert!(
        reused as f64 >= 0.99 * kept as f64,
        "only {reused} of {kept} reused history"
    );
    // Planted: no depth and normal test.
    let planted = PlantedBias {
        no_temporal_rejection: true,
        ..Default::default()
    };
    let (disoccluded, ghosts, _, _) = disocclusion_counts(planted);
    eprintln!("planted: {ghosts} of {disoccluded} disoccluded pixels reused history");
    assert!(
        ghosts as f64 > 0.9 * disoccluded as f64,
        "the planted reuse without rejection went unnoticed ({ghosts} of {disoccluded})"
    );
}

// Unbiasedness per frame, on the 4-light Cornell box.

const BOX_SIZE: u32 = 32;
const RUNS: u32 = 64;
/// Runs of the sequences that must FAIL the check (fewer runs weaken the check: a bias caught
/// with these is caught a fortiori with [`RUNS`]).
const PLANT_RUNS: u32 = 16;
const FRAMES: u32 = 4;
const SPP_PER_FRAME: u32 = 8;
const REFERENCE_SPP: u32 = 16384;

fn cornell_box() -> Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cornell-box-4.gltf");
    restir_scene::load_path(std::path::Path::new(path)).unwrap()
}

/// Frame `f` of the move: the box's camera, moved sideways by 1.5% of its distance to the
/// box's centre and turned by 1.5 degrees per frame.
fn box_camera(scene: &Scene, f: u32) -> Camera {
    let c = scene.camera;
    let (center, _) = scene.bounds().bounding_sphere();
    let step = 0.015 * (c.position() - center).length();
    let turn = Quat::from_rotation_y((1.5 * f as f32).to_radians());
    let (_, rotation, position) = c.world_from_camera.to_scale_rotation_translation();
    Camera {
        world_from_camera: Mat4::from_rotation_translation(
            turn * rotation,
            position + c.right() * step * f as f32,
        ),
        yfov: c.yfov,
    }
}

struct BoxTest {
    scene: Scene,
    renderer: Renderer,
    reference: Estimate,
}

fn box_test() -> &'static std::sync::Mutex<BoxTest> {
    static T: std::sync::OnceLock<std::sync::Mutex<BoxTest>> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let scene = cornell_box();
        let lights = LightTable::build(&scene);
        let mut renderer = Renderer::new(common::gpu(), &scene, &lights).unwrap();
        renderer.set_camera(box_camera(&scene, FRAMES - 1));
        let s = RenderSettings {
            width: BOX_SIZE,
            height: BOX_SIZE,
            spp: REFERENCE_SPP,
            seed: 1_000_003,
            method: Method::Nee,
            ..Default::default()
        };
        let reference = common::committed_estimate(
            "temporal/last-frame",
            "assets/cornell-box-4.gltf",
            &common::estimate_recipe(
                &s,
                &format!(
                    "box_camera(frame {}): the bundled camera moved 1.5% of its distance to the \
                     centre sideways and turned 1.5 degrees about y per frame",
                    FRAMES - 1
                ),
            ),
            || estimate::single(&mut renderer, &s),
        );
        std::sync::Mutex::new(BoxTest {
            scene,
            renderer,
            reference,
        })
    })
}

/// Whether the last frame of the move, rendered by `runs` independent runs of the sequence
/// with `restir` and reuse across frames, agrees with the reference.
fn last_frame_agrees(name: &str, restir: RestirSettings, runs: u32) -> bool {
    let mut t = box_test().lock().unwrap();
    let BoxTest {
        scene,
        renderer,
        reference,
    } = &mut *t;
    let test = estimate::runs_with(BOX_SIZE, BOX_SIZE, runs, |run| {
        let mut last = None;
        for f in 0..FRAMES {
            renderer.set_camera(box_camera(scene, f));
            let s = RenderSettings {
                width: BOX_SIZE,
                height: BOX_SIZE,
                spp: SPP_PER_FRAME,
                seed: 17 + run,
                frame: f,
                temporal: true,
                method: Method::Restir(restir),
                ..Default::default()
            };
            let out = renderer.render(&s, &mut |_| {}).unwrap();
            if f > 0 {
                let reused = out.history_inputs.iter().filter(|&&h| h > 0.0).count();
                assert!(
                    reused > out.history_inputs.len() / 2,
                    "frame {f}: {reused} pixels reused history"
                );
            }
            last = Some(out);
        }
        last.unwrap()
    });
    estimate::agrees(name, &test, reference)
}

#[test]
fn the_reference_is_sharp_enough() {
    let t = box_test().lock().unwrap();
    let r = &t.reference;
    let se: f64 = r.se.iter().map(|e| e[1]).sum();
    let mean: f64 = r.mean.iter().map(|m| m[1]).sum();
    assert!(
        se / mean < 0.05,
        "mean relative SE of the reference {}",
        se / mean
    );
}

#[test]
fn the_default_restir_with_reuse_across_frames_is_unbiased_per_frame() {
    assert!(last_frame_agrees(
        "restir (defaults) + frames",
        RestirSettings::default(),
        RUNS
    ));
}

#[test]
fn restir_mis_with_reuse_across_frames_and_iterations_is_unbiased_per_frame() {
    let classic = RestirSettings {
        radius: 8.0,
        ..common::classic_restir()
    };
    assert!(last_frame_agrees(
        "restir mis + iterations + frames",
        classic,
        RUNS
    ));
}

#[test]
fn the_biased_mode_fails_the_per_frame_test() {
    let biased = RestirSettings {
        bias: BiasMode::None,
        radius: 8.0,
        ..common::classic_restir()
    };
    assert!(!last_frame_agrees(
        "restir none + frames (biased)",
        biased,
        PLANT_RUNS
    ));
}

#[test]
fn history_weighed_on_this_frames_surfaces_fails_the_per_frame_test() {
    let planted = RestirSettings {
        radius: 8.0,
        planted: PlantedBias {
            temporal_current_surfaces: true,
            ..Default::default()
        },
        ..common::classic_restir()
    };
    assert!(!last_frame_agrees(
        "restir mis + frames, planted current surfaces",
        planted,
        PLANT_RUNS
    ));
}
