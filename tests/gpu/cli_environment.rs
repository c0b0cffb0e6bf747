//! `restir render --env`, `--env-color`, `--env-scale` and `--env-rotation` end to end: a
//! constant map, written as a Radiance .hdr file or given as a colour, is what the sky pixels
//! of the sphere grid show (its top row: every camera ray there escapes), times the scale,
//! whatever the rotation; without an environment the sky is black.

use std::path::Path;

use crate::common::cli::{read_contents, restir, scratch};

/// The top row's RGB of an EXR `restir render` wrote.
fn top_row(path: &Path, width: usize) -> Vec<[f32; 3]> {
    let contents = read_contents(path);
    let channel = |name: &str| {
        contents
            .channels
            .iter()
            .find(|(n, _, _)| n == name)
            .unwrap_or_else(|| panic!("no channel {name}"))
            .2
            .clone()
    };
    let (r, g, b) = (channel("R"), channel("G"), channel("B"));
    (0..width)
        .map(|x| [r[x], g[x], b[x]].map(f32::from_bits))
        .collect()
}

fn render(dir: &Path, name: &str, args: &[&str]) -> Vec<[f32; 3]> {
    let out = dir.join(format!("{name}.exr"));
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sphere-grid.gltf");
    let status = restir()
        .args(["render", scene, "-o"])
        .arg(&out)
        .args([
            "--width", "32", "--height", "32", "--spp", "2", "--method", "nee",
        ])
        .args(args)
        .status()
        .unwrap();
    assert!(status.success(), "{name}: {args:?}");
    top_row(&out, 32)
}

#[test]
fn the_sky_shows_the_environment_times_its_scale() {
    let dir = scratch("environment");
    // Powers of two: exact in RGBE.
    let rgb = [0.5f32, 0.25, 1.0];
    let sky = dir.join("sky.hdr");
    let pixels: Vec<image::Rgb<f32>> = vec![image::Rgb(rgb); 8 * 4];
    let file = std::io::BufWriter::new(std::fs::File::create(&sky).unwrap());
    image::codecs::hdr::HdrEncoder::new(file)
        .encode(&pixels, 8, 4)
        .unwrap();

    let expected = rgb.map(|c| 2.0 * c);
    let file = render(
        &dir,
        "file",
        &[
            "--env",
            sky.to_str().unwrap(),
            "--env-scale",
            "2",
            "--env-rotation",
            "45",
        ],
    );
    let color = render(
        &dir,
        "color",
        &["--env-color", "0.5,0.25,1", "--env-scale", "2"],
    );
    let none = render(&dir, "none", &[]);
    for x in 0..32 {
        assert_eq!(file[x], expected, "--env: top-row pixel {x}");
        assert_eq!(color[x], expected, "--env-color: top-row pixel {x}");
        assert_eq!(none[x], [0.0; 3], "no environment: top-row pixel {x}");
    }
}
