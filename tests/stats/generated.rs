//! Every estimator against an independent renderer, block by block, on randomized scenes of
//! the generator (`restir_lab::scenes::test_scene`: cities of varied density, emitters
//! down to 1% of their size from receivers and touching floors, thin emissive boxes under
//! ceilings and against walls, mirrored and non-uniformly scaled nodes, shared meshes,
//! emitters without NORMAL, emissive textures, whole scenes far from the origin).
//!
//! Each scene is written to glTF, rendered by Mitsuba 3 through `scripts/mitsuba_reference.py`
//! (its own glTF reader: no code shared with restir's loader) with `direct` at max depth 1
//! and `path` at max depth 3, and by restir: nee, nee's BSDF sample alone (where the scene
//! has no punctual or directional light, which no BSDF ray finds), ris and the default
//! restir at depth 1; nee and restir at depth 3. Every 16 x 16 block must lie within z SE + 2%
//! of Mitsuba's (z Bonferroni over every block compared, at 1%), the image means within
//! z SE + 2%; and nee's BSDF half must agree with nee (both halves by MIS) block by block, a check
//! that needs no other renderer. A missing Mitsuba is a failure (`scripts/ensure-mitsuba.sh`
//! installs it), never a skip.
//!
//! nee's light sample alone is not compared here: beside an emitter 1% of its size from a
//! wall, G = cos cos / d^2 makes its variance all but infinite, so that at any affordable spp
//! its blocks' means and errors are both underestimated (a block 24% low at 2048 spp where
//! nee with MIS is right). It is compared on the thin-light room in tests/stats/blockwise.rs.
//!
//! CI renders a fixed handful of seeds; `cargo test --release --test stats generated:: -- --ignored`
//! runs many more. The old shadow ray (planted back) must fail on the fixed handful.

use crate::common;

use std::{
    collections::HashMap,
    path::{Path, PathBuf},
    sync::{Mutex, OnceLock},
};

use crate::common::estimate::{blocks_agree, blocks_of};
use restir_gpu::{LightSampler, Method, NeeStrategy, RenderSettings, Renderer};
use restir_lab::compare::{blocks::bonferroni_z, BlockImage};
use restir_lab::mitsuba::{Integrator, MitsubaSettings};
use restir_lab::references::{Committed, Manifest, REGENERATE_COMMAND};
use restir_lab::scenes::{test_scene, TestSceneKind};
use restir_scene::lights::LightTable;

const SIZE: u32 = 64;
const BLOCK: u32 = 16;
const SPP: u32 = 256;
const RESTIR_RUNS: u32 = 16;
/// Mitsuba's samples per pixel and independent passes (for its standard errors).
const MITSUBA_SPP: u32 = 512;
const MITSUBA_PASSES: u32 = 8;
const RELATIVE: f64 = 0.02;
const MEAN_TOLERANCE: f64 = 0.02;
const FAMILY_ALPHA: f64 = 0.01;

/// The scenes CI renders: a small city at a tenth of its size near the origin, a room
/// 3-10x its size hundreds of units from the origin, and alcoves 30-100x their size hundreds
/// of units away, with punctual lights (placements by seed mod 4: the generator's docs).
const CI_SCENES: [(TestSceneKind, u64); 3] = [
    (TestSceneKind::City, 2),
    (TestSceneKind::Room, 1),
    (TestSceneKind::Mixed, 3),
];

/// A folder of its own under the target directory for the scene files and references.
fn work_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("generated")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes the scene of `kind` and `seed` to glTF (once per test binary); returns its path.
fn write_scene(kind: TestSceneKind, seed: u64) -> PathBuf {
    static WRITTEN: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    let path = work_dir(&format!("{kind}-{seed}")).join(format!("{kind}-{seed}.gltf"));
    let mut written = WRITTEN.lock().unwrap_or_else(|e| e.into_inner());
    if !written.contains(&path) {
        std::fs::write(&path, test_scene(kind, seed).to_gltf_embedded()).unwrap();
        written.push(path.clone());
    }
    path
}

/// Mitsuba's reference of `scene` at max depth `depth` (1: `direct`, else `path`), with its
/// standard errors, as blocks; rendered once per test binary (the tests share the scenes).
fn mitsuba(scene: &Path, depth: u32) -> BlockImage {
    static CACHE: OnceLock<Mutex<HashMap<(PathBuf, u32), BlockImage>>> = OnceLock::new();
    let mut cache = CACHE
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    cache
        .entry((scene.to_path_buf(), depth))
        .or_insert_with(|| render_mitsuba(scene, depth))
        .clone()
}

