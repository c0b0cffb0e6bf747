//! The light table: which sources are listed, their power formulas, the pmf.

use std::f64::consts::PI;

use glam::{Vec2, Vec3};
use restir_scene::lights::{
    brightest_luminance, luminance, mean_emission, LightSource, LightTable,
};
use restir_scene::{
    Bounds, Camera, Material, PunctualKind, PunctualLight, Scene, Texture, TextureRef, Triangle,
};

fn triangle(positions: [Vec3; 3], material: u32) -> Triangle {
    Triangle {
        positions,
        normals: [Vec3::Z; 3],
        uvs: [Vec2::ZERO, Vec2::X, Vec2::Y],
        material,
        ..Triangle::default()
    }
}

fn emissive(emission: Vec3, texture: Option<u32>) -> Material {
    Material {
        emission,
        emissive_texture: texture.map(TextureRef::new),
        ..Material::default()
    }
}

fn scene(triangles: Vec<Triangle>, materials: Vec<Material>) -> Scene {
    Scene {
        environment: None,
        triangles,
        materials,
        textures: vec![],
        punctual_lights: vec![],
        camera: Camera::looking_at(Bounds::EMPTY),
        camera_is_default: true,
        camera_animation: None,
        warnings: vec![],
    }
}

fn encode_srgb(linear: f32) -> u8 {
    let s = if linear <= 0.0031308 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round().clamp(0.0, 255.0) as u8
}

#[test]
fn luminance_uses_rec709_weights() {
    assert_eq!(luminance(Vec3::X), 0.2126);
    assert_eq!(luminance(Vec3::Y), 0.7152);
    assert_eq!(luminance(Vec3::Z), 0.0722);
    assert!((luminance(Vec3::ONE) - 1.0).abs() < 1e-6);
}

#[test]
fn sources_power_and_pmf_follow_the_formulas() {
    let unit = [Vec3::ZERO, Vec3::X, Vec3::Y]; // area 0.5
    let big = [Vec3::ZERO, Vec3::X * 4.0, Vec3::Y]; // area 2
    let mut s = scene(
        vec![
            triangle(unit, 0), // emits (1, 1, 1)
            triangle(unit, 2), // not emissive
            triangle(big, 1),  // emits (0, 2, 0)
            triangle(unit, 3), // zero emission: not a light
            triangle(big, 0),  // emits (1, 1, 1)
        ],
        vec![
            emissive(Vec3::ONE, None),
            emissive(Vec3::new(0.0, 2.0, 0.0), None),
            Material::default(),
            emissive(Vec3::ZERO, None),
        ],
    );
    let i = Vec3::new(2.0, 1.0, 0.5);
    s.punctual_lights = vec![
        PunctualLight {
            kind: PunctualKind::Point,
            position: Vec3::ZERO,
            direction: -Vec3::Z,
            intensity: i,
        },
        PunctualLight {
            kind: PunctualKind::Spot {
                cos_inner: 0.9,
                cos_outer: 0.7,
            },
            position: Vec3::ZERO,
            direction: -Vec3::Z,
            intensity: i,
        },
        PunctualLight {
            kind: PunctualKind::Directional,
            position: Vec3::ZERO,
            direction: -Vec3::Z,
            intensity: i,
        },
        PunctualLight {
            kind: PunctualKind::Point,
            position: Vec3::ZERO,
            direction: -Vec3::Z,
            intensity: Vec3::ZERO, // listed, never sampled
        },
    ];
    let table = LightTable::build(&s);
    assert_eq!(
        table.sources,
        vec![
            LightSource::Triangle { triangle: 0 },
            LightSource::Triangle { triangle: 2 },
            LightSource::Triangle { triangle: 4 },
            LightSource::Punctual { index: 0 },
            LightSource::Punctual { index: 1 },
            LightSource::Punctual { index: 2 },
            LightSource::Punctual { index: 3 },
        ]
    );
    let yi = luminance(i) as f64;
    // Bounds (0,0,0)-(4,1,0): bounding-sphere radius = half the diagonal.
    let r = 0.5 * 17f64.sqrt();
    let expected = [
        PI * 0.5 * 1.0,
        PI * 2.0 * 2.0 * 0.7152,
        PI * 2.0 * 1.0,
        4.0 * PI * yi,
        2.0 * PI * (1.0 - 0.8) * yi,
        PI * r * r * yi,
        0.0,
    ];
    let total: f64 = expected.iter().sum();
    let alias = table.alias.as_ref().expect("alias table");
    let implied = alias.implied_pmf();
    for (k, &e) in expected.iter().enumerate() {
        let rel = (table.power[k] - e).abs() / e.max(1e-12);
        assert!(
            rel < 1e-5 || (e == 0.0 && table.power[k] == 0.0),
            "power {k}: {} vs {e}",
            table.power[k]
        );
        let pmf = e / total;
        assert!((table.pmf(k) as f64 - pmf).abs() < 1e-6, "pmf {k}");
        assert!((implied[k] - pmf).abs() < 1e-6, "alias-implied pmf {k}");
    }
    assert_eq!(table.pmf(6), 0.0);
}

