//! The glTF 2.0 metallic-roughness BRDF (the specification's Appendix B) with the
//! `KHR_materials_specular` factor, and its importance sampling: the CPU twin of
//! `shaders/lib/brdf.wgsl`, operation for operation, so that tests can compare the GPU's
//! values, pdfs and sampled directions with it.
//!
//! - `alpha = roughness^2` (clamped to [`MIN_ALPHA`]), Trowbridge-Reitz/GGX normal
//!   distribution `D`, the height-correlated Smith visibility `V = G2 / (4 |n.l| |n.v|)`.
//! - Schlick Fresnel: `F0 = base colour` for metals; for dielectrics `F0 = 0.04 s`,
//!   `F90 = s` with `s` the specularFactor (1 by default, 0 for a pure Lambertian surface).
//! - `f = mix(dielectric, metal, metallic)`, `dielectric = (1 - F) base / pi + F D V`,
//!   `metal = F(base) D V`.
//! - A surface with metallic 0 and specularFactor 0 is exactly Lambert (`base / pi`) and is
//!   evaluated and sampled as such ([`MetalRough::is_lambert`]).
//!
//! Sampling: one of two lobes, the visible normals of GGX (Heitz 2018) or the cosine lobe,
//! chosen with probability [`MetalRough::specular_probability`] (the Fresnel-weighted
//! albedos of the two lobes at the view angle); the pdf is the mixture of both.

use glam::Vec3;

pub const PI: f32 = std::f32::consts::PI;
pub const INV_PI: f32 = std::f32::consts::FRAC_1_PI;
/// The smallest GGX alpha: roughness below about 0.03 renders as roughness 0.03 (a perfect
/// mirror has no density that light sampling could meet).
pub const MIN_ALPHA: f32 = 1e-3;
/// The smallest cosine of the view direction with the shading normal: a view below the
/// shading normal's horizon (seen past the geometric normal) is bent up to it.
pub const MIN_COS_VIEW: f32 = 1e-4;

/// Rec. 709 luminance, as `math.wgsl`.
pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// A metallic-roughness material at one surface point (factors times textures).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetalRough {
    /// Linear base colour.
    pub base_color: Vec3,
    pub metallic: f32,
    /// Perceptual roughness; the GGX alpha is its square.
    pub roughness: f32,
    /// KHR_materials_specular specularFactor (1 when absent).
    pub specular: f32,
}

