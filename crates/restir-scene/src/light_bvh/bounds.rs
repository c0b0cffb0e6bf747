//! The bounds of a set of lights that a light BVH node keeps (Conty Estevez and Kulla 2018, as
//! pbrt-v4's `LightBounds`): a box around their positions, their power, and an orientation
//! cone: every light's emission normal lies within `theta_o` of `w`, and each emits only
//! within `theta_e` of its normal. From these, [`LightBounds::importance`] bounds what the
//! lights can send to a shading point, so that a node which cannot light a point gets 0.
//!
//! The arithmetic is f32 and mirrored operation for operation in `shaders/lib/light_bvh.wgsl`;
//! the host copy builds the tree and is the reference of the tests.

use glam::Vec3;
use std::f32::consts::PI;

/// How much wider than the exact union an interior node's orientation cone is stored
/// (radians): the union is computed in f32, where the angle between two nearly parallel unit
/// vectors, acos of their dot product, is only resolved to about 3e-4; a cone that came out
/// narrower than a light's normal would give that light importance 0 where it emits.
pub const CONE_MARGIN: f32 = 1e-3;

/// Light bounds: positions within `[lo, hi]`, total power `phi`, emission normals within the
/// cone (`w`, `cos_theta_o`), emission within `theta_e` of the normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBounds {
    pub lo: Vec3,
    pub hi: Vec3,
    pub phi: f32,
    pub w: Vec3,
    pub cos_theta_o: f32,
    pub cos_theta_e: f32,
}

/// cos(max(0, a - b)) from the sines and cosines of a and b in [0, pi].
pub fn cos_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        1.0
    } else {
        cos_a * cos_b + sin_a * sin_b
    }
}

/// sin(max(0, a - b)) from the sines and cosines of a and b in [0, pi].
pub fn sin_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        0.0
    } else {
        sin_a * cos_b - cos_a * sin_b
    }
}

fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

fn safe_acos(x: f32) -> f32 {
    x.clamp(-1.0, 1.0).acos()
}

impl LightBounds {
    /// An emissive triangle (one-sided: it emits into the hemisphere of its winding's
    /// normal) of power `phi`; the hemisphere is widened by [`CONE_MARGIN`], so that rounding
    /// cannot give 0 to a point barely in front.
    pub fn triangle(p: [Vec3; 3], phi: f32) -> Self {
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        Self {
            lo: p[0].min(p[1]).min(p[2]),
            hi: p[0].max(p[1]).max(p[2]),
            phi,
            w: n,
            cos_theta_o: 1.0,
            cos_theta_e: -CONE_MARGIN.sin(),
        }
    }

    /// A point light: every direction.
    pub fn point(position: Vec3, phi: f32) -> Self {
        Self {
            lo: position,
            hi: position,
            phi,
            w: Vec3::Z,
            cos_theta_o: -1.0,
            cos_theta_e: 0.0,
        }
    }

    /// A spot light along `direction`: full intensity within the inner cone, none beyond the
    /// outer one (pbrt-v4: theta_o the inner angle, theta_e the rest up to the outer one,
    /// widened by [`CONE_MARGIN`] so that a hard-edged spot, inner = outer, keeps its inside).
    pub fn spot(position: Vec3, direction: Vec3, cos_inner: f32, cos_outer: f32, phi: f32) -> Self {
        let theta_inner = safe_acos(cos_inner);
        let theta_outer = safe_acos(cos_outer).max(theta_inner);
        Self {
            lo: position,
            hi: position,
            phi,
            w: direction.normalize_or_zero(),
            cos_theta_o: cos_inner.clamp(-1.0, 1.0),
            cos_theta_e: (theta_outer - theta_inner + CONE_MARGIN).cos(),
        }
    }

    pub fn centroid(&self) -> Vec3 {
        0.5 * (self.lo + self.hi)
    }

    /// Both sets: the box around both boxes, the power summed, the smallest cone around both
    /// cones (pbrt-v4's `DirectionCone::Union`) widened by [`CONE_MARGIN`], the wider emission
    /// spread.
    pub fn union(&self, b: &LightBounds) -> LightBounds {
        if self.phi == 0.0 {
            return *b;
        }
        if b.phi == 0.0 {
            return *self;
        }
        let (w, cos_theta_o) = cone_union(self.w, self.cos_theta_o, b.w, b.cos_theta_o);
        LightBounds {
            lo: self.lo.min(b.lo),
            hi: self.hi.max(b.hi),
            phi: self.phi + b.phi,
            w,
            cos_theta_o,
            cos_theta_e: self.cos_theta_e.min(b.cos_theta_e),
        }
    }

