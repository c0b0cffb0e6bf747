//! The light list every estimator samples from, and its power-proportional alias table.
//!
//! Source pdf (docs/ESTIMATORS.md, "Estimators"): p(y) = pmf(light) * (1/area for an emissive
//! triangle, 1 for a punctual light), pmf proportional to the emitted power below. The
//! estimators' target is luminance, so every power is the luminance
//! Y = 0.2126 R + 0.7152 G + 0.0722 B of the emitted RGB power:
//! - emissive triangle (one-sided Lambertian emitter of radiance Le):
//!   `pi * area * Y(mean Le over the triangle)`;
//! - point light of radiant intensity I: `4 pi Y(I)`;
//! - spot light: `2 pi (1 - (cos_inner + cos_outer) / 2) Y(I)`, the solid angle of a cone
//!   halfway between the inner and the outer cone (the falloff is smooth between the two);
//! - directional light of irradiance E: `pi r^2 Y(E)`, the power through the disc of the
//!   scene's bounding sphere (radius r), i.e. what can reach the scene;
//! - environment map of radiance L: `pi r^2` x the integral of Y(L) over the sphere, the
//!   same for a continuum of directional lights
//!   ([`Environment::power`](crate::environment::Environment::power)).
//!
//! The pmf only has to be positive wherever a light emits (that is what keeps the estimators
//! unbiased); its proportionality to power is an efficiency choice. A light with zero power is
//! still listed but gets pmf 0 and is never sampled.

use glam::{Vec2, Vec3, Vec4};
use restir_math::AliasTable;

use crate::scene::{PunctualKind, Scene, Texture, Triangle};

pub use crate::color::luminance;

/// One entry of the light list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightSource {
    /// An emissive triangle: index into [`Scene::triangles`].
    Triangle { triangle: u32 },
    /// Index into [`Scene::punctual_lights`].
    Punctual { index: u32 },
    /// [`Scene::environment`] (the last entry, when the scene has one).
    Environment,
}

/// All lights of a scene (emissive triangles in triangle order, then punctual lights in
/// scene order), their power, and the alias table over that power.
#[derive(Clone, Debug, PartialEq)]
pub struct LightTable {
    pub sources: Vec<LightSource>,
    /// Emitted luminance power of each source (finite, >= 0), same order as `sources`.
    pub power: Vec<f64>,
    /// The alias table over `power`; `None` when there are no lights or none has positive
    /// power (nothing can be sampled: the image is what the camera sees of emitters, if any).
    pub alias: Option<AliasTable>,
}

/// Number of stratified barycentric points at which an emissive texture is averaged.
pub const TEXTURE_MEAN_SAMPLES: usize = 16;

/// How much of "the brightest texel over the whole triangle" a textured emitter keeps as its
/// minimum power. The 16-point mean can miss a small bright spot of an emissive texture and
/// come out 0 for a triangle that does emit; a pmf of 0 there would bias every estimator, so
/// such a triangle keeps this small positive fraction of an upper bound instead.
pub const TEXTURED_POWER_FLOOR: f32 = 1.0 / 1024.0;

impl LightTable {
    /// Lists every triangle whose material has non-zero emission, then every punctual light,
    /// and builds the alias table over their power (formulas in the module docs).
    ///
    /// Linear in the scene's size: the one per-texture scan ([`brightest_luminance`]) is made
    /// once per emissive texture, not once per triangle.
    pub fn build(scene: &Scene) -> LightTable {
        Self::build_with(scene, brightest_luminance)
    }

