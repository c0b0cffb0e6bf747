//! `restir render --frames`: the files an animation writes and their names, a frame of an
//! animated glTF camera equal bit for bit to a still of a file whose camera stands at that
//! frame's pose, orbits and camera paths through the CLI, and the arguments it refuses.

use std::path::{Path, PathBuf};

use crate::common::cli::{files_in, read_contents, read_json, restir, scratch};
use glam::{Mat4, Quat, Vec3};
use restir_scene::animation::Interpolation;
use restir_scene::gltf_writer::{AnimatedProperty, ChannelDesc, GltfBuilder, MaterialDesc};

/// A floor, a back wall and an emitter facing down, lit by the emitter alone (no default light, whose
/// direction would follow the camera).
fn room() -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let white = b.material(&MaterialDesc::diffuse("white", Vec3::splat(0.5)));
    let light = b.material(&MaterialDesc::emitter(
        "light",
        Vec3::splat(5.0),
        Vec3::ZERO,
    ));
    let quad = |b: &mut GltfBuilder, name, c: [[f32; 3]; 4], m| {
        b.quad(name, c.map(Vec3::from), m);
    };
    let floor = [
        [-2.0, 0.0, 2.0],
        [2.0, 0.0, 2.0],
        [2.0, 0.0, -1.0],
        [-2.0, 0.0, -1.0],
    ];
    quad(&mut b, "floor", floor, white);
    let wall = [
        [-2.0, 0.0, -1.0],
        [2.0, 0.0, -1.0],
        [2.0, 2.0, -1.0],
        [-2.0, 2.0, -1.0],
    ];
    quad(&mut b, "wall", wall, white);
    let lamp = [
        [-0.3, 1.5, -0.3],
        [0.3, 1.5, -0.3],
        [0.3, 1.5, 0.3],
        [-0.3, 1.5, 0.3],
    ];
    quad(&mut b, "light", lamp, light);
    b
}

const YFOV: f32 = 0.9;

/// [`room`] with a camera at `translation` (a TRS node), no animation.
fn still_file(dir: &Path, translation: Vec3) -> PathBuf {
    let mut b = room();
    let camera = b.camera(YFOV, Mat4::IDENTITY);
    b.set_trs(camera, translation, Quat::IDENTITY, Vec3::ONE);
    let path = dir.join("still.gltf");
    std::fs::write(&path, b.to_gltf_embedded()).unwrap();
    path
}

