//! glTF animation samplers: keyframe times and values, interpolated as the glTF 2.0
//! specification's "Animations" section and its Appendix C ("Interpolation") define.

use glam::Vec4;

/// glTF `animation.sampler.interpolation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// The value of the keyframe at or before the time (piecewise constant).
    Step,
    /// Linear between keyframes; rotations by spherical linear interpolation (slerp), the
    /// shorter way round.
    Linear,
    /// Cubic Hermite spline: each keyframe has an in-tangent, a value and an out-tangent;
    /// rotations are normalised after interpolation.
    CubicSpline,
}

impl Interpolation {
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
            Interpolation::CubicSpline => "CUBICSPLINE",
        }
    }
}

/// One animated property of a node: keyframe times (seconds, strictly increasing) and values.
/// Translations and scales are `Vec4`s with w = 0; rotations are unit quaternions (x, y, z,
/// w), glTF's order.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    pub times: Vec<f32>,
    /// One value per keyframe; for [`Interpolation::CubicSpline`] three: in-tangent, value,
    /// out-tangent (`values[3k]`, `values[3k + 1]`, `values[3k + 2]`), the accessor's order.
    pub values: Vec<Vec4>,
    pub interpolation: Interpolation,
    /// A rotation: slerp for [`Interpolation::Linear`], normalised after
    /// [`Interpolation::CubicSpline`]. Keyframe values are returned as given (the rest pose
    /// of the loader is not normalised either), also on a keyframe's time.
    pub rotation: bool,
}

impl Track {
    /// A track, after checking what the spec requires of its data: at least one keyframe,
    /// finite times, strictly increasing, one value per keyframe (three for cubic splines),
    /// finite values. The error is the reason only.
    pub fn new(
        times: Vec<f32>,
        values: Vec<Vec4>,
        interpolation: Interpolation,
        rotation: bool,
    ) -> Result<Track, String> {
        if times.is_empty() {
            return Err("the sampler has no keyframes (its input accessor is empty)".into());
        }
        if let Some(k) = times.iter().position(|t| !t.is_finite()) {
            return Err(format!("keyframe time {k} is not a finite number"));
        }
        if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "keyframe times must increase strictly, but time {} ({}) is not after time {k} \
                 ({})",
                k + 1,
                times[k + 1],
                times[k]
            ));
        }
        let per_key = if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        if values.len() != per_key * times.len() {
            return Err(format!(
                "{} keyframe times need {} output values for {}, but the output accessor has {}",
                times.len(),
                per_key * times.len(),
                interpolation.name(),
                values.len()
            ));
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(format!("output value {k} is not finite"));
        }
        Ok(Track {
            times,
            values,
            interpolation,
            rotation,
        })
    }

    /// The first and last keyframe times.
    pub fn range(&self) -> (f32, f32) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    /// The value of keyframe `k` (the middle one of a cubic spline's three).
    fn value(&self, k: usize) -> Vec4 {
        match self.interpolation {
            Interpolation::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        }
    }

    /// The value at time `t`: the first keyframe's value before the first time, the last's
    /// after the last time (the spec's clamping), interpolated in between.
    pub fn sample(&self, t: f32) -> Vec4 {
        let n = self.times.len();
        let (first, last) = self.range();
        let v = if t.is_nan() || t <= first {
            self.value(0)
        } else if t >= last {
            self.value(n - 1)
        } else {
            // times[k] <= t < times[k + 1], k + 1 < n.
            let k = self.times.partition_point(|&x| x <= t) - 1;
            let (t0, t1) = (self.times[k], self.times[k + 1]);
            let dt = t1 - t0;
            let s = (t - t0) / dt;
            if s <= 0.0 {
                // On a keyframe: its value as the file gives it, bit for bit.
                return self.value(k);
            }
            match self.interpolation {
                Interpolation::Step => self.value(k),
                Interpolation::Linear if self.rotation => {
                    slerp(self.value(k), self.value(k + 1), s)
                }
                Interpolation::Linear => self.value(k).lerp(self.value(k + 1), s),
                Interpolation::CubicSpline => {
                    let p0 = self.values[3 * k + 1];
                    let m0 = dt * self.values[3 * k + 2];
                    let p1 = self.values[3 * (k + 1) + 1];
                    let m1 = dt * self.values[3 * (k + 1)];
                    hermite(p0, m0, p1, m1, s)
                }
            }
        };
        if self.rotation && self.interpolation == Interpolation::CubicSpline {
            // A spline of unit quaternions leaves the unit sphere: the spec normalises it.
            v.normalize_or(Vec4::W)
        } else {
            v
        }
    }
}

/// The cubic Hermite spline of glTF's CUBICSPLINE at `s` in [0, 1]: values `p0`, `p1`,
/// tangents `m0`, `m1` already scaled by the keyframe interval.
pub fn hermite(p0: Vec4, m0: Vec4, p1: Vec4, m1: Vec4, s: f32) -> Vec4 {
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * p0
        + (s3 - 2.0 * s2 + s) * m0
        + (-2.0 * s3 + 3.0 * s2) * p1
        + (s3 - s2) * m1
}

/// Spherical linear interpolation of unit quaternions (glTF 2.0, Appendix C): the angle
/// `a = acos(|q0 . q1|)`, the result `sin(a (1 - s)) / sin(a) q0 + sign(q0 . q1) sin(a s) /
/// sin(a) q1`, the shorter way round. Nearly equal quaternions are interpolated linearly and
/// normalised (the slerp weights are 0/0 there).
pub fn slerp(q0: Vec4, q1: Vec4, s: f32) -> Vec4 {
    let d = q0.dot(q1);
    let (q1, d) = if d < 0.0 { (-q1, -d) } else { (q1, d) };
    if d > 0.9995 {
        return q0.lerp(q1, s).normalize_or(Vec4::W);
    }
    let a = d.min(1.0).acos();
    let sin_a = a.sin();
    q0 * ((a * (1.0 - s)).sin() / sin_a) + q1 * ((a * s).sin() / sin_a)
}