    /// An upper bound, up to the constant factor of the tree's whole, of what these lights
    /// send to point `p` with normal `n` (the zero vector: any orientation): power x the
    /// largest emission cosine x the largest receiver cosine / squared distance, each angle
    /// reduced by the largest angle the box subtends from `p` (pbrt-v4's
    /// `LightBounds::Importance`, one-sided at the receiver: lights that are all below the
    /// surface's tangent plane get 0, as do points behind all of the lights' cones).
    pub fn importance(&self, p: Vec3, n: Vec3) -> f32 {
        let pc = self.centroid();
        let to_p = p - pc;
        let dist2 = to_p.length_squared();
        let diagonal = self.hi - self.lo;
        let d2 = dist2.max(0.5 * diagonal.length());
        let wi = if dist2 > 0.0 {
            to_p / dist2.sqrt()
        } else {
            Vec3::ZERO
        };
        let cos_w = self.w.dot(wi);
        let sin_w = safe_sqrt(1.0 - cos_w * cos_w);
        // The cone of directions towards the box's bounding sphere.
        let r2 = 0.25 * diagonal.length_squared();
        let cos_b = if dist2 < r2 {
            -1.0
        } else {
            safe_sqrt(1.0 - r2 / dist2)
        };
        let sin_b = safe_sqrt(1.0 - cos_b * cos_b);
        let sin_o = safe_sqrt(1.0 - self.cos_theta_o * self.cos_theta_o);
        let cos_x = cos_sub_clamped(sin_w, cos_w, sin_o, self.cos_theta_o);
        let sin_x = sin_sub_clamped(sin_w, cos_w, sin_o, self.cos_theta_o);
        let cos_p = cos_sub_clamped(sin_x, cos_x, sin_b, cos_b);
        if cos_p <= self.cos_theta_e {
            return 0.0;
        }
        let mut importance = self.phi * cos_p / d2;
        if n != Vec3::ZERO {
            let cos_i = -n.dot(wi);
            let sin_i = safe_sqrt(1.0 - cos_i * cos_i);
            importance *= cos_sub_clamped(sin_i, cos_i, sin_b, cos_b);
        }
        importance.max(0.0)
    }

    /// pbrt-v4's surface-area-orientation cost of these bounds as one child of a box of
    /// extent `parent` split along axis `dim`: power x the orientation cone's measure x the
    /// box's area, with a factor that favours splitting the box's long axis.
    pub fn cost(&self, parent: Vec3, dim: usize) -> f32 {
        if self.phi == 0.0 {
            return 0.0;
        }
        let theta_o = safe_acos(self.cos_theta_o);
        let theta_e = safe_acos(self.cos_theta_e);
        let theta_w = (theta_o + theta_e).min(PI);
        let sin_o = safe_sqrt(1.0 - self.cos_theta_o * self.cos_theta_o);
        let m_omega = 2.0 * PI * (1.0 - self.cos_theta_o)
            + PI / 2.0
                * (2.0 * theta_w * sin_o - (theta_o - 2.0 * theta_w).cos() - 2.0 * theta_o * sin_o
                    + self.cos_theta_o);
        let d = parent;
        let kr = if d[dim] > 0.0 {
            d.max_element() / d[dim]
        } else {
            1.0
        };
        let e = self.hi - self.lo;
        let area = 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
        self.phi * m_omega * kr * area
    }
}