/// Mitsuba's reference through the lab's runner (`restir_lab::mitsuba`): for the CI's scenes
/// the one committed under `tests/data/references/` (a stale one is a failure naming
/// `scripts/regenerate-references.sh`), for other seeds the on-disk cache under the target
/// directory, rendered when the same scene bytes, script and settings were not rendered before.
fn render_mitsuba(scene: &Path, depth: u32) -> BlockImage {
    let settings = mitsuba_settings(depth);
    let ci = CI_SCENES
        .iter()
        .find(|&&(kind, seed)| write_scene(kind, seed) == scene);
    let image = match ci {
        Some(&(kind, seed)) => committed()
            .image(
                &reference_name(kind, seed, depth),
                &made_by(kind, seed),
                scene,
                settings,
            )
            .unwrap_or_else(|e| panic!("{e:#}")),
        None => {
            let cache = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mitsuba-cache");
            let (image, _, _) = committed()
                .mitsuba
                .cached(scene, settings, &cache)
                .unwrap_or_else(|e| {
                    panic!(
                        "the Mitsuba reference of {} failed: Mitsuba 3 and numpy must be \
                         installed (scripts/ensure-mitsuba.sh): {e:#}",
                        scene.display()
                    )
                });
            image
        }
    };
    image.blocks(BLOCK)
}

/// The committed references of the repository.
fn committed() -> Committed {
    Committed::in_repository(Path::new(env!("CARGO_MANIFEST_DIR")))
}

/// Mitsuba's settings at max depth `depth` (1: `direct`, else `path`).
fn mitsuba_settings(depth: u32) -> MitsubaSettings {
    MitsubaSettings {
        integrator: if depth == 1 {
            Integrator::Direct
        } else {
            Integrator::Path
        },
        max_depth: Some(depth),
        ..MitsubaSettings::direct(SIZE, SIZE, MITSUBA_SPP, MITSUBA_PASSES, 1)
    }
}

/// How a CI scene is made, as the manifest says.
fn made_by(kind: TestSceneKind, seed: u64) -> String {
    format!("restir_lab::scenes::test_scene(TestSceneKind::{kind:?}, {seed}).to_gltf_embedded()")
}

/// The manifest's name of a CI scene's reference.
fn reference_name(kind: TestSceneKind, seed: u64, depth: u32) -> String {
    format!("generated/{kind}-{seed}/depth{depth}")
}

