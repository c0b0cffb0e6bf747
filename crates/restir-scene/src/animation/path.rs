//! `--camera-path FILE`: camera keyframes from JSON.
//!
//! ```json
//! {"interpolation": "catmull-rom",
//!  "keyframes": [
//!    {"time": 0.0, "position": [0, 1, 5], "target": [0, 1, 0], "yfov_degrees": 45},
//!    {"time": 2.0, "position": [4, 2, 3], "target": [0, 1, 0], "up": [0, 1, 0]}]}
//! ```
//!
//! `time` in seconds, strictly increasing; `up` defaults to +Y, `yfov_degrees` to 45;
//! `interpolation` is `catmull-rom` (the default) or `linear`.

use std::path::Path;

use glam::{Vec3, Vec4};
use serde_json::Value;

use super::{look_at, CameraTrack};
use crate::keyframes::hermite;
use crate::scene::Camera;

/// How a camera path goes between its keyframes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PathInterpolation {
    /// A cubic Hermite spline through the keyframes whose tangent at each inner keyframe is
    /// the central difference `(p[k+1] - p[k-1]) / (t[k+1] - t[k-1])` (Catmull-Rom with the
    /// keyframe times as its parameter) and at the ends the one-sided difference; with two
    /// keyframes it is linear. Position, target, up and field of view alike.
    #[default]
    CatmullRom,
    /// Straight lines between keyframes (a speed that jumps at every keyframe).
    Linear,
}

/// One keyframe of a [`CameraPath`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathKeyframe {
    pub time: f32,
    pub position: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub yfov: f32,
}

/// Keyframes of position, look-at target, up and field of view; before the first keyframe
/// the camera is the first's, after the last the last's.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraPath {
    pub keyframes: Vec<PathKeyframe>,
    pub interpolation: PathInterpolation,
}

/// Why a camera path file cannot be used; the message names the file, says what is wrong and
/// shows the format.
#[derive(Debug, thiserror::Error)]
#[error(
    "camera path {file}: {reason}. A camera path is JSON: {{\"keyframes\": [{{\"time\": 0, \
     \"position\": [x, y, z], \"target\": [x, y, z], \"yfov_degrees\": 45, \"up\": [0, 1, 0]}}, \
     ...]}}, times in seconds, strictly increasing; up and yfov_degrees are optional \
     (docs/USAGE.md, \"Animation\")"
)]
pub struct CameraPathError {
    pub file: String,
    pub reason: String,
}

const FIELDS: [&str; 5] = ["time", "position", "target", "up", "yfov_degrees"];