/// [`room`] with an animated camera: a rig node that STEPs from the origin to (0, 0, 1) at
/// 0.4 s, and under it the camera, whose translation goes LINEARly from (0, 0.5, 3) to
/// (1, 0.5, 3) over the first second. At 0.5 s (frame 2 at 4 fps) the camera is at
/// (0.5, 0.5, 4), exactly (every step is exact in binary).
fn animated_file(dir: &Path) -> PathBuf {
    let mut b = room();
    let rig = b.node(Some("rig"), None, Mat4::IDENTITY);
    b.set_trs(rig, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let camera = b.camera(YFOV, Mat4::IDENTITY);
    b.set_trs(camera, Vec3::new(0.0, 0.5, 3.0), Quat::IDENTITY, Vec3::ONE);
    b.add_child(rig, camera);
    let step = ChannelDesc {
        node: rig,
        property: AnimatedProperty::Translation,
        interpolation: Interpolation::Step,
        times: &[0.0, 0.4],
        values: &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    };
    let dolly = ChannelDesc {
        node: camera,
        property: AnimatedProperty::Translation,
        interpolation: Interpolation::Linear,
        times: &[0.0, 1.0],
        values: &[0.0, 0.5, 3.0, 1.0, 0.5, 3.0],
    };
    b.animation(Some("dolly"), &[step, dolly]);
    let path = dir.join("animated.gltf");
    std::fs::write(&path, b.to_gltf_embedded()).unwrap();
    path
}

/// A small restir render (restir is the default method).
const SMALL: [&str; 6] = ["--width", "16", "--height", "12", "--spp", "2"];

/// Runs `restir render scene` with [`SMALL`] and `args`.
fn run(scene: &Path, args: &[&str]) -> std::process::Output {
    let out = restir()
        .arg("render")
        .arg(scene)
        .args(SMALL)
        .args(args)
        .output();
    out.unwrap()
}

/// [`run`], which must succeed (else it panics with stderr).
fn render(scene: &Path, args: &[&str]) {
    let out = run(scene, args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?}: {stderr}");
}

/// [`run`], which must fail; returns stderr.
fn refused(scene: &Path, args: &[&str]) -> String {
    let out = run(scene, args);
    assert!(!out.status.success(), "{args:?} must fail");
    String::from_utf8(out.stderr).unwrap()
}

/// The pixels (every channel's bits) of an EXR.
fn pixels(path: &Path) -> Vec<(String, &'static str, Vec<u32>)> {
    read_contents(path).channels
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn frames_write_their_files_and_a_frame_is_the_still_of_its_pose() {
    let dir = scratch("frames");
    let animated = animated_file(&dir);
    let stats = dir.join("frames.json");
    let exr = dir.join("a.%03d.exr");
    let png = dir.join("a.%03d.png");
    render(
        &animated,
        &[
            "--frames",
            "1..3",
            "--fps",
            "4",
            "--no-temporal",
            "-o",
            s(&exr),
            "--png",
            s(&png),
            "--stats-json",
            s(&stats),
        ],
    );
    let mut expected = vec!["animated.gltf".to_string(), "frames.json".to_string()];
    for f in 1..=3 {
        expected.push(format!("a.{f:03}.exr"));
        expected.push(format!("a.{f:03}.png"));
    }
    expected.sort();
    assert_eq!(
        files_in(&dir),
        expected,
        "exactly the frames' files, no temporaries"
    );

    // The report: one entry per frame, its time, camera and settings.
    let report = read_json(&stats);
    assert_eq!(report["temporal"], false);
    let frames = report["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    for (entry, f) in frames.iter().zip(1..) {
        assert_eq!(entry["frame"], f);
        assert_eq!(entry["time"], f as f64 / 4.0);
        assert_eq!(entry["stats"]["settings"]["frame"], f);
        let output = entry["stats"]["output"].as_str().unwrap();
        assert!(output.ends_with(&format!("a.{f:03}.exr")), "{output}");
    }
    assert_eq!(
        frames[1]["camera"]["position"],
        serde_json::json!([0.5, 0.5, 4.0])
    );
    assert_eq!(
        frames[0]["camera"]["position"],
        serde_json::json!([0.25, 0.5, 3.0])
    );

    // Frame 2 is a still of a file whose camera stands at frame 2's pose, rendered as frame
    // 2 (the same random sequences): bit for bit.
    let still = still_file(&dir, Vec3::new(0.5, 0.5, 4.0));
    let one = dir.join("still-2.exr");
    render(
        &still,
        &[
            "--frames",
            "2",
            "--fps",
            "4",
            "--no-temporal",
            "-o",
            s(&one),
        ],
    );
    let frame2 = pixels(&dir.join("a.002.exr"));
    assert_eq!(pixels(&one), frame2, "frame 2 is the still of its pose");
    // The other frames see the room from elsewhere; the same pose as another frame number
    // draws other samples.
    assert_ne!(pixels(&dir.join("a.001.exr")), frame2);
    assert_ne!(pixels(&dir.join("a.003.exr")), frame2);
    let other = dir.join("still-3.exr");
    render(
        &still,
        &[
            "--frames",
            "3",
            "--fps",
            "4",
            "--no-temporal",
            "-o",
            s(&other),
        ],
    );
    assert_ne!(
        pixels(&other),
        frame2,
        "the frame number enters the samples"
    );

    // Frame 0 of a camera that never moves is the still render without --frames.
    let plain = dir.join("plain.exr");
    render(&still, &["-o", s(&plain)]);
    let zero = dir.join("zero.exr");
    render(
        &still,
        &["--frames", "0..0", "--no-temporal", "-o", s(&zero)],
    );
    assert_eq!(pixels(&plain), pixels(&zero), "frame 0 is the still");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn orbits_and_camera_paths_move_the_camera() {
    let dir = scratch("orbit");
    let still = still_file(&dir, Vec3::new(0.0, 0.5, 3.0));
    // A quarter turn per frame, level with the room's centre (0, 1, 0.5): frame 0 is where
    // the default camera stands (d from the centre on the +Z side), frame 1 on the +X side.
    let stats = dir.join("orbit.json");
    let exr = dir.join("o.%d.exr");
    render(
        &still,
        &[
            "--frames",
            "0..1",
            "--fps",
            "1",
            "--orbit",
            "4",
            "--orbit-elevation",
            "0",
            "-o",
            s(&exr),
            "--stats-json",
            s(&stats),
        ],
    );
    assert!(dir.join("o.0.exr").exists() && dir.join("o.1.exr").exists());
    let report = read_json(&stats);
    assert_eq!(
        report["temporal"], true,
        "on by default for restir with --frames"
    );
    let position = |entry: &serde_json::Value| -> Vec3 {
        let p: Vec<f32> = entry["camera"]["position"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        Vec3::from_slice(&p)
    };
    let bounds = restir_scene::Bounds {
        min: Vec3::new(-2.0, 0.0, -1.0),
        max: Vec3::new(2.0, 2.0, 2.0),
    };
    let center = bounds.center();
    let default = restir_scene::Camera::looking_at(bounds).position();
    let d = default.z - center.z;
    let frames = report["frames"].as_array().unwrap();
    let (p0, p1) = (position(&frames[0]), position(&frames[1]));
    assert!((p0 - default).abs().max_element() < 1e-5, "{p0}");
    assert!(
        (p1 - (center + d * Vec3::X)).abs().max_element() < 1e-5,
        "{p1}"
    );

    // A camera path: linear from (0, 0.5, 3) to (1, 0.5, 3) in one second, looking along -Z.
    let path = dir.join("path.json");
    std::fs::write(
        &path,
        r#"{"keyframes": [
            {"time": 0, "position": [0, 0.5, 3], "target": [0, 0.5, 0], "yfov_degrees": 50},
            {"time": 1, "position": [1, 0.5, 3], "target": [1, 0.5, 0], "yfov_degrees": 50}]}"#,
    )
    .unwrap();
    let stats = dir.join("path-stats.json");
    render(
        &still,
        &[
            "--frames",
            "2",
            "--fps",
            "4",
            "--camera-path",
            s(&path),
            "--method",
            "nee",
            "-o",
            s(&dir.join("p.exr")),
            "--stats-json",
            s(&stats),
        ],
    );
    let report = read_json(&stats);
    assert_eq!(report["temporal"], false, "off for nee");
    let entry = &report["frames"][0];
    assert_eq!(position(entry), Vec3::new(0.5, 0.5, 3.0));
    let fov = entry["camera"]["yfov_degrees"].as_f64().unwrap();
    assert!((fov - 50.0).abs() < 1e-4, "{fov}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frames_refuse_what_they_cannot_do_with_clear_errors() {
    let dir = scratch("frames-refused");
    let scene = still_file(&dir, Vec3::new(0.0, 0.5, 3.0));
    let out = dir.join("out.exr");
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            vec![
                "--frames".into(),
                "0..2".into(),
                "-o".into(),
                s(&out).into(),
            ],
            vec![
                "names one file, but --frames 0..2 renders 3 frames",
                "out.%04d.exr",
            ],
        ),
        (
            vec![
                "--frames".into(),
                "0..2".into(),
                "-o".into(),
                s(&dir.join("o.%04d.exr")).into(),
                "--png".into(),
                s(&dir.join("o.png")).into(),
            ],
            vec!["--png", "o.%04d.png"],
        ),
        (
            vec![
                "--frames".into(),
                "0".into(),
                "--method".into(),
                "nee".into(),
                "--temporal".into(),
            ],
            vec!["--temporal", "--method restir"],
        ),
        (
            vec!["--frames".into(), "5..2".into()],
            vec!["comes before the first"],
        ),
        (
            vec!["--frames".into(), "0".into(), "--fps".into(), "0".into()],
            vec!["--fps"],
        ),
        (
            vec!["--frames".into(), "0".into(), "--orbit".into(), "0".into()],
            vec!["positive number of seconds"],
        ),
        (
            vec![
                "--frames".into(),
                "0".into(),
                "--camera-path".into(),
                s(&dir.join("no.json")).into(),
            ],
            vec!["no.json", "does not exist"],
        ),
        (
            vec![
                "--frames".into(),
                "0".into(),
                "--region".into(),
                "0,0,8,8".into(),
                "--temporal".into(),
            ],
            vec!["--temporal", "--region"],
        ),
        (vec!["--orbit".into(), "4".into()], vec!["--frames"]),
        (vec!["--temporal".into()], vec!["--frames"]),
    ];
    for (args, expected) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let e = refused(&scene, &args);
        for part in expected {
            assert!(e.contains(part), "{args:?}: {e:?} lacks {part:?}");
        }
    }
    assert_eq!(files_in(&dir), ["still.gltf"], "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}
