//! Bitwise regression of the images: every method, bias mode, shading and switch on the
//! bundled scenes, rendered at a fixed seed and hashed (FNV-1a over the bits of every output
//! channel), against `tests/golden/checksums.txt`, recorded before a refactoring that must not
//! change a single bit. (Recorded before the frame-as-data refactoring; the nee rows were
//! recorded again when nee gained its BSDF sample, rows were added with new modes, and all were
//! recorded again when the G-buffer was packed: 16-bit octahedral normals and unorm albedo
//! moved every image's mean luminance by at most 3.5e-6 relative, median 1.3e-6; and again, on
//! Mesa 22.3.6 and Mesa 25.0.7, when shadow rays came to end at the light point moved off the
//! emitter, which changes the images wherever a ray used to self-occlude.)
//!
//! Floating point on another device (or another Mesa) gives other bits, so the checksums are
//! keyed by adapter: on the recorded one every checksum must match exactly; on another adapter
//! the recorded mean luminances must match within 10% (a coarse check; bitwise identity only
//! has a meaning on one device). `RESTIR_BLESS=1 cargo test --test stats golden::` rewrites the file
//! for the adapter at hand.

use crate::common;

use std::{collections::BTreeMap, fmt::Write as _, path::PathBuf};

use restir_gpu::{
    BiasMode, Method, PlantedBias, RenderOutput, RenderSettings, Renderer, RestirSettings, Shading,
    Visibility,
};
use restir_scene::lights::{luminance, LightTable};

const SCENES: &[&str] = &[
    "cornell-box",
    "cornell-box-4",
    "cornell-box-13",
    "many-lights",
];

fn checksum_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/checksums.txt")
}

/// FNV-1a, 64 bit: a hash whose value does not depend on the Rust version.
fn fnv1a(words: impl Iterator<Item = u32>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in words {
        for b in w.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn image_hash(o: &RenderOutput) -> u64 {
    let mean = o.mean.iter().flatten().map(|v| v.to_bits());
    let var = o.variance.iter().flatten().map(|v| v.to_bits());
    let albedo = o.albedo.iter().flatten().map(|v| v.to_bits());
    let normal = o.normal.iter().flatten().map(|v| v.to_bits());
    let depth = o.depth.iter().map(|v| v.to_bits());
    fnv1a(
        mean.chain(var)
            .chain(albedo)
            .chain(normal)
            .chain(depth)
            .chain([o.iterations]),
    )
}

fn mean_luminance(o: &RenderOutput) -> f64 {
    o.mean
        .iter()
        .map(|p| luminance(glam::Vec3::new(p[0], p[1], p[2])) as f64)
        .sum::<f64>()
        / o.mean.len() as f64
}

/// The configurations: (name, settings), every switch the renderer has.
fn configurations() -> Vec<(String, RenderSettings)> {
    let base = RenderSettings {
        width: 24,
        height: 20,
        spp: 3,
        seed: 7,
        ..Default::default()
    };
    let restir = RestirSettings {
        candidates: 8,
        spatial_passes: 2,
        neighbors: 4,
        radius: 6.0,
        ..common::classic_restir()
    };
    let with = |method| RenderSettings {
        method,
        ..base.clone()
    };
    let mut out = vec![
        ("nee".to_string(), with(Method::Nee)),
        ("ris".to_string(), with(Method::Ris { candidates: 8 })),
        (
            "nee-pixel-centers".to_string(),
            RenderSettings {
                pixel_centers: true,
                ..with(Method::Nee)
            },
        ),
    ];
    for bias in BiasMode::ALL {
        for reuse in [true, false] {
            for shading in [Shading::Inputs, Shading::Selected] {
                out.push((
                    format!(
                        "restir-{}-{}-{}",
                        bias.name(),
                        if reuse { "reuse" } else { "noreuse" },
                        shading.name()
                    ),
                    with(Method::Restir(RestirSettings {
                        bias,
                        reuse_iterations: reuse,
                        shading,
                        ..restir
                    })),
                ));
            }
        }
    }
    let planted = |uniform_weights, no_weight_visibility| PlantedBias {
        uniform_weights,
        no_weight_visibility,
        ..Default::default()
    };
    out.extend([
        (
            "restir-mis-0-passes".to_string(),
            with(Method::Restir(RestirSettings {
                spatial_passes: 0,
                ..restir
            })),
        ),
        (
            "restir-pairwise-3-passes-mcap".to_string(),
            with(Method::Restir(RestirSettings {
                bias: BiasMode::Pairwise,
                spatial_passes: 3,
                m_cap: 2.5,
                ..restir
            })),
        ),
        (
            "restir-pairwise-unshadowed".to_string(),
            with(Method::Restir(RestirSettings {
                bias: BiasMode::Pairwise,
                visibility: Visibility::Shade,
                shading: Shading::Selected,
                ..restir
            })),
        ),
        (
            "restir-post-mis-noreuse-unshadowed".to_string(),
            with(Method::Restir(RestirSettings {
                bias: BiasMode::PostMis,
                visibility: Visibility::Shade,
                reuse_iterations: false,
                ..restir
            })),
        ),
        (
            "restir-pairwise-bsdf-candidates".to_string(),
            with(Method::Restir(RestirSettings {
                bias: BiasMode::Pairwise,
                bsdf_candidates: 2,
                ..restir
            })),
        ),
        (
            "restir-pairwise-light-tiles".to_string(),
            with(Method::Restir(RestirSettings {
                bias: BiasMode::Pairwise,
                light_tiles: true,
                ..restir
            })),
        ),
        (
            "restir-mis-planted-uniform".to_string(),
            with(Method::Restir(RestirSettings {
                planted: planted(true, false),
                ..restir
            })),
        ),
        (
            "restir-mis-planted-no-visibility".to_string(),
            with(Method::Restir(RestirSettings {
                planted: planted(false, true),
                ..restir
            })),
        ),
    ]);
    out
}

/// "adapter\tscene\tconfiguration" -> (hash, mean luminance)
fn parse(text: &str) -> BTreeMap<String, (u64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 5, "malformed line in checksums.txt: {l}");
            (
                format!("{}\t{}\t{}", f[0], f[1], f[2]),
                (
                    u64::from_str_radix(f[3], 16).expect("hex hash"),
                    f[4].parse().expect("mean"),
                ),
            )
        })
        .collect()
}

