//! `--camera-path` files (interpolation against hand-computed values, the clamping outside the
//! keyframes, every error a malformed file gets) and `--orbit`.

use glam::Vec3;
use restir_scene::animation::{CameraPath, CameraTrack, Orbit, PathInterpolation};
use restir_scene::{Bounds, Camera};

fn path(text: &str) -> CameraPath {
    CameraPath::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"))
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn two_keyframes_interpolate_linearly_whatever_the_interpolation() {
    for interpolation in ["", "\"interpolation\": \"linear\","] {
        let p = path(&format!(
            r#"{{{interpolation} "keyframes": [
                {{"time": 1, "position": [0, 2, 8], "target": [0, 2, 0], "yfov_degrees": 40}},
                {{"time": 3, "position": [4, 2, 8], "target": [4, 2, 0], "yfov_degrees": 60}}]}}"#
        ));
        let c = p.camera_at(2.0);
        assert_eq!(c.position(), Vec3::new(2.0, 2.0, 8.0), "{interpolation}");
        assert!(close(c.forward(), Vec3::NEG_Z, 1e-6));
        assert!(close(c.up(), Vec3::Y, 1e-6));
        assert!((c.yfov - 50f32.to_radians()).abs() < 1e-6, "{}", c.yfov);
        // Outside the keyframes: the first and the last.
        assert_eq!(p.camera_at(0.0).position(), Vec3::new(0.0, 2.0, 8.0));
        assert_eq!(p.camera_at(9.0).position(), Vec3::new(4.0, 2.0, 8.0));
        assert!((p.camera_at(9.0).yfov - 60f32.to_radians()).abs() < 1e-6);
        assert_eq!(p.time_range(), Some((1.0, 3.0)));
    }
}

#[test]
fn catmull_rom_tangents_are_central_differences_over_the_times() {
    // x = 0, 1, 5 at times 0, 1, 3. Segment 0 at s = 1/2: tangents 1 (one-sided) and
    // (5 - 0) / (3 - 0) = 5/3 (central), times the interval 1:
    // 0.125 * 1 + 0.5 * 1 - 0.125 * 5/3 = 0.41666.. Linear gives 0.5.
    let keys = r#""keyframes": [
        {"time": 0, "position": [0, 0, 0], "target": [0, 0, -100]},
        {"time": 1, "position": [1, 0, 0], "target": [0, 0, -100]},
        {"time": 3, "position": [5, 0, 0], "target": [0, 0, -100]}]"#;
    let spline = path(&format!("{{{keys}}}"));
    assert_eq!(spline.interpolation, PathInterpolation::CatmullRom);
    let x = spline.camera_at(0.5).position().x;
    assert!((x - (0.625 - 0.125 * 5.0 / 3.0)).abs() < 1e-6, "{x}");
    // Segment 1 (interval 2) at s = 1/2: tangents 5/3 and (5 - 1) / 2 = 2 (one-sided):
    // 0.5 * 1 + 0.125 * 2 * 5/3 + 0.5 * 5 - 0.125 * 2 * 2 = 2.91666..
    let x = spline.camera_at(2.0).position().x;
    assert!((x - (3.0 + 0.25 * 5.0 / 3.0 - 0.5)).abs() < 1e-6, "{x}");
    // The spline passes through the keyframes; the default field of view is 45 degrees and
    // the camera looks at its target.
    assert_eq!(spline.camera_at(1.0).position(), Vec3::X);
    assert_eq!(spline.camera_at(1.0).yfov, Camera::DEFAULT_YFOV);
    let c = spline.camera_at(2.0);
    let to_target = (Vec3::new(0.0, 0.0, -100.0) - c.position()).normalize();
    assert!(close(c.forward(), to_target, 1e-6));
    let linear = path(&format!("{{\"interpolation\": \"linear\", {keys}}}"));
    assert_eq!(linear.camera_at(0.5).position().x, 0.5);
}

#[test]
fn up_is_honoured() {
    let p = path(
        r#"{"keyframes": [{"time": 0, "position": [0, 5, 0], "target": [0, 0, 0],
                           "up": [0, 0, -1]}]}"#,
    );
    let c = p.camera_at(0.0);
    assert!(close(c.forward(), Vec3::NEG_Y, 1e-6));
    assert!(close(c.up(), Vec3::NEG_Z, 1e-6));
    assert!(close(c.right(), Vec3::X, 1e-6), "{}", c.right());
}

