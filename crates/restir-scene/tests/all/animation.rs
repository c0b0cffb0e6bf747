//! The glTF camera animation: the sampler against hand-computed keyframe values for each
//! interpolation (LINEAR translation, slerp rotation, STEP, CUBICSPLINE with its tangents),
//! an animated parent, times before and after the keyframes, the rest pose, and the errors
//! and warnings of malformed or partly unsupported animations.

use glam::{Quat, Vec3, Vec4};
use restir_scene::animation::{CameraAnimation, CameraTrack, Interpolation};
use restir_scene::gltf_writer::{AnimatedProperty, ChannelDesc, GltfBuilder, MaterialDesc};
use restir_scene::{load_slice, Scene};
use serde_json::{json, Value};

const REST: Vec3 = Vec3::new(0.0, 1.0, 5.0);

/// A floor, and a camera node (TRS, at [`REST`], looking along -Z) under an empty parent
/// node at the origin; `animate` adds animations, given (parent, camera).
fn file(animate: impl FnOnce(&mut GltfBuilder, u32, u32)) -> String {
    let mut b = GltfBuilder::new();
    let m = b.material(&MaterialDesc::diffuse("floor", Vec3::splat(0.5)));
    let s = 10.0;
    b.quad(
        "floor",
        [
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, s),
            Vec3::new(s, 0.0, -s),
            Vec3::new(-s, 0.0, -s),
        ],
        m,
    );
    let parent = b.node(Some("rig"), None, glam::Mat4::IDENTITY);
    b.set_trs(parent, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let camera = b.camera(0.8, glam::Mat4::IDENTITY);
    b.set_trs(camera, REST, Quat::IDENTITY, Vec3::ONE);
    b.add_child(parent, camera);
    animate(&mut b, parent, camera);
    b.to_gltf_embedded()
}

fn load(text: &str) -> Scene {
    load_slice(text.as_bytes(), None).unwrap_or_else(|e| panic!("does not load: {e}"))
}

fn animation(text: &str) -> CameraAnimation {
    load(text).camera_animation.expect("the camera is animated")
}

fn channel<'a>(
    node: u32,
    property: AnimatedProperty,
    interpolation: Interpolation,
    times: &'a [f32],
    values: &'a [f32],
) -> ChannelDesc<'a> {
    ChannelDesc {
        node,
        property,
        interpolation,
        times,
        values,
    }
}

/// The animation of [`file`] with one channel on the camera.
fn on_camera(
    property: AnimatedProperty,
    interpolation: Interpolation,
    times: &[f32],
    values: &[f32],
) -> CameraAnimation {
    animation(&file(|b, _, cam| {
        let ch = channel(cam, property, interpolation, times, values);
        b.animation(Some("dolly"), &[ch]);
    }))
}