/// Trowbridge-Reitz/GGX normal distribution D(h) for `n_dot_h = cos(theta_h)`.
pub fn ggx_d(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// The height-correlated Smith visibility V = G2 / (4 n.l n.v) of the glTF specification.
pub fn smith_visibility(n_dot_l: f32, n_dot_v: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let gl = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    0.5 / (gv + gl)
}

/// (1 - cos)^5, Schlick's weight.
pub fn schlick_weight(cos: f32) -> f32 {
    let m = (1.0 - cos).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// The view direction `wo` bent above the shading normal's horizon when it lies below it.
pub fn bend_view(n: Vec3, wo: Vec3) -> Vec3 {
    let c = n.dot(wo);
    if c >= MIN_COS_VIEW {
        wo
    } else {
        (wo + n * (2.0 * MIN_COS_VIEW - c)).normalize()
    }
}

/// An orthonormal basis (t, b) about unit `n` (Duff et al. 2017), as `sample_cosine` builds.
pub fn basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bt = Vec3::new(b, sign + n.y * n.y * a, -n.y);
    (t, bt)
}

/// A unit vector about `n` with pdf cos / pi (Malley's method), as `sample_cosine`.
pub fn sample_cosine(n: Vec3, u1: f32, u2: f32) -> Vec3 {
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    let local = Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
    let (t, bt) = basis(n);
    (local.x * t + local.y * bt + local.z * n).normalize()
}

/// A GGX visible normal (Heitz 2018, "Sampling the GGX Distribution of Visible Normals") for
/// the view `wo_local` in the frame whose z is the normal.
pub fn sample_vndf_local(wo_local: Vec3, alpha: f32, u1: f32, u2: f32) -> Vec3 {
    let vh = Vec3::new(alpha * wo_local.x, alpha * wo_local.y, wo_local.z).normalize();
    let lensq = vh.x * vh.x + vh.y * vh.y;
    let t1 = if lensq > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    let p1 = r * phi.cos();
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * phi.sin();
    let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize()
}

impl MetalRough {
    /// A pure Lambertian reflector.
    pub fn lambert(albedo: Vec3) -> Self {
        Self {
            base_color: albedo,
            metallic: 0.0,
            roughness: 1.0,
            specular: 0.0,
        }
    }

    pub fn alpha(&self) -> f32 {
        (self.roughness * self.roughness).max(MIN_ALPHA)
    }

    /// Metallic 0 and specularFactor 0: `f = base / pi`, sampled by the cosine lobe alone.
    pub fn is_lambert(&self) -> bool {
        self.metallic == 0.0 && self.specular == 0.0
    }

    /// f(wo, wi) (without the cosine) about shading normal `n`; 0 below its horizon.
    pub fn eval(&self, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
        let n_dot_l = n.dot(wi);
        if n_dot_l <= 0.0 {
            return Vec3::ZERO;
        }
        let diffuse = self.base_color * INV_PI;
        if self.is_lambert() {
            return diffuse;
        }
        let wo = bend_view(n, wo);
        let n_dot_v = n.dot(wo);
        let h = (wo + wi).normalize();
        let n_dot_h = n.dot(h).max(0.0);
        let v_dot_h = wo.dot(h).max(0.0);
        let alpha = self.alpha();
        let spec = ggx_d(n_dot_h, alpha) * smith_visibility(n_dot_l, n_dot_v, alpha);
        let fw = schlick_weight(v_dot_h);
        let f_metal = self.base_color + (Vec3::ONE - self.base_color) * fw;
        let f0 = 0.04 * self.specular;
        let f_dielectric = f0 + (self.specular - f0) * fw;
        let dielectric = diffuse * (1.0 - f_dielectric) + Vec3::splat(spec * f_dielectric);
        let metal = f_metal * spec;
        dielectric * (1.0 - self.metallic) + metal * self.metallic
    }

    /// The probability that [`Self::sample`] takes the GGX lobe: the specular lobe's Fresnel
    /// weight at the view angle against the diffuse lobe's albedo.
    pub fn specular_probability(&self, n: Vec3, wo: Vec3) -> f32 {
        if self.is_lambert() {
            return 0.0;
        }
        let fw = schlick_weight(n.dot(bend_view(n, wo)));
        let f_metal = luminance(self.base_color + (Vec3::ONE - self.base_color) * fw);
        let f0 = 0.04 * self.specular;
        let f_dielectric = f0 + (self.specular - f0) * fw;
        let w_spec = self.metallic * f_metal + (1.0 - self.metallic) * f_dielectric;
        let w_diff = (1.0 - self.metallic) * luminance(self.base_color) * (1.0 - f_dielectric);
        if w_spec + w_diff > 0.0 {
            w_spec / (w_spec + w_diff)
        } else {
            0.0
        }
    }

    /// The solid-angle pdf of [`Self::sample`] returning `wi`: the mixture of the VNDF
    /// reflection pdf D(h) G1(wo) / (4 n.wo) and cos / pi. 0 below the horizon.
    pub fn pdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        let n_dot_l = n.dot(wi);
        if n_dot_l <= 0.0 {
            return 0.0;
        }
        let cosine = n_dot_l * INV_PI;
        let p_spec = self.specular_probability(n, wo);
        if p_spec <= 0.0 {
            return cosine;
        }
        let wo = bend_view(n, wo);
        let n_dot_v = n.dot(wo);
        let h = (wo + wi).normalize();
        let alpha = self.alpha();
        let a2 = alpha * alpha;
        let vndf = ggx_d(n.dot(h).max(0.0), alpha)
            / (2.0 * (n_dot_v + (a2 + (1.0 - a2) * n_dot_v * n_dot_v).sqrt()));
        p_spec * vndf + (1.0 - p_spec) * cosine
    }

    /// A direction from the mixture, from two uniforms (the first also picks the lobe). It
    /// may lie below the horizon (a GGX reflection past it); the caller discards those.
    pub fn sample(&self, n: Vec3, wo: Vec3, u1: f32, u2: f32) -> Vec3 {
        let p_spec = self.specular_probability(n, wo);
        if u1 >= p_spec {
            return sample_cosine(n, (u1 - p_spec) / (1.0 - p_spec), u2);
        }
        let wo = bend_view(n, wo);
        let (t, bt) = basis(n);
        let local = Vec3::new(wo.dot(t), wo.dot(bt), wo.dot(n));
        let m = sample_vndf_local(local, self.alpha(), u1 / p_spec, u2);
        let h = (m.x * t + m.y * bt + m.z * n).normalize();
        2.0 * wo.dot(h) * h - wo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pcg32;

    fn materials() -> Vec<MetalRough> {
        let mut out = Vec::new();
        for roughness in [0.1, 0.3, 0.6, 1.0] {
            for metallic in [0.0, 1.0] {
                out.push(MetalRough {
                    base_color: Vec3::new(0.9, 0.6, 0.3),
                    metallic,
                    roughness,
                    specular: 1.0,
                });
            }
        }
        out
    }

    fn views() -> [Vec3; 3] {
        [
            Vec3::Z,
            Vec3::new(0.6, 0.0, 0.8),
            Vec3::new(-0.2, 0.97, 0.14).normalize(),
        ]
    }

    /// The white furnace of GGX: the projected area of the visible normals is the projected
    /// area of the surface, int D(h) (n.h) dh = 1, checked by uniform hemisphere sampling
    /// (alpha >= 0.1 keeps the integrand tame).
    #[test]
    fn ggx_d_is_normalised() {
        let mut rng = Pcg32::new(7);
        for alpha in [0.1f32, 0.3, 0.7, 1.0] {
            let n = 400_000;
            let mut sum = 0.0f64;
            for _ in 0..n {
                let cos = rng.next_f32();
                sum += (ggx_d(cos, alpha) * cos) as f64 * 2.0 * std::f64::consts::PI;
            }
            let mean = sum / n as f64;
            assert!((mean - 1.0).abs() < 0.02, "alpha {alpha}: {mean}");
        }
    }

    /// pdf is the density of sample: E[g(wi) / pdf(wi)] over samples equals the integral of
    /// g over the hemisphere (g = 1 gives the valid fraction, here 2 pi P(valid) needs the
    /// samples below the horizon counted as zero), and the sampled directions' valid share
    /// equals the pdf's integral by uniform sampling.
    #[test]
    fn pdf_integrates_to_the_valid_fraction() {
        let mut rng = Pcg32::new(3);
        for m in materials() {
            for wo in views() {
                let n = Vec3::Z;
                let draws = 200_000;
                let mut valid = 0usize;
                for _ in 0..draws {
                    let wi = m.sample(n, wo, rng.next_f32(), rng.next_f32());
                    if wi.z > 0.0 {
                        valid += 1;
                    }
                }
                let valid = valid as f64 / draws as f64;
                // int pdf over the hemisphere, sampling from the defensive mixture
                // q = (cos / pi + pdf) / 2 (bounded weights however peaked the lobe).
                let mut sum = 0.0f64;
                for _ in 0..draws {
                    let wi = if rng.next_f32() < 0.5 {
                        sample_cosine(n, rng.next_f32(), rng.next_f32())
                    } else {
                        m.sample(n, wo, rng.next_f32(), rng.next_f32())
                    };
                    if wi.z > 0.0 {
                        let p = m.pdf(n, wo, wi) as f64;
                        sum += p / (0.5 * (wi.z * INV_PI) as f64 + 0.5 * p);
                    }
                }
                let integral = sum / draws as f64;
                assert!(
                    (integral - valid).abs() < 0.01,
                    "{m:?} wo {wo}: int pdf {integral} vs valid share {valid}"
                );
            }
        }
    }

    /// Lambert is exactly base / pi and cosine sampling.
    #[test]
    fn lambert_is_exact() {
        let m = MetalRough::lambert(Vec3::new(0.5, 0.25, 0.125));
        let n = Vec3::Z;
        let wi = Vec3::new(0.3, 0.4, 0.866).normalize();
        assert_eq!(m.eval(n, Vec3::X, wi), m.base_color * INV_PI);
        assert_eq!(m.pdf(n, Vec3::X, wi), wi.z * INV_PI);
        assert_eq!(m.sample(n, Vec3::Z, 0.3, 0.7), sample_cosine(n, 0.3, 0.7));
    }

    /// Reciprocity f(wo, wi) = f(wi, wo) for views above the horizon.
    #[test]
    fn reciprocal() {
        let n = Vec3::Z;
        let a = Vec3::new(0.3, -0.2, 0.9).normalize();
        let b = Vec3::new(-0.5, 0.1, 0.6).normalize();
        for m in materials() {
            let (x, y) = (m.eval(n, a, b), m.eval(n, b, a));
            assert!(
                (x - y).abs().max_element() <= 1e-5 * x.max_element(),
                "{x} {y}"
            );
        }
    }

    /// Energy: a white metal's directional albedo int f cos never exceeds 1 (GGX single
    /// scattering loses energy, it never gains it; at roughness 1 and normal view it keeps only
    /// 1 - ln 2 = 0.307, in closed form). The glTF dielectric mix is left out: weighting the diffuse lobe by
    /// 1 - F(v.h) rather than 1 - F(n.v) lets it exceed 1 at grazing views, by the
    /// specification's design.
    #[test]
    fn metal_albedo_at_most_one() {
        let mut rng = Pcg32::new(11);
        for mut m in materials().into_iter().filter(|m| m.metallic == 1.0) {
            m.base_color = Vec3::ONE;
            for wo in views() {
                let n = Vec3::Z;
                let draws = 100_000;
                let mut sum = Vec3::ZERO;
                for _ in 0..draws {
                    let wi = m.sample(n, wo, rng.next_f32(), rng.next_f32());
                    let pdf = m.pdf(n, wo, wi);
                    if pdf > 0.0 {
                        sum += m.eval(n, wo, wi) * wi.z / pdf;
                    }
                }
                let albedo = sum / draws as f32;
                assert!(albedo.max_element() < 1.02, "{m:?} {wo}: {albedo}");
                if m.roughness == 1.0 && wo == Vec3::Z {
                    let exact = 1.0 - std::f32::consts::LN_2;
                    assert!(
                        (albedo.x - exact).abs() < 0.01 * exact,
                        "{albedo} vs {exact}"
                    );
                }
                assert!(albedo.min_element() > 0.25, "{m:?} {wo}: {albedo}");
            }
        }
    }
}