#[test]
fn no_lights_or_only_dark_ones_give_no_alias_table() {
    let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let dark = scene(vec![triangle(t, 0)], vec![Material::default()]);
    let table = LightTable::build(&dark);
    assert!(table.is_empty() && table.alias.is_none());

    let mut zero = dark.clone();
    zero.punctual_lights.push(PunctualLight {
        kind: PunctualKind::Point,
        position: Vec3::ZERO,
        direction: -Vec3::Z,
        intensity: Vec3::ZERO,
    });
    let table = LightTable::build(&zero);
    assert_eq!(table.len(), 1);
    assert!(table.alias.is_none());
    assert_eq!(table.pmf(0), 0.0);
}

/// A texture whose decoded value is linear in u (texel i holds (i + 0.5) / 256): its mean
/// over a triangle is its value at the centroid, which the 16 stratified points give exactly
/// (up to the 8-bit sRGB quantisation).
#[test]
fn textured_emitter_mean_matches_a_known_mean() {
    let ramp: Vec<[u8; 4]> = (0..256)
        .map(|i| {
            let v = encode_srgb((i as f32 + 0.5) / 256.0);
            [v, v, v, 255]
        })
        .collect();
    let constant = vec![[188u8, 188, 188, 255]; 4]; // sRGB 188 = linear 0.50289
    let t = [Vec3::ZERO, Vec3::X * 2.0, Vec3::Y]; // area 1
    let mut s = scene(
        vec![triangle(t, 0), triangle(t, 1), triangle(t, 2)],
        vec![
            emissive(Vec3::splat(3.0), Some(0)),
            emissive(Vec3::new(1.0, 2.0, 4.0), Some(1)),
            emissive(Vec3::splat(3.0), None),
        ],
    );
    s.textures = vec![
        Texture {
            width: 256,
            height: 1,
            texels: ramp,
        },
        Texture {
            width: 2,
            height: 2,
            texels: constant,
        },
    ];
    let table = LightTable::build(&s);
    // uvs (0,0), (1,0), (0,1): u at the centroid is 1/3.
    let ramp_expected = PI * 1.0 * 3.0 * (1.0 / 3.0);
    let rel = (table.power[0] - ramp_expected).abs() / ramp_expected;
    assert!(rel < 0.01, "ramp: {} vs {ramp_expected}", table.power[0]);
    let constant_expected = PI * 0.50289 * luminance(Vec3::new(1.0, 2.0, 4.0)) as f64;
    let rel = (table.power[1] - constant_expected).abs() / constant_expected;
    assert!(
        rel < 1e-3,
        "constant: {} vs {constant_expected}",
        table.power[1]
    );
    // The untextured one is the upper bound of the ramp (texture value 1): 3x the ramp.
    assert!((table.power[2] - PI * 3.0).abs() < 1e-5);
}