fn position(a: &CameraAnimation, t: f32) -> Vec3 {
    a.camera_at(t).position()
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn linear_translation_at_hand_computed_times_clamped_outside() {
    let a = on_camera(
        AnimatedProperty::Translation,
        Interpolation::Linear,
        &[1.0, 3.0],
        &[0.0, 1.0, 5.0, 4.0, 1.0, 1.0],
    );
    assert_eq!((a.start, a.end), (1.0, 3.0));
    assert_eq!(a.name.as_deref(), Some("dolly"));
    // Halfway, a quarter of the way; before and after the keyframes: the end values.
    assert_eq!(position(&a, 2.0), Vec3::new(2.0, 1.0, 3.0));
    assert_eq!(position(&a, 1.5), Vec3::new(1.0, 1.0, 4.0));
    assert_eq!(position(&a, 0.0), Vec3::new(0.0, 1.0, 5.0));
    assert_eq!(position(&a, -7.0), Vec3::new(0.0, 1.0, 5.0));
    assert_eq!(position(&a, 3.0), Vec3::new(4.0, 1.0, 1.0));
    assert_eq!(position(&a, 99.0), Vec3::new(4.0, 1.0, 1.0));
    // The orientation is the rest one (only the translation moves); the field of view the
    // camera's.
    let c = a.camera_at(2.0);
    assert_eq!(c.forward(), Vec3::NEG_Z);
    assert_eq!(c.yfov, 0.8);
}

#[test]
fn step_holds_each_keyframe_until_the_next() {
    let a = on_camera(
        AnimatedProperty::Translation,
        Interpolation::Step,
        &[0.0, 1.0, 2.0],
        &[0.0, 1.0, 5.0, 1.0, 1.0, 5.0, 5.0, 1.0, 5.0],
    );
    let x = |t: f32| position(&a, t).x;
    assert_eq!(
        [
            x(-1.0),
            x(0.0),
            x(0.5),
            x(0.999),
            x(1.0),
            x(1.999),
            x(2.0),
            x(3.0)
        ],
        [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 5.0, 5.0]
    );
}

#[test]
fn cubic_spline_uses_out_tangent_then_in_tangent_scaled_by_the_interval() {
    // Keyframes at 0 and 2: (in, value, out) = (-, 0, 1) and (3, 4, -): p(s) with p0 = 0,
    // m0 = 2 * 1, p1 = 4, m1 = 2 * 3 (the spec's Hermite form). At s = 1/2:
    // 0.125 * 2 + 0.5 * 4 - 0.125 * 6 = 1.5; at s = 1/4: 0.140625 * 2 + 0.15625 * 4
    // - 0.046875 * 6 = 0.625. The first in-tangent and the last out-tangent (77, 99) are
    // never used; outside the range the values are 0 and 4.
    #[rustfmt::skip]
    let values = [
        77.0, 1.0, 5.0,  0.0, 1.0, 5.0,  1.0, 0.0, 0.0,
        3.0, 0.0, 0.0,   4.0, 1.0, 5.0,  99.0, 0.0, 0.0,
    ];
    let a = on_camera(
        AnimatedProperty::Translation,
        Interpolation::CubicSpline,
        &[0.0, 2.0],
        &values,
    );
    let p = |t: f32| position(&a, t);
    assert_eq!(p(1.0), Vec3::new(1.5, 1.0, 5.0));
    assert_eq!(p(0.5), Vec3::new(0.625, 1.0, 5.0));
    assert_eq!(p(-1.0), Vec3::new(0.0, 1.0, 5.0));
    assert_eq!(p(2.0), Vec3::new(4.0, 1.0, 5.0));
    assert_eq!(p(5.0), Vec3::new(4.0, 1.0, 5.0));
}

/// The camera's forward direction after turning by `degrees` about +Y from -Z.
fn turned(degrees: f32) -> Vec3 {
    let r = degrees.to_radians();
    Vec3::new(-r.sin(), 0.0, -r.cos())
}

#[test]
fn linear_rotation_is_slerp_the_short_way_round() {
    let q90 = Quat::from_rotation_y(90f32.to_radians()).to_array();
    // The second keyframe also as -q (the same rotation): slerp must still turn 90 degrees,
    // not 270.
    let minus = q90.map(|c| -c);
    for end in [q90, minus] {
        let values: Vec<f32> = [0.0, 0.0, 0.0, 1.0].into_iter().chain(end).collect();
        let a = on_camera(
            AnimatedProperty::Rotation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &values,
        );
        for (t, degrees) in [
            (0.25, 22.5),
            (0.5, 45.0),
            (0.75, 67.5),
            (1.0, 90.0),
            (4.0, 90.0),
        ] {
            let f = a.camera_at(t).forward();
            assert!(
                close(f, turned(degrees), 2e-6),
                "t {t}: {f} != {}",
                turned(degrees)
            );
            // Rotating in place: the camera's position stays.
            assert!(close(a.camera_at(t).position(), REST, 1e-6));
        }
        // Slerp keeps the speed constant: an nlerp would give 22.5 + 1.9 degrees at t = 1/4.
        let track = a.chain[1].rotation_track.as_ref().expect("rotation track");
        let q = Quat::from_vec4(track.sample(0.25));
        let angle = 2.0 * q.w.abs().acos().to_degrees();
        assert!((angle - 22.5).abs() < 1e-3, "angle at t = 1/4: {angle}");
    }
}

#[test]
fn cubic_spline_rotation_is_normalised() {
    // Zero tangents: halfway, the spline is the mean of the two keyframes, which is not unit
    // length; normalised, it is the 45 degree rotation.
    let q90 = Quat::from_rotation_y(90f32.to_radians()).to_array();
    let zero = [0.0f32; 4];
    let values: Vec<f32> = [zero, [0.0, 0.0, 0.0, 1.0], zero, zero, q90, zero].concat();
    let a = on_camera(
        AnimatedProperty::Rotation,
        Interpolation::CubicSpline,
        &[0.0, 2.0],
        &values,
    );
    let track = a.chain[1].rotation_track.as_ref().expect("rotation track");
    let q = track.sample(1.0);
    assert!((q.length() - 1.0).abs() < 1e-6, "|q| = {}", q.length());
    let expected = Vec4::from(Quat::from_rotation_y(45f32.to_radians()).to_array());
    assert!(
        (q - expected).abs().max_element() < 1e-6,
        "{q} != {expected}"
    );
    assert!(close(a.camera_at(1.0).forward(), turned(45.0), 2e-6));
}

#[test]
fn an_animated_parent_carries_the_camera() {
    // The parent slides along +X from 0 to 10 and the camera (at REST under it) turns 90
    // degrees: halfway the camera is at (5, 1, 5) looking 45 degrees round.
    let q90 = Quat::from_rotation_y(90f32.to_radians()).to_array();
    let rotation: Vec<f32> = [0.0, 0.0, 0.0, 1.0].into_iter().chain(q90).collect();
    let text = file(|b, parent, cam| {
        let slide = channel(
            parent,
            AnimatedProperty::Translation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &[0.0, 0.0, 0.0, 10.0, 0.0, 0.0],
        );
        let turn = channel(
            cam,
            AnimatedProperty::Rotation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &rotation,
        );
        b.animation(None, &[slide, turn]);
    });
    let a = animation(&text);
    assert_eq!(a.chain.len(), 2);
    assert!(a.chain.iter().all(|n| n.is_animated()));
    assert_eq!(position(&a, 0.5), Vec3::new(5.0, 1.0, 5.0));
    assert!(close(a.camera_at(0.5).forward(), turned(45.0), 2e-6));
    assert_eq!(position(&a, 2.0), Vec3::new(10.0, 1.0, 5.0));

    // A parent's rotation turns the child's offset: the rig turned 90 degrees about +Y puts
    // the camera's (0, 1, 5) at (5, 1, 0), looking along -X.
    let text = file(|b, parent, _| {
        let turn = channel(
            parent,
            AnimatedProperty::Rotation,
            Interpolation::Step,
            &[0.0],
            &q90,
        );
        b.animation(None, &[turn]);
    });
    let c = animation(&text).camera_at(0.0);
    assert!(
        close(c.position(), Vec3::new(5.0, 1.0, 0.0), 1e-5),
        "{}",
        c.position()
    );
    assert!(close(c.forward(), Vec3::NEG_X, 1e-6), "{}", c.forward());

    // A parent's scale moves the child but the camera stays rigid (scale removed).
    let text = file(|b, parent, _| {
        let grow = channel(
            parent,
            AnimatedProperty::Scale,
            Interpolation::Linear,
            &[0.0, 1.0],
            &[1.0, 1.0, 1.0, 3.0, 3.0, 3.0],
        );
        b.animation(None, &[grow]);
    });
    let c = animation(&text).camera_at(1.0);
    assert_eq!(c.position(), 3.0 * REST);
    assert_eq!(c.world_from_camera.x_axis.length(), 1.0);
}

#[test]
fn the_rest_pose_is_the_still_camera() {
    // The keyframes start at the rest pose: at time 0 the animation gives exactly the
    // camera the loader made of the file.
    let q = Quat::from_rotation_y(0.3).to_array();
    let rotation: Vec<f32> = q.into_iter().chain([0.0, 0.0, 0.0, 1.0]).collect();
    let text = file(|b, _, cam| {
        b.set_trs(cam, REST, Quat::from_array(q), Vec3::ONE);
        let ch = channel(
            cam,
            AnimatedProperty::Rotation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &rotation,
        );
        b.animation(None, &[ch]);
    });
    let scene = load(&text);
    let a = scene.camera_animation.as_ref().expect("animated");
    assert_eq!(a.camera_at(0.0), scene.camera);
    assert_eq!(a.camera_at(-1.0), scene.camera);
    assert_ne!(a.camera_at(0.5), scene.camera);
    // No animation: none, and the still camera.
    let still = load(&file(|_, _, _| {}));
    assert!(still.camera_animation.is_none());
    assert_eq!(still.camera.position(), REST);
}

#[test]
fn what_is_not_the_camera_stays_still_with_a_warning() {
    // Animation 0 moves a mesh only: no camera animation, no warning about the camera.
    // Animation 1 moves the camera and the floor; animation 2 the camera again.
    let text = file(|b, _, cam| {
        let floor = 0;
        let slide = |node| {
            channel(
                node,
                AnimatedProperty::Translation,
                Interpolation::Linear,
                &[0.0, 1.0],
                &[0.0, 1.0, 5.0, 0.0, 2.0, 5.0],
            )
        };
        b.animation(Some("floor only"), &[slide(floor)]);
        b.animation(Some("both"), &[slide(floor), slide(cam)]);
        b.animation(Some("camera"), &[slide(cam)]);
    });
    let scene = load(&text);
    let a = scene.camera_animation.as_ref().expect("animated");
    assert_eq!(a.animation, 1);
    let all = scene.warnings.join("\n");
    assert!(all.contains("animations 2 also move the camera"), "{all}");
    assert!(all.contains("only the camera is animated"), "{all}");
    assert!(
        a.describe().contains("glTF animation 1 \"both\""),
        "{}",
        a.describe()
    );
}

/// The file of [`file`] with one LINEAR translation channel on the camera, edited by `edit`.
fn edited(edit: impl FnOnce(&mut Value)) -> String {
    let text = file(|b, _, cam| {
        let ch = channel(
            cam,
            AnimatedProperty::Translation,
            Interpolation::Linear,
            &[0.0, 1.0, 2.0],
            &[0.0, 1.0, 5.0, 1.0, 1.0, 5.0, 2.0, 1.0, 5.0],
        );
        b.animation(None, &[ch]);
    });
    let mut json: Value = serde_json::from_str(&text).expect("JSON");
    edit(&mut json);
    json.to_string()
}

fn error(text: &str) -> String {
    match load_slice(text.as_bytes(), None) {
        Ok(_) => panic!("loaded a malformed animation"),
        Err(e) => e.to_string(),
    }
}

/// The builder's times of the three keyframes are accessor 2 (after the floor's position and
/// index accessors); its values accessor 3.
fn set_accessor(json: &mut Value, index: usize, bytes: &[f32]) {
    let data: Vec<u8> = bytes.iter().flat_map(|v| v.to_le_bytes()).collect();
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::Engine::encode(&base64::engine::general_purpose::STANDARD, &data)
    );
    let buffer = json["buffers"].as_array().unwrap().len();
    json["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({"uri": uri, "byteLength": data.len()}));
    let view = json["bufferViews"].as_array().unwrap().len();
    json["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": buffer, "byteLength": data.len()}));
    let accessor = &mut json["accessors"][index];
    accessor["bufferView"] = json!(view);
    accessor.as_object_mut().unwrap().remove("byteOffset");
}