    /// [`LightTable::build`] with the per-texture scan given: `brightest` is called at most
    /// once per texture of `scene.textures`, the first time an emissive triangle uses it, and
    /// its result is reused for every other triangle under that texture.
    pub fn build_with(scene: &Scene, mut brightest: impl FnMut(&Texture) -> f32) -> LightTable {
        let mut sources = Vec::new();
        let mut power = Vec::new();
        let mut brightest_of: Vec<Option<f32>> = vec![None; scene.textures.len()];
        for (i, triangle) in scene.triangles.iter().enumerate() {
            let Some(material) = scene.materials.get(triangle.material as usize) else {
                continue;
            };
            if material.emission == Vec3::ZERO {
                continue;
            }
            let texture = material.emissive_texture.and_then(|r| {
                let t = r.texture as usize;
                let texture = scene.textures.get(t)?;
                let cached = &mut brightest_of[t];
                let max = *cached.get_or_insert_with(|| brightest(texture));
                Some((texture, max, r))
            });
            // The texture is looked up at its own UV set, transformed (KHR_texture_transform).
            let mean = match texture {
                Some((texture, max, r)) => {
                    let looked_up = Triangle {
                        uvs: triangle.texture_uvs(&r),
                        ..*triangle
                    };
                    mean_emission_bounded(&looked_up, material.emission, Some((texture, max)))
                }
                None => material.emission,
            };
            sources.push(LightSource::Triangle { triangle: i as u32 });
            power.push(sanitize(
                std::f64::consts::PI * triangle.area() as f64 * luminance(mean) as f64,
            ));
        }
        let (_, radius) = scene.bounds().bounding_sphere();
        for (i, light) in scene.punctual_lights.iter().enumerate() {
            let y = luminance(light.intensity) as f64;
            let p = match light.kind {
                PunctualKind::Point => 4.0 * std::f64::consts::PI * y,
                PunctualKind::Spot {
                    cos_inner,
                    cos_outer,
                } => {
                    let cos_mid = 0.5 * (cos_inner as f64 + cos_outer as f64);
                    2.0 * std::f64::consts::PI * (1.0 - cos_mid) * y
                }
                PunctualKind::Directional => std::f64::consts::PI * (radius as f64).powi(2) * y,
            };
            sources.push(LightSource::Punctual { index: i as u32 });
            power.push(sanitize(p));
        }
        if let Some(env) = &scene.environment {
            sources.push(LightSource::Environment);
            power.push(sanitize(env.power(radius)));
        }
        // Every weight is finite and >= 0, so the only failures are "no lights" and "all
        // zero", both of which mean there is nothing to sample.
        let alias = AliasTable::new(&power).ok();
        LightTable {
            sources,
            power,
            alias,
        }
    }

    pub fn len(&self) -> usize {
        self.sources.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sources.is_empty()
    }

    /// The probability that the light sampler picks source `i` (0 without an alias table).
    pub fn pmf(&self, i: usize) -> f32 {
        self.alias
            .as_ref()
            .and_then(|a| a.pmf.get(i).copied())
            .unwrap_or(0.0)
    }
}

fn sanitize(p: f64) -> f64 {
    if p.is_finite() && p > 0.0 {
        p
    } else {
        0.0
    }
}

/// The mean emitted radiance over a triangle, the texture looked up at `triangle.uvs` (for
/// a material's [`TextureRef`](crate::scene::TextureRef), pass the triangle with `uvs` set
/// to [`Triangle::texture_uvs`], as [`LightTable::build`] does).
///
/// Untextured: the material's emission. Textured: emission x the mean of the decoded texture
/// at the centroids of the 16 congruent sub-triangles that splitting each edge in 4 gives.
/// These points are stratified over the triangle and their average is exactly its centroid,
/// so the estimate is exact for a texture that varies linearly over the triangle. The texture
/// is sampled like the shader does: sRGB-decoded, bilinear, REPEAT wrap (the glTF default).
/// See [`TEXTURED_POWER_FLOOR`] for the lower bound that keeps emitting triangles sampleable.
///
/// This scans the whole texture for its brightest texel; for many triangles under one texture
/// use [`mean_emission_bounded`] with [`brightest_luminance`] computed once (as
/// [`LightTable::build`] does). Both give exactly the same value.
pub fn mean_emission(triangle: &Triangle, emission: Vec3, texture: Option<&Texture>) -> Vec3 {
    mean_emission_bounded(
        triangle,
        emission,
        texture.map(|t| (t, brightest_luminance(t))),
    )
}

/// [`mean_emission`] with the texture's [`brightest_luminance`] already known:
/// `texture` is (the emissive texture, the luminance of its brightest decoded texel).
pub fn mean_emission_bounded(
    triangle: &Triangle,
    emission: Vec3,
    texture: Option<(&Texture, f32)>,
) -> Vec3 {
    let Some((texture, brightest)) = texture else {
        return emission;
    };
    if texture.width == 0 || texture.height == 0 || texture.texels.is_empty() {
        return emission;
    }
    const N: usize = 4; // edge subdivisions; N * N = TEXTURE_MEAN_SAMPLES
    let mut sum = Vec3::ZERO;
    for (b1, b2) in stratified_barycentrics::<N>() {
        let uv = triangle.uvs[0] * (1.0 - b1 - b2) + triangle.uvs[1] * b1 + triangle.uvs[2] * b2;
        sum += sample_bilinear(texture, uv).truncate();
    }
    let mean = emission * sum / TEXTURE_MEAN_SAMPLES as f32;
    let floor = luminance(emission) * brightest * TEXTURED_POWER_FLOOR;
    if luminance(mean) < floor {
        // Scale the colour up to the floor's luminance (grey when the mean is black).
        let y = luminance(mean);
        if y > 0.0 {
            mean * (floor / y)
        } else {
            Vec3::splat(floor)
        }
    } else {
        mean
    }
}