#[test]
fn textured_emitter_that_misses_its_bright_spot_keeps_a_positive_pmf() {
    let mut texels = vec![[0u8, 0, 0, 255]; 64 * 64];
    texels[0] = [255, 255, 255, 255]; // one bright texel in a corner the samples miss
    let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let mut s = scene(
        vec![triangle(t, 0), triangle(t, 1)],
        vec![emissive(Vec3::ONE, Some(0)), emissive(Vec3::ONE, Some(1))],
    );
    s.triangles[0].uvs = [
        Vec2::new(0.2, 0.2),
        Vec2::new(0.8, 0.2),
        Vec2::new(0.2, 0.8),
    ];
    s.triangles[1].uvs = s.triangles[0].uvs;
    s.textures = vec![
        Texture {
            width: 64,
            height: 64,
            texels,
        },
        Texture {
            width: 1,
            height: 1,
            texels: vec![[0, 0, 0, 255]], // truly black: emits nothing
        },
    ];
    let table = LightTable::build(&s);
    assert!(
        table.power[0] > 0.0,
        "a possibly-emitting triangle must stay sampleable"
    );
    assert!(table.power[0] < 0.01 * PI * 0.5);
    assert_eq!(table.power[1], 0.0);
}

/// 20 000 emissive triangles under one 4096 x 4096 emissive texture (and 100 under a small
/// one): the brightest-texel scan runs once per texture, not once per triangle (which made
/// such a model take 20 000 x 16.7 M texel visits), and the powers are exactly those of the
/// per-triangle formula.
#[test]
fn light_table_scans_each_emissive_texture_once() {
    const SIDE: u32 = 4096;
    let mut big = vec![[40u8, 30, 20, 255]; (SIDE * SIDE) as usize];
    big[(SIDE * SIDE / 2 + 7) as usize] = [255, 250, 240, 255];
    let textures = vec![
        Texture {
            width: SIDE,
            height: SIDE,
            texels: big,
        },
        Texture {
            width: 2,
            height: 1,
            texels: vec![[0, 0, 0, 255], [200, 100, 50, 255]],
        },
        // Used by no emissive material: never scanned.
        Texture {
            width: 1,
            height: 1,
            texels: vec![[255; 4]],
        },
    ];
    let mut triangles = Vec::new();
    for i in 0..20_100u32 {
        let x = (i % 200) as f32;
        let y = (i / 200) as f32;
        let mut t = triangle(
            [
                Vec3::new(x, y, 0.0),
                Vec3::new(x + 1.0, y, 0.0),
                Vec3::new(x, y + 1.0, 0.0),
            ],
            if i < 20_000 { 0 } else { 1 },
        );
        let uv = Vec2::new(x / 200.0, y / 101.0);
        t.uvs = [uv, uv + Vec2::new(0.005, 0.0), uv + Vec2::new(0.0, 0.01)];
        triangles.push(t);
    }
    let mut s = scene(
        triangles,
        vec![
            emissive(Vec3::splat(2.0), Some(0)),
            emissive(Vec3::new(1.0, 0.5, 0.25), Some(1)),
            Material {
                base_color_texture: Some(TextureRef::new(2)),
                ..Material::default()
            },
        ],
    );
    s.textures = textures;

    let start = std::time::Instant::now();
    let mut scanned = Vec::new();
    let table = LightTable::build_with(&s, |t| {
        scanned.push((t.width, t.height));
        brightest_luminance(t)
    });
    let seconds = start.elapsed().as_secs_f64();
    eprintln!("light table of {} emitters in {seconds:.2} s", table.len());
    assert_eq!(
        scanned,
        [(SIDE, SIDE), (2, 1)],
        "each emissive texture is scanned exactly once"
    );
    assert_eq!(table.len(), 20_100);
    assert_eq!(table, LightTable::build(&s), "build is build_with the scan");
    // Exactly the per-triangle formula (which scans the texture itself), bit for bit.
    for i in [0usize, 1, 4321, 19_999, 20_000, 20_099] {
        let t = &s.triangles[i];
        let m = &s.materials[t.material as usize];
        let texture = m.emissive_texture.map(|k| &s.textures[k.texture as usize]);
        let mean = mean_emission(t, m.emission, texture);
        let expected = PI * t.area() as f64 * luminance(mean) as f64;
        assert_eq!(table.power[i].to_bits(), expected.to_bits(), "triangle {i}");
    }
    // Once per texture is ~17 M texel visits: seconds even unoptimised, where once per
    // triangle was hours.
    assert!(seconds < 60.0, "{seconds} s");
}