#[test]
fn malformed_camera_animations_are_errors_that_say_what_is_wrong() {
    assert!(
        load(&edited(|_| {})).camera_animation.is_some(),
        "the unedited file"
    );
    let cases: Vec<(&str, String, &[&str])> = vec![
        (
            "times not increasing",
            edited(|j| set_accessor(j, 2, &[0.0, 1.0, 1.0])),
            &[
                "animation 0, channel 0 (node 2 translation)",
                "increase strictly",
            ],
        ),
        (
            "too few values for LINEAR",
            edited(|j| j["accessors"][3]["count"] = json!(2)),
            &["3 keyframe times need 3 output values for LINEAR", "has 2"],
        ),
        (
            "CUBICSPLINE without tangents",
            edited(|j| j["animations"][0]["samplers"][0]["interpolation"] = json!("CUBICSPLINE")),
            &["need 9 output values for CUBICSPLINE"],
        ),
        (
            "a rotation of VEC3s",
            edited(|j| j["animations"][0]["channels"][0]["target"]["path"] = json!("rotation")),
            &["node 2 rotation", "VEC3 but VEC4 is required"],
        ),
        (
            "no keyframes",
            edited(|j| j["accessors"][2]["count"] = json!(0)),
            &["no keyframes"],
        ),
        (
            "a sampler that does not exist",
            edited(|j| j["animations"][0]["channels"][0]["sampler"] = json!(5)),
            &["animations[0].channels[0].sampler"],
        ),
        (
            "an input accessor that does not exist",
            edited(|j| j["animations"][0]["samplers"][0]["input"] = json!(40)),
            &["animations[0].samplers[0].input"],
        ),
        (
            "an unknown interpolation",
            edited(|j| j["animations"][0]["samplers"][0]["interpolation"] = json!("SMOOTH")),
            &["animations[0].samplers[0].interpolation"],
        ),
        (
            "a second channel on a node that does not exist",
            edited(|j| {
                let mut second = j["animations"][0]["channels"][0].clone();
                second["target"]["node"] = json!(17);
                j["animations"][0]["channels"]
                    .as_array_mut()
                    .unwrap()
                    .push(second);
            }),
            &["channel 1", "target node 17 does not exist"],
        ),
        (
            "two channels on the camera's translation",
            edited(|j| {
                let second = j["animations"][0]["channels"][0].clone();
                j["animations"][0]["channels"]
                    .as_array_mut()
                    .unwrap()
                    .push(second);
            }),
            &[
                "channel 1 (node 2 translation)",
                "one channel per node and property",
            ],
        ),
    ];
    for (what, text, expected) in cases {
        let e = error(&text);
        for part in expected {
            assert!(e.contains(part), "{what}: {e:?} lacks {part:?}");
        }
    }
    // A malformed animation that does not move the camera is only a warning.
    let text = edited(|j| {
        j["animations"][0]["channels"][0]["target"]["node"] = json!(0);
        j["animations"][0]["samplers"][0]["input"] = json!(40);
    });
    let scene = load(&text);
    assert!(scene.camera_animation.is_none());
    assert!(
        scene.warnings.iter().any(|w| w.contains("animations[0]")),
        "{:?}",
        scene.warnings
    );
}