fn vec3(key: &Value, what: &str) -> Result<Vec3, String> {
    let bad = || format!("{what} must be an array of three finite numbers, not {key}");
    let items = key.as_array().ok_or_else(bad)?;
    let v: Vec<f32> = items
        .iter()
        .map(|x| x.as_f64().map(|x| x as f32).filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    match v[..] {
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        _ => Err(bad()),
    }
}

fn keyframe(k: usize, json: &Value) -> Result<PathKeyframe, String> {
    let here = |what: String| format!("keyframe {k}: {what}");
    let object = json
        .as_object()
        .ok_or_else(|| here(format!("a keyframe is an object, not {json}")))?;
    if let Some(unknown) = object.keys().find(|key| !FIELDS.contains(&key.as_str())) {
        return Err(here(format!(
            "unknown field \"{unknown}\" (the fields are {})",
            FIELDS.join(", ")
        )));
    }
    let get = |name: &str| {
        object
            .get(name)
            .ok_or_else(|| here(format!("\"{name}\" is missing")))
    };
    let time = get("time")?
        .as_f64()
        .map(|t| t as f32)
        .filter(|t| t.is_finite())
        .ok_or_else(|| here("\"time\" must be a finite number of seconds".into()))?;
    let position = vec3(get("position")?, "\"position\"").map_err(here)?;
    let target = vec3(get("target")?, "\"target\"").map_err(here)?;
    let up = match object.get("up") {
        Some(up) => vec3(up, "\"up\"").map_err(here)?,
        None => Vec3::Y,
    };
    let degrees = match object.get("yfov_degrees") {
        Some(f) => f.as_f64().map(|f| f as f32).ok_or_else(|| {
            here(format!(
                "\"yfov_degrees\" must be a number of degrees, not {f}"
            ))
        })?,
        None => Camera::DEFAULT_YFOV.to_degrees(),
    };
    if !(degrees.is_finite() && degrees > 0.0 && degrees < 180.0) {
        return Err(here(format!(
            "\"yfov_degrees\" is {degrees}; the vertical field of view must be between 0 and \
             180 degrees"
        )));
    }
    let key = PathKeyframe {
        time,
        position,
        target,
        up,
        yfov: degrees.to_radians(),
    };
    if position == target {
        return Err(here(format!(
            "the target is the position ({position}): the camera must look somewhere else"
        )));
    }
    if key.camera().is_none() {
        return Err(here(format!(
            "\"up\" {up} is zero or parallel to the view direction {}: give an up that is not",
            (target - position).normalize()
        )));
    }
    Ok(key)
}

impl PathKeyframe {
    /// The keyframe's camera (None when degenerate, which [`CameraPath::parse`] refuses).
    pub fn camera(&self) -> Option<Camera> {
        look_at(self.position, self.target, self.up, self.yfov)
    }
}

impl CameraPath {
    /// Reads a camera path file.
    pub fn load(path: &Path) -> Result<CameraPath, CameraPathError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| CameraPathError {
            file: file.clone(),
            reason: match e.kind() {
                std::io::ErrorKind::NotFound => "the file does not exist".into(),
                _ => format!("cannot read it ({e})"),
            },
        })?;
        Self::parse(&text).map_err(|reason| CameraPathError { file, reason })
    }

    /// Parses a camera path's JSON text; the error is the reason only.
    pub fn parse(text: &str) -> Result<CameraPath, String> {
        let json: Value =
            serde_json::from_str(text).map_err(|e| format!("it is not valid JSON ({e})"))?;
        let object = json
            .as_object()
            .ok_or("the file must hold a JSON object with a \"keyframes\" array")?;
        if let Some(unknown) = object
            .keys()
            .find(|k| !["keyframes", "interpolation"].contains(&k.as_str()))
        {
            return Err(format!(
                "unknown field \"{unknown}\" (the fields are keyframes and interpolation)"
            ));
        }
        let interpolation = match object.get("interpolation").map(|v| v.as_str()) {
            None | Some(Some("catmull-rom")) => PathInterpolation::CatmullRom,
            Some(Some("linear")) => PathInterpolation::Linear,
            Some(_) => {
                return Err(format!(
                    "\"interpolation\" is {}; it is \"catmull-rom\" (the default) or \"linear\"",
                    object["interpolation"]
                ))
            }
        };
        let list = object
            .get("keyframes")
            .ok_or("\"keyframes\" is missing")?
            .as_array()
            .ok_or("\"keyframes\" must be an array of keyframes")?;
        if list.is_empty() {
            return Err("\"keyframes\" is empty: give at least one keyframe".into());
        }
        let keyframes: Vec<PathKeyframe> = list
            .iter()
            .enumerate()
            .map(|(k, json)| keyframe(k, json))
            .collect::<Result<_, _>>()?;
        if let Some(k) = keyframes.windows(2).position(|w| w[1].time <= w[0].time) {
            return Err(format!(
                "the times must increase strictly, but keyframe {} (time {}) is not after \
                 keyframe {k} (time {})",
                k + 1,
                keyframes[k + 1].time,
                keyframes[k].time
            ));
        }
        Ok(CameraPath {
            keyframes,
            interpolation,
        })
    }

    /// Position, target, up (xyz) and field of view (the position's w) of keyframe `k`.
    fn packed(&self, k: usize) -> [Vec4; 3] {
        let key = &self.keyframes[k];
        [
            key.position.extend(key.yfov),
            key.target.extend(0.0),
            key.up.extend(0.0),
        ]
    }

    /// The tangent (per second) at keyframe `k` of quantity `q` of [`Self::packed`].
    fn tangent(&self, k: usize, q: usize) -> Vec4 {
        let n = self.keyframes.len();
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let dt = self.keyframes[b].time - self.keyframes[a].time;
        (self.packed(b)[q] - self.packed(a)[q]) / dt
    }
}

impl CameraTrack for CameraPath {
    fn camera_at(&self, t: f32) -> Camera {
        let keys = &self.keyframes;
        let n = keys.len();
        let fallback = |k: usize| keys[k].camera().expect("keyframes are checked when parsed");
        if n == 1 || t.is_nan() || t <= keys[0].time {
            return fallback(0);
        }
        if t >= keys[n - 1].time {
            return fallback(n - 1);
        }
        let k = keys.partition_point(|key| key.time <= t) - 1;
        let dt = keys[k + 1].time - keys[k].time;
        let s = (t - keys[k].time) / dt;
        let (p0, p1) = (self.packed(k), self.packed(k + 1));
        let value = |q: usize| match self.interpolation {
            PathInterpolation::Linear => p0[q].lerp(p1[q], s),
            PathInterpolation::CatmullRom => hermite(
                p0[q],
                dt * self.tangent(k, q),
                p1[q],
                dt * self.tangent(k + 1, q),
                s,
            ),
        };
        let [position, target, up] = [value(0), value(1), value(2)];
        let yfov = position.w.clamp(1e-3, std::f32::consts::PI - 1e-3);
        look_at(position.truncate(), target.truncate(), up.truncate(), yfov)
            .unwrap_or_else(|| fallback(k))
    }

    fn time_range(&self) -> Option<(f32, f32)> {
        let keys = &self.keyframes;
        Some((keys[0].time, keys[keys.len() - 1].time))
    }

    fn describe(&self) -> String {
        let (a, b) = self.time_range().expect("a path has keyframes");
        let how = match self.interpolation {
            PathInterpolation::CatmullRom => "Catmull-Rom",
            PathInterpolation::Linear => "linear",
        };
        format!(
            "a camera path of {} keyframes from {a} s to {b} s ({how})",
            self.keyframes.len()
        )
    }
}