/// The smallest cone containing cones (a, cos_a) and (b, cos_b), widened by [`CONE_MARGIN`].
fn cone_union(wa: Vec3, cos_a: f32, wb: Vec3, cos_b: f32) -> (Vec3, f32) {
    if wa == wb {
        // The common case of many emitters facing one way: no trigonometry.
        return (wa, cos_a.min(cos_b));
    }
    let theta_a = safe_acos(cos_a);
    let theta_b = safe_acos(cos_b);
    let theta_d = safe_acos(wa.dot(wb));
    let widened = |w: Vec3, theta: f32| {
        let t = theta + CONE_MARGIN;
        (w, if t >= PI { -1.0 } else { t.cos() })
    };
    if (theta_d + theta_b).min(PI) <= theta_a {
        return (wa, cos_a);
    }
    if (theta_d + theta_a).min(PI) <= theta_b {
        return (wb, cos_b);
    }
    let theta_o = 0.5 * (theta_a + theta_d + theta_b);
    if theta_o + CONE_MARGIN >= PI {
        return (Vec3::Z, -1.0);
    }
    let axis = wa.cross(wb);
    if axis.length_squared() == 0.0 {
        return (Vec3::Z, -1.0);
    }
    let rotation = glam::Quat::from_axis_angle(axis.normalize(), theta_o - theta_a);
    widened((rotation * wa).normalize(), theta_o)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_unit(state: &mut u64) -> Vec3 {
        loop {
            let v = Vec3::new(next(state), next(state), next(state)) * 2.0 - Vec3::ONE;
            if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }

    fn next(state: &mut u64) -> f32 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 40) as f32) / (1u64 << 24) as f32
    }

    #[test]
    fn cone_union_contains_both_cones() {
        let mut s = 7u64;
        for _ in 0..20000 {
            let (wa, wb) = (random_unit(&mut s), random_unit(&mut s));
            let (ca, cb) = (next(&mut s) * 2.0 - 1.0, next(&mut s) * 2.0 - 1.0);
            let (w, c) = cone_union(wa, ca, wb, cb);
            // Each input cone's rim direction farthest from w must be inside the union (in
            // f64: f32's acos of a dot product near 1 is off by up to 3e-4).
            let w64 = w.as_dvec3().normalize();
            for (wi, ci) in [(wa, ca), (wb, cb)] {
                let theta =
                    w64.dot(wi.as_dvec3().normalize()).clamp(-1.0, 1.0).acos() + (ci as f64).acos();
                assert!(
                    c <= -1.0 || theta <= (c as f64).acos() + 1e-6,
                    "cone ({wi}, {ci}) not inside ({w}, {c})"
                );
            }
        }
    }

    #[test]
    fn importance_is_zero_only_where_no_light_point_can_reach() {
        // A triangle above the plane z = 0 facing down lights a point below facing up; one
        // facing up does not; a point whose tangent plane has the light below gets 0.
        let down = LightBounds::triangle(
            [
                Vec3::new(0.0, 0.0, 1.0),
                Vec3::new(0.0, 1.0, 1.0),
                Vec3::new(1.0, 0.0, 1.0),
            ],
            1.0,
        );
        assert!(down.w.z < 0.0);
        let p = Vec3::new(0.3, 0.3, 0.0);
        assert!(down.importance(p, Vec3::Z) > 0.0);
        assert_eq!(down.importance(p, -Vec3::Z), 0.0);
        assert!(down.importance(p, Vec3::ZERO) > 0.0);
        let up = LightBounds { w: -down.w, ..down };
        assert_eq!(up.importance(p, Vec3::Z), 0.0);
        // Behind the light's plane, beyond what its bounding sphere subtends: 0.
        assert_eq!(down.importance(Vec3::new(5.0, 0.0, 3.0), Vec3::ZERO), 0.0);
        // In its plane: the bounding sphere reaches past it, so not 0.
        assert!(down.importance(Vec3::new(5.0, 0.0, 1.0), Vec3::ZERO) > 0.0);
        // A spot pointing away gets 0 beyond its outer cone, > 0 inside it.
        let spot = LightBounds::spot(Vec3::ZERO, -Vec3::Z, 0.9, 0.8, 1.0);
        assert!(spot.importance(Vec3::new(0.0, 0.0, -3.0), Vec3::Z) > 0.0);
        assert_eq!(spot.importance(Vec3::new(3.0, 0.0, -1.0), Vec3::ZERO), 0.0);
        // A point light reaches everything in front of the receiver.
        let point = LightBounds::point(Vec3::ZERO, 1.0);
        assert!(point.importance(Vec3::new(0.0, 0.0, -1.0), Vec3::Z) > 0.0);
        assert_eq!(point.importance(Vec3::new(0.0, 0.0, -1.0), -Vec3::Z), 0.0);
    }
}