#[test]
fn images_match_the_recorded_checksums() {
    let ctx = common::gpu();
    let info = &ctx.adapter_info;
    let adapter = format!("{} ({})", info.name, info.driver_info).replace('\t', " ");
    let mut rendered = BTreeMap::new();
    for scene_name in SCENES {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(format!("{scene_name}.gltf"));
        let scene = restir_scene::load_path(&path).expect("load a bundled scene");
        let mut r = Renderer::new(ctx.clone(), &scene, &LightTable::build(&scene)).unwrap();
        for (name, s) in configurations() {
            let o = r.render(&s, &mut |_| {}).expect("render");
            rendered.insert(
                format!("{adapter}\t{scene_name}\t{name}"),
                (image_hash(&o), mean_luminance(&o)),
            );
        }
    }

    let path = checksum_path();
    let recorded = parse(&std::fs::read_to_string(&path).unwrap_or_default());
    if std::env::var_os("RESTIR_BLESS").is_some() {
        let mut all = recorded.clone();
        all.retain(|k, _| !k.starts_with(&format!("{adapter}\t")));
        all.extend(rendered.clone());
        let mut text = String::from(
            "# adapter\tscene\tconfiguration\tFNV-1a of the output bits\tmean luminance\n",
        );
        for (k, (h, m)) in &all {
            writeln!(text, "{k}\t{h:016x}\t{m:.9e}").unwrap();
        }
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        eprintln!("recorded {} checksums for {adapter}", rendered.len());
        return;
    }

    let same_adapter = recorded
        .keys()
        .any(|k| k.starts_with(&format!("{adapter}\t")));
    let mut failures = Vec::new();
    for (key, (hash, mean)) in &rendered {
        let (_, rest) = key.split_once('\t').unwrap();
        if same_adapter {
            match recorded.get(key) {
                Some((h, _)) if h == hash => {}
                Some((h, m)) => failures.push(format!(
                    "{rest}: hash {hash:016x} (mean {mean:.6e}), recorded {h:016x} (mean {m:.6e})"
                )),
                None => failures.push(format!("{rest}: no recorded checksum")),
            }
        } else {
            // Another device: the mean luminance against any recorded adapter's.
            let other = recorded
                .iter()
                .find(|(k, _)| k.split_once('\t').map(|(_, r)| r) == Some(rest));
            match other {
                Some((_, (_, m))) if (mean - m).abs() <= 0.1 * m.abs() + 1e-6 => {}
                Some((_, (_, m))) => {
                    failures.push(format!("{rest}: mean {mean:.6e}, recorded {m:.6e}"))
                }
                None => failures.push(format!("{rest}: no recorded checksum")),
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} images differ from tests/golden/checksums.txt on {adapter} ({}):\n{}",
        failures.len(),
        rendered.len(),
        if same_adapter {
            "bitwise"
        } else {
            "mean within 10%: no checksums recorded for this adapter"
        },
        failures.join("\n")
    );
}