#[test]
fn malformed_paths_say_what_is_wrong() {
    let key = r#"{"time": 0, "position": [0, 0, 5], "target": [0, 0, 0]}"#;
    let cases: Vec<(String, &str)> = vec![
        ("{\"keyframes\": [".into(), "not valid JSON"),
        ("[1, 2]".into(), "JSON object with a \"keyframes\" array"),
        ("{}".into(), "\"keyframes\" is missing"),
        ("{\"keyframes\": []}".into(), "is empty"),
        ("{\"keyframes\": 3}".into(), "must be an array"),
        (
            format!("{{\"keyframes\": [{key}], \"speed\": 2}}"),
            "unknown field \"speed\"",
        ),
        (
            format!("{{\"keyframes\": [{key}], \"interpolation\": \"cubic\"}}"),
            "\"catmull-rom\" (the default) or \"linear\"",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [0, 0, 5], "taget": [0, 0, 0]}]}"#.into(),
            "keyframe 0: unknown field \"taget\"",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [0, 0, 5]}]}"#.into(),
            "keyframe 0: \"target\" is missing",
        ),
        (
            r#"{"keyframes": [{"time": "0", "position": [0, 0, 5], "target": [0, 0, 0]}]}"#.into(),
            "\"time\" must be a finite number",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [0, 5], "target": [0, 0, 0]}]}"#.into(),
            "\"position\" must be an array of three finite numbers",
        ),
        (
            format!("{{\"keyframes\": [{key}, {key}]}}"),
            "keyframe 1 (time 0) is not after keyframe 0",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [1, 2, 3], "target": [1, 2, 3]}]}"#.into(),
            "the target is the position",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [0, 5, 0], "target": [0, 0, 0]}]}"#.into(),
            "parallel to the view direction",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [0, 0, 5], "target": [0, 0, 0],
                               "up": [0, 0, 0]}]}"#
                .into(),
            "\"up\" [0, 0, 0] is zero",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [0, 0, 5], "target": [0, 0, 0],
                               "yfov_degrees": 180}]}"#
                .into(),
            "between 0 and 180 degrees",
        ),
        (
            r#"{"keyframes": [{"time": 0, "position": [0, 0, 5], "target": [0, 0, 0],
                               "yfov_degrees": 0}]}"#
                .into(),
            "between 0 and 180 degrees",
        ),
    ];
    for (text, expected) in cases {
        match CameraPath::parse(&text) {
            Ok(_) => panic!("{text} parsed"),
            Err(e) => assert!(e.contains(expected), "{text}: {e:?} lacks {expected:?}"),
        }
    }
    // A file: its name, the reason and the format in the message.
    let dir = std::env::temp_dir().join(format!("restir-camera-path-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"keyframes\": []}").unwrap();
    let e = CameraPath::load(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.json") && e.contains("is empty"), "{e}");
    assert!(e.contains("\"position\": [x, y, z]"), "{e}");
    let e = CameraPath::load(&dir.join("missing.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.json: the file does not exist"), "{e}");
    let good = dir.join("good.json");
    std::fs::write(&good, format!("{{\"keyframes\": [{key}]}}")).unwrap();
    assert_eq!(
        CameraPath::load(&good).unwrap().camera_at(3.0).position(),
        Vec3::new(0.0, 0.0, 5.0)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_orbit_circles_the_centre_from_the_default_distance_looking_at_it() {
    // A box centred at (1, 0, 0); the default camera frames it from +Z at distance d.
    let bounds = Bounds {
        min: Vec3::new(-1.0, -1.0, -1.0),
        max: Vec3::new(3.0, 1.0, 1.0),
    };
    let center = Vec3::new(1.0, 0.0, 0.0);
    let still = Camera::looking_at(bounds);
    let d = still.position().z - center.z;
    assert!((d - 0.5 * 24f32.sqrt() / 22.5f32.to_radians().sin()).abs() < 1e-5);
    let flat = Orbit::new(bounds, 8.0, 0.0).unwrap();
    assert_eq!(flat.center, center);
    // Time 0: the default camera (up to rounding); whole turns: time 0 exactly.
    let c = flat.camera_at(0.0);
    assert!(
        close(c.position(), still.position(), 1e-5),
        "{}",
        c.position()
    );
    assert!(close(c.forward(), Vec3::NEG_Z, 1e-6));
    assert!(close(c.up(), Vec3::Y, 1e-6));
    assert_eq!(c.yfov, Camera::DEFAULT_YFOV);
    for t in [8.0, 16.0, -8.0] {
        assert_eq!(flat.camera_at(t), c, "t {t}");
    }
    // A quarter turn (2 s): on the +X side looking along -X; half a turn: the -Z side.
    let c = flat.camera_at(2.0);
    assert!(
        close(c.position(), center + d * Vec3::X, 1e-5),
        "{}",
        c.position()
    );
    assert!(close(c.forward(), Vec3::NEG_X, 1e-6));
    assert!(close(c.right(), Vec3::NEG_Z, 1e-6), "{}", c.right());
    assert!(close(
        flat.camera_at(4.0).position(),
        center - d * Vec3::Z,
        1e-5
    ));
    // 30 degrees up: at height d / 2 above the centre, d from it, looking at it, all round.
    let high = Orbit::new(bounds, 8.0, 30.0).unwrap();
    for t in [0.0, 1.0, 2.5, 5.0, 7.9] {
        let c = high.camera_at(t);
        let offset = c.position() - center;
        assert!((offset.length() - d).abs() < 1e-4, "t {t}: {offset}");
        assert!((offset.y - 0.5 * d).abs() < 1e-4, "t {t}: {offset}");
        assert!(close(c.forward(), -offset.normalize(), 1e-6), "t {t}");
        assert!(c.up().y > 0.0 && c.right().y.abs() < 1e-6);
    }
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let e = Orbit::new(bounds, bad, 0.0).unwrap_err();
        assert!(e.contains("positive number of seconds"), "{e}");
    }
    for bad in [90.0, -95.0, f32::NAN] {
        let e = Orbit::new(bounds, 1.0, bad).unwrap_err();
        assert!(e.contains("between -89 and 89 degrees"), "{e}");
    }
    // An empty scene: the origin, from the default camera's distance for a unit sphere.
    let empty = Orbit::new(Bounds::EMPTY, 1.0, 0.0).unwrap();
    assert_eq!(empty.center, Vec3::ZERO);
    assert!((empty.distance - 1.0 / 22.5f32.to_radians().sin()).abs() < 1e-5);
}