/// Every committed reference is current: the scenes the generator makes now, the converter
/// and the settings are those the CI scenes' references were made from, and the scene files
/// of `tests/data/scenes/` are those their references were made from. Fails fast, before any
/// render, with the regeneration command. Under `RESTIR_REGENERATE_REFERENCES=1`
/// (`scripts/regenerate-references.sh`) it renders the CI scenes' missing references instead.
#[test]
fn the_committed_references_are_current() {
    let c = committed();
    let mut stale = Vec::new();
    for &(kind, seed) in &CI_SCENES {
        let scene = write_scene(kind, seed);
        for depth in [1, 3] {
            let name = reference_name(kind, seed, depth);
            // Under REGENERATE_VAR this renders what is missing; else it reads, or says why not.
            if let Err(e) = c.image(&name, &made_by(kind, seed), &scene, mitsuba_settings(depth)) {
                stale.push(format!("{e:#}"));
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    stale.extend(Manifest::read(&c.dir).unwrap().stale_scene_files(root));
    assert!(
        stale.is_empty(),
        "stale committed references (render them again with `{REGENERATE_COMMAND}`): {stale:#?}"
    );
}

fn settings(method: Method, nee_strategy: NeeStrategy, depth: u32) -> RenderSettings {
    RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: SPP,
        seed: 5,
        method,
        nee_strategy,
        max_depth: depth,
        ..Default::default()
    }
}

/// The blocks of `s` (restir's from independent runs).
fn render_blocks(renderer: &mut Renderer, s: &RenderSettings) -> BlockImage {
    blocks_of(renderer, s, RESTIR_RUNS, BLOCK)
}

/// The renderer of `scene`, and whether the scene has punctual or directional lights.
fn renderer(scene: &Path) -> (Renderer, bool) {
    let scene = restir_scene::load_path(scene).unwrap();
    let lights = LightTable::build(&scene);
    let punctual = !scene.punctual_lights.is_empty();
    (
        Renderer::new(common::gpu(), &scene, &lights).unwrap(),
        punctual,
    )
}

/// The estimators of a scene at depth 1 and 3 (nee's BSDF sample alone only without
/// punctual and directional lights).
fn estimators(punctual: bool) -> Vec<(&'static str, RenderSettings)> {
    let mut e = vec![
        ("nee", settings(Method::Nee, NeeStrategy::Mis, 1)),
        ("ris", settings(Method::ris(), NeeStrategy::Mis, 1)),
        ("restir", settings(Method::restir(), NeeStrategy::Mis, 1)),
        ("nee depth 3", settings(Method::Nee, NeeStrategy::Mis, 3)),
        (
            "restir depth 3",
            settings(Method::restir(), NeeStrategy::Mis, 3),
        ),
    ];
    if !punctual {
        e.insert(1, ("nee bsdf", settings(Method::Nee, NeeStrategy::Bsdf, 1)));
    }
    // The light BVH's pmf in nee's light sample and MIS weights, restir's candidates and the
    // path tracer's NEE.
    e.extend([
        ("nee bvh", bvh(settings(Method::Nee, NeeStrategy::Mis, 1))),
        (
            "restir bvh",
            bvh(settings(Method::restir(), NeeStrategy::Mis, 1)),
        ),
        (
            "nee bvh depth 3",
            bvh(settings(Method::Nee, NeeStrategy::Mis, 3)),
        ),
    ]);
    e
}

/// `s` with the light BVH's samples.
fn bvh(s: RenderSettings) -> RenderSettings {
    RenderSettings {
        light_sampler: LightSampler::Bvh,
        ..s
    }
}

/// Every estimator of [`estimators`] against Mitsuba on each scene, and nee's BSDF half
/// against nee. Returns the failures.
fn check(scenes: &[(TestSceneKind, u64)]) -> Vec<String> {
    let blocks_per_image = ((SIZE / BLOCK) * (SIZE / BLOCK)) as usize;
    // Every comparison of every scene: at most 9 estimators and nee's halves.
    let z = bonferroni_z(scenes.len() * 10 * blocks_per_image, FAMILY_ALPHA);
    let mut failures = Vec::new();
    for &(kind, seed) in scenes {
        let path = write_scene(kind, seed);
        let references = [mitsuba(&path, 1), mitsuba(&path, 3)];
        let (mut renderer, punctual) = renderer(&path);
        let mut nee = Vec::new();
        for (label, s) in &estimators(punctual) {
            let test = render_blocks(&mut renderer, s);
            let reference = &references[(s.max_depth != 1) as usize];
            let name = format!("{kind} {seed}, {label}");
            if !blocks_agree(&name, &test, reference, z, RELATIVE, MEAN_TOLERANCE) {
                failures.push(name);
            }
            if s.method == Method::Nee && s.max_depth == 1 && s.light_sampler == LightSampler::Power
            {
                nee.push(test);
            }
        }
        if let [mis, bsdf] = &nee[..] {
            let name = format!("{kind} {seed}, nee bsdf against nee");
            if !blocks_agree(&name, bsdf, mis, z, RELATIVE, MEAN_TOLERANCE) {
                failures.push(name);
            }
        }
    }
    failures
}

#[test]
fn generated_scenes_agree_with_mitsuba_block_by_block() {
    let failures = check(&CI_SCENES);
    assert!(failures.is_empty(), "disagreeing: {failures:?}");
}

#[test]
fn the_old_shadow_ray_fails_on_the_generated_scenes() {
    // ris with the planted shadow ray against Mitsuba, and nee with it against nee's BSDF
    // half (which traces no shadow ray): at least one of the CI's scenes must show each.
    let z = bonferroni_z(
        2 * CI_SCENES.len() * ((SIZE / BLOCK) * (SIZE / BLOCK)) as usize,
        FAMILY_ALPHA,
    );
    let (mut against_mitsuba, mut against_bsdf) = (false, false);
    for &(kind, seed) in &CI_SCENES {
        let path = write_scene(kind, seed);
        let reference = mitsuba(&path, 1);
        let (mut renderer, punctual) = renderer(&path);
        let planted = |s: RenderSettings| RenderSettings {
            planted_short_shadow_rays: true,
            ..s
        };
        let ris = render_blocks(
            &mut renderer,
            &planted(settings(Method::ris(), NeeStrategy::Mis, 1)),
        );
        let name = format!("{kind} {seed}, planted ris");
        against_mitsuba |= !blocks_agree(&name, &ris, &reference, z, RELATIVE, MEAN_TOLERANCE);
        if !punctual {
            let nee = render_blocks(
                &mut renderer,
                &planted(settings(Method::Nee, NeeStrategy::Mis, 1)),
            );
            let bsdf = render_blocks(&mut renderer, &settings(Method::Nee, NeeStrategy::Bsdf, 1));
            let name = format!("{kind} {seed}, planted nee against nee bsdf");
            against_bsdf |= !blocks_agree(&name, &nee, &bsdf, z, RELATIVE, MEAN_TOLERANCE);
        }
    }
    assert!(
        against_mitsuba,
        "no generated scene caught the planted shadow ray"
    );
    assert!(
        against_bsdf,
        "nee did not disagree with its BSDF half under the planted shadow ray"
    );
}

/// Many seeds of every kind: `cargo test --release --test stats generated:: -- --ignored`.
#[test]
#[ignore = "many seeds: minutes on lavapipe"]
fn many_generated_scenes_agree_with_mitsuba() {
    let scenes: Vec<(TestSceneKind, u64)> = TestSceneKind::ALL
        .iter()
        .flat_map(|&k| (10..16).map(move |s| (k, s)))
        .collect();
    let failures = check(&scenes);
    assert!(failures.is_empty(), "disagreeing: {failures:?}");
}