/// The luminance of the brightest sRGB-decoded texel of `texture` (0 for an empty one): the
/// upper bound that [`TEXTURED_POWER_FLOOR`] scales. One pass over the texels.
pub fn brightest_luminance(texture: &Texture) -> f32 {
    texture
        .texels
        .iter()
        .map(|t| luminance(decode_texel(*t).truncate()))
        .fold(0.0f32, f32::max)
}

/// The barycentric (b1, b2) of the centroids of the N^2 sub-triangles of the subdivision of
/// the triangle with every edge cut into N equal parts (N(N+1)/2 upright, N(N-1)/2 inverted).
fn stratified_barycentrics<const N: usize>() -> Vec<(f32, f32)> {
    let n = N as f32;
    let mut points = Vec::with_capacity(N * N);
    for i in 0..N {
        for j in 0..N - i {
            // Upright sub-triangle with corners (i, j), (i+1, j), (i, j+1) in units of 1/N.
            points.push(((i as f32 + 1.0 / 3.0) / n, (j as f32 + 1.0 / 3.0) / n));
            if i + j + 1 < N {
                // Inverted one with corners (i+1, j), (i, j+1), (i+1, j+1).
                points.push(((i as f32 + 2.0 / 3.0) / n, (j as f32 + 2.0 / 3.0) / n));
            }
        }
    }
    points
}

/// The sRGB transfer function's inverse for one 8-bit code.
fn srgb_to_linear(code: u8) -> f32 {
    let c = code as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// [`srgb_to_linear`] of every code, computed once: the same values, without a `powf` per
/// channel per texel (a 4096 x 4096 emissive texture is 50 million channels).
fn srgb_table() -> &'static [f32; 256] {
    static TABLE: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|i| srgb_to_linear(i as u8)))
}

/// sRGB-encoded RGBA8 -> linear RGB (alpha linear).
pub fn decode_texel(texel: [u8; 4]) -> Vec4 {
    let table = srgb_table();
    Vec4::new(
        table[texel[0] as usize],
        table[texel[1] as usize],
        table[texel[2] as usize],
        texel[3] as f32 / 255.0,
    )
}

/// Bilinear lookup of the decoded texture at `uv` with REPEAT wrapping; texel centres at
/// (i + 0.5) / width, v = 0 at the top row (glTF's convention).
pub fn sample_bilinear(texture: &Texture, uv: Vec2) -> Vec4 {
    let (w, h) = (texture.width as i64, texture.height as i64);
    let x = uv.x * w as f32 - 0.5;
    let y = uv.y * h as f32 - 0.5;
    if !(x.is_finite() && y.is_finite()) {
        return Vec4::ZERO;
    }
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |tx: i64, ty: i64| {
        let tx = tx.rem_euclid(w) as usize;
        let ty = ty.rem_euclid(h) as usize;
        texture
            .texels
            .get(ty * w as usize + tx)
            .map_or(Vec4::ZERO, |t| decode_texel(*t))
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let top = texel(x0, y0).lerp(texel(x0 + 1, y0), fx);
    let bottom = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), fx);
    top.lerp(bottom, fy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stratified_points_are_sixteen_with_centroid_mean() {
        let points = stratified_barycentrics::<4>();
        assert_eq!(points.len(), TEXTURE_MEAN_SAMPLES);
        let (s1, s2) = points
            .iter()
            .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
        assert!((s1 / 16.0 - 1.0 / 3.0).abs() < 1e-6);
        assert!((s2 / 16.0 - 1.0 / 3.0).abs() < 1e-6);
        for &(b1, b2) in &points {
            assert!(
                b1 > 0.0 && b2 > 0.0 && b1 + b2 < 1.0,
                "({b1}, {b2}) outside"
            );
        }
        // All distinct.
        for (i, a) in points.iter().enumerate() {
            for b in &points[i + 1..] {
                assert!((a.0 - b.0).abs() + (a.1 - b.1).abs() > 1e-3);
            }
        }
    }

    #[test]
    fn srgb_decode_endpoints() {
        assert_eq!(decode_texel([0, 0, 0, 0]), Vec4::ZERO);
        assert!(
            (decode_texel([255, 255, 255, 255]) - Vec4::ONE)
                .abs()
                .max_element()
                < 1e-6
        );
        // sRGB 188 is linear 0.5029.
        assert!((decode_texel([188, 0, 0, 0]).x - 0.5029).abs() < 1e-3);
    }

    #[test]
    fn srgb_table_holds_exactly_the_transfer_function() {
        for code in 0..=255u8 {
            let direct = srgb_to_linear(code);
            assert_eq!(
                decode_texel([code, code, code, code]).truncate(),
                Vec3::splat(direct)
            );
            assert_eq!(direct.to_bits(), srgb_table()[code as usize].to_bits());
        }
    }
}
