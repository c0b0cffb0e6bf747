//! An equirectangular (latitude-longitude) environment light: radiance arriving from
//! infinitely far away in every direction, read from a `.hdr` / `.exr` map or a constant
//! colour, and the tables that importance-sample it.
//!
//! The WGSL passes copy every convention below; change one here and there together.
//!
//! # Texels
//! A map is `width` x `height` texels (W x H), texel (x, y) with x in [0, W), y in [0, H),
//! stored row-major at `y * W + x`. Row 0 is the top of the image, the +Y ("up") pole. A
//! texel is linear RGB radiance, already multiplied by the `scale` given at construction.
//! Negative components are clamped to 0 (radiance is never negative); NaN or infinite ones
//! are an error. Any size is accepted (the mapping below is defined for every W x H), though
//! an equirectangular map is normally 2:1.
//!
//! # Rotation (about +Y)
//! `rotation` (radians, given in degrees) turns the map about the world's +Y axis, right
//! handed. With c = cos(rotation), s = sin(rotation):
//! - world -> map space (rotate by -rotation): `local = (c d.x - s d.z, d.y, s d.x + c d.z)`;
//! - map space -> world (rotate by +rotation): `d = (c l.x + s l.z, l.y, -s l.x + c l.z)`.
//!
//! The map's centre (map-space -Z) is the world direction (-sin rotation, 0, -cos rotation):
//! a positive rotation moves it from -Z towards **-X** (at +90 degrees it is -X).
//!
//! # Map-space direction <-> map coordinates (s, t) in [0, 1]^2
//! - `phi = atan2(l.x, -l.z)`, `s = 0.5 + phi / (2 pi)`, wrapped into [0, 1) (1 becomes 0;
//!   see [`direction_to_map`]); `t = acos(clamp(l.y, -1, 1)) / pi`.
//! - Inverse: `theta = t pi`, `phi = (s - 0.5) 2 pi`,
//!   `l = (sin theta sin phi, cos theta, -sin theta cos phi)`.
//!
//! So the centre (s, t) = (0.5, 0.5) is -Z (where glTF's default camera looks), s = 0.75 is
//! +X, s = 0 / 1 is +Z, t = 0 is +Y. The texel of (s, t) is
//! `x = min(floor(s W), W - 1)`, `y = min(floor(t H), H - 1)`; [`Environment::radiance`] is
//! that texel's value (nearest, no filtering).
//!
//! # Sampling distribution
//! Texel (x, y) has weight `w = luminance(texel) sin(theta_y)`, with `theta_y = (y + 0.5) pi / H`
//! its row centre and `luminance = 0.2126 R + 0.7152 G + 0.0722 B`
//! ([`crate::color::luminance`]). For a black map (all weights 0) every texel gets weight 1
//! (uniform over texels) and [`Environment::power`] is 0. The GPU gets three f32 tables:
//! - `marginal_cdf`, H + 1 entries: 0 first, exactly 1 last, nondecreasing;
//!   `marginal_cdf[y + 1] - marginal_cdf[y]` is the probability of row y.
//! - `conditional_cdf`, H (W + 1) entries: row y's CDF over x at `[y (W + 1), (y + 1) (W + 1))`,
//!   same shape (a row of zero weight gets the uniform CDF x / W).
//! - `texel_probability`, W H entries: `(marginal_cdf[y+1] - marginal_cdf[y]) *
//!   (cond_y[x+1] - cond_y[x])`, computed in f32 from the stored CDFs, so that the pdf the GPU
//!   evaluates is exactly the one its sampling follows.
//!
//! CDFs are accumulated in f64 and rounded to f32. A texel whose probability rounds to 0 (in
//! a row or map where it is less than ~1e-7 of the total) is never sampled and has pdf 0.
//!
//! # Sampling from (u, v) in [0, 1)^2 ([`Environment::sample`])
//! `(y, fy) = cdf_lookup(marginal_cdf, u)`, `(x, fx) = cdf_lookup(cond_y, v)` (see
//! [`cdf_lookup`] for the exact loop), `s = (x + fx) / W`, `t = (y + fy) / H`, the direction
//! from (s, t) as above, rotated to world. Its solid-angle pdf is
//! `texel_probability[y W + x] * W * H / (2 pi^2 sin(theta))`, theta = t pi of that very point
//! (the (s, t) density `p W H` divided by the Jacobian `d omega = 2 pi^2 sin theta ds dt`);
//! no sample when `sin(theta) <= 0` or the texel probability is 0. [`Environment::pdf`] is the
//! same formula for the texel of a given direction.
//!
//! # Power
//! [`Environment::power`]`(r) = pi r^2 * integral over the sphere of Y(L(w)) dw`, the
//! integral taken per row centre: `sum of Y(texel) (2 pi^2 / (W H)) sin(theta_y)`. It is the
//! power of a continuum of directional lights through the disc of the scene's bounding sphere,
//! as `lights.rs` gives a directional light of irradiance E the power `pi r^2 Y(E)`.

use std::f32::consts::PI;
use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::color::luminance;

#[cfg(test)]
mod tests;

/// Size of the map [`Environment::constant`] builds (the per-row sin(theta) weighting makes
/// its sampling nearly uniform on the sphere).
pub const CONSTANT_WIDTH: u32 = 64;
/// See [`CONSTANT_WIDTH`].
pub const CONSTANT_HEIGHT: u32 = 32;

/// Steps of the binary search in [`cdf_lookup`]: enough for any table of < 2^32 entries.
pub const CDF_SEARCH_STEPS: u32 = 32;

/// The largest f32 below 1 (0x1.fffffep-1 = 0.99999994): fractions are clamped to it.
pub const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// 2 pi^2: d omega = 2 pi^2 sin(theta) ds dt.
pub const TWO_PI_SQUARED: f32 = 2.0 * PI * PI;

/// Why an environment map could not be used; each message says what to do.
#[derive(Debug, thiserror::Error)]
pub enum EnvironmentError {
    #[error("environment map {path} not found: check the path (a .hdr or .exr file)")]
    NotFound { path: PathBuf },

    #[error("cannot read environment map {path}: {error}. Check that it is a readable file")]
    Read {
        path: PathBuf,
        error: std::io::Error,
    },

    #[error(
        "environment map {path} has an unsupported extension: it must be .hdr or .exr, an \
         equirectangular (latitude-longitude) map, width 2x height. Convert it to one of those"
    )]
    UnsupportedExtension { path: PathBuf },

    #[error(
        "cannot decode environment map {path}: {message}. The file is truncated or not a \
         valid Radiance .hdr / OpenEXR .exr image; re-export it"
    )]
    Decode { path: PathBuf, message: String },

    #[error("environment map {path}: {error}")]
    InFile {
        path: PathBuf,
        error: Box<EnvironmentError>,
    },

    #[error(
        "the environment map is {width} x {height} texels: it needs at least 1 x 1 (an \
         equirectangular map is normally twice as wide as high)"
    )]
    Empty { width: u32, height: u32 },

    #[error(
        "the environment map is {width} x {height} but has {count} texels: pass width * \
         height texels, row 0 first"
    )]
    TexelCount {
        width: u32,
        height: u32,
        count: usize,
    },

    #[error(
        "texel ({x}, {y}) of the environment map is {value} (NaN or infinite): radiance must \
         be finite; fix or clamp that pixel in the map"
    )]
    NonFinite { x: u32, y: u32, value: Vec3 },

    #[error(
        "texel ({x}, {y}) of the environment map times the scale {scale} overflows to \
         infinity: use a smaller scale or a map with smaller values"
    )]
    Overflow { x: u32, y: u32, scale: f32 },

    #[error("the environment scale {scale} is invalid: it must be a finite number >= 0")]
    Scale { scale: f32 },

    #[error("the environment rotation {degrees} degrees is invalid: it must be a finite number")]
    Rotation { degrees: f32 },
}

/// An equirectangular environment light and its sampling tables (module docs: conventions).
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// W, texels per row (>= 1).
    pub width: u32,
    /// H, rows (>= 1); row 0 is +Y.
    pub height: u32,
    /// W * H linear RGB radiances, row-major, scaled, every component finite and >= 0.
    pub texels: Vec<Vec3>,
    /// Rotation about +Y in radians (a positive one moves the map's centre from -Z to -X).
    pub rotation: f32,
    /// H + 1 entries: 0, ..., 1 (the row CDF).
    pub marginal_cdf: Vec<f32>,
    /// H * (W + 1) entries: per row, 0, ..., 1 (the CDF over x within the row).
    pub conditional_cdf: Vec<f32>,
    /// W * H entries: the probability of each texel, from the stored f32 CDFs.
    pub texel_probability: Vec<f32>,
    /// sum of Y(texel) (2 pi^2 / (W H)) sin(theta_y): the integral of luminance over the sphere.
    luminance_integral: f64,
}

/// The supported file formats, by lowercase extension.
fn format_of(path: &Path) -> Option<image::ImageFormat> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "hdr" => Some(image::ImageFormat::Hdr),
        "exr" => Some(image::ImageFormat::OpenExr),
        _ => None,
    }
}

/// sin of row y's centre angle, theta_y = (y + 0.5) pi / H.
fn row_sin_theta(y: usize, height: usize) -> f64 {
    ((y as f64 + 0.5) * std::f64::consts::PI / height as f64).sin()
}

/// The f32 CDF (n + 1 entries, 0 first, exactly 1 last) of `weights` (n >= 1 entries, each
/// >= 0), accumulated in f64; uniform (i / n) when they sum to 0.
fn cdf_from_weights(weights: &[f64]) -> Vec<f32> {
    let n = weights.len();
    let mut running = Vec::with_capacity(n + 1);
    let mut sum = 0.0f64;
    running.push(0.0);
    for &w in weights {
        sum += w;
        running.push(sum);
    }
    let mut cdf: Vec<f32> = if sum > 0.0 {
        // running[i] <= sum, so every ratio is <= 1 and the sequence stays nondecreasing.
        running.iter().map(|&r| (r / sum) as f32).collect()
    } else {
        (0..=n).map(|i| (i as f64 / n as f64) as f32).collect()
    };
    cdf[0] = 0.0;
    cdf[n] = 1.0;
    cdf
}

/// Finds the interval of a CDF `cdf` (n + 1 >= 2 entries, nondecreasing, 0 first, 1 last)
/// that `u` in [0, 1) falls in: returns `(i, f)` with `cdf[i] <= u < cdf[i + 1]` and
/// `f = (u - cdf[i]) / (cdf[i + 1] - cdf[i])` clamped to [0, [`ONE_MINUS_EPSILON`]]. Intervals
/// of zero width are never chosen for u < 1 (for u >= 1 the last interval, n - 1, is
/// returned, with f = 0 if it is empty).
///
/// `i` is the number of entries of `cdf[1..=n]` that are <= u, clamped to n - 1, found by
/// this loop, which the WGSL port copies as it is (`cdf` there is a slice of a storage array
/// starting at `base`):
///
/// ```text
/// var first = 0u;               // entries of cdf[1..=n] known to be <= u
/// var len = n;                  // entries cdf[1 + first .. 1 + first + len) still unknown
/// for (var step = 0u; step < 32u; step++) {   // CDF_SEARCH_STEPS
///     if (len == 0u) { break; }
///     let half = len / 2u;
///     if (cdf[1u + first + half] <= u) {
///         first = first + half + 1u;
///         len = len - half - 1u;
///     } else {
///         len = half;
///     }
/// }
/// let i = min(first, n - 1u);
/// let width = cdf[i + 1u] - cdf[i];
/// var f = 0.0;
/// if (width > 0.0) { f = clamp((u - cdf[i]) / width, 0.0, 0.99999994); }
/// ```
///
/// Each step at least halves `len`, so 32 steps finish any n < 2^32. A `cdf` of fewer than
/// 2 entries returns (0, 0).
pub fn cdf_lookup(cdf: &[f32], u: f32) -> (usize, f32) {
    if cdf.len() < 2 {
        return (0, 0.0);
    }
    let n = cdf.len() - 1;
    let mut first = 0usize;
    let mut len = n;
    for _ in 0..CDF_SEARCH_STEPS {
        if len == 0 {
            break;
        }
        let half = len / 2;
        if cdf[1 + first + half] <= u {
            first += half + 1;
            len -= half + 1;
        } else {
            len = half;
        }
    }
    let i = first.min(n - 1);
    let width = cdf[i + 1] - cdf[i];
    let mut f = 0.0;
    if width > 0.0 {
        f = ((u - cdf[i]) / width).clamp(0.0, ONE_MINUS_EPSILON);
    }
    (i, f)
}

/// Map-space direction (unit length) -> map coordinates (s, t): `phi = atan2(l.x, -l.z)`,
/// `s = 0.5 + phi / (2 pi)` wrapped into [0, 1) (`if s >= 1 { s -= 1 }`, `if s < 0 { s += 1 }`,
/// then `s = min(s, ONE_MINUS_EPSILON)`), `t = acos(clamp(l.y, -1, 1)) / pi`.
pub fn direction_to_map(local: Vec3) -> (f32, f32) {
    let phi = local.x.atan2(-local.z);
    let mut s = 0.5 + phi * (0.5 / PI);
    if s >= 1.0 {
        s -= 1.0;
    }
    if s < 0.0 {
        s += 1.0;
    }
    s = s.min(ONE_MINUS_EPSILON);
    let t = local.y.clamp(-1.0, 1.0).acos() / PI;
    (s, t)
}

/// Map coordinates (s, t) -> map-space unit direction:
/// `(sin theta sin phi, cos theta, -sin theta cos phi)`, theta = t pi, phi = (s - 0.5) 2 pi.
pub fn map_to_direction(s: f32, t: f32) -> Vec3 {
    let theta = t * PI;
    let phi = (s - 0.5) * (2.0 * PI);
    let (sin_theta, cos_theta) = theta.sin_cos();
    let (sin_phi, cos_phi) = phi.sin_cos();
    Vec3::new(sin_theta * sin_phi, cos_theta, -sin_theta * cos_phi)
}

/// The texel (x, y) of map coordinates (s, t) in a W x H map:
/// `(min(floor(s W), W - 1), min(floor(t H), H - 1))` (negative or NaN give 0).
pub fn texel_of(s: f32, t: f32, width: u32, height: u32) -> (u32, u32) {
    let x = ((s * width as f32) as u32).min(width.saturating_sub(1));
    let y = ((t * height as f32) as u32).min(height.saturating_sub(1));
    (x, y)
}

impl Environment {
    /// Reads a `.hdr` (Radiance RGBE) or `.exr` (OpenEXR) equirectangular map (extension
    /// case-insensitive) as linear RGB, times `scale`, rotated by `rotation_degrees` about +Y.
    pub fn load(
        path: &Path,
        scale: f32,
        rotation_degrees: f32,
    ) -> Result<Environment, EnvironmentError> {
        let Some(format) = format_of(path) else {
            return Err(EnvironmentError::UnsupportedExtension {
                path: path.to_path_buf(),
            });
        };
        let read = |error: std::io::Error| EnvironmentError::Read {
            path: path.to_path_buf(),
            error,
        };
        match std::fs::metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(EnvironmentError::NotFound {
                    path: path.to_path_buf(),
                })
            }
            Err(e) => return Err(read(e)),
            Ok(meta) if !meta.is_file() => {
                return Err(read(std::io::Error::other("it is not a regular file")))
            }
            Ok(_) => {}
        }
        let mut reader = image::ImageReader::open(path).map_err(read)?;
        reader.set_format(format);
        let image = reader.decode().map_err(|e| EnvironmentError::Decode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let rgb = image.into_rgb32f();
        let (width, height) = rgb.dimensions();
        let texels = rgb.pixels().map(|p| Vec3::from_array(p.0)).collect();
        Self::from_texels(width, height, texels, scale, rotation_degrees).map_err(|error| {
            EnvironmentError::InFile {
                path: path.to_path_buf(),
                error: Box::new(error),
            }
        })
    }

    /// A constant map of radiance `rgb * scale`: 64 x 32 texels ([`CONSTANT_WIDTH`] x
    /// [`CONSTANT_HEIGHT`]), no rotation. Infallible for input already validated (see
    /// [`Environment::try_constant`]): a negative component is clamped to 0 and anything
    /// `try_constant` rejects (NaN, infinity, a negative scale, an overflow) gives 0 radiance.
    pub fn constant(rgb: Vec3, scale: f32) -> Environment {
        let value = rgb.max(Vec3::ZERO) * scale;
        let valid = scale.is_finite() && scale >= 0.0 && value.is_finite();
        let value = if valid && luminance(value).is_finite() {
            value
        } else {
            Vec3::ZERO
        };
        let count = (CONSTANT_WIDTH * CONSTANT_HEIGHT) as usize;
        Self::build(CONSTANT_WIDTH, CONSTANT_HEIGHT, vec![value; count], 0.0)
    }

    /// [`Environment::constant`] with the checks of [`Environment::from_texels`]: an error for
    /// a NaN or infinite `rgb`, a negative or non-finite scale, or an overflowing product.
    pub fn try_constant(rgb: Vec3, scale: f32) -> Result<Environment, EnvironmentError> {
        let count = (CONSTANT_WIDTH * CONSTANT_HEIGHT) as usize;
        Self::from_texels(
            CONSTANT_WIDTH,
            CONSTANT_HEIGHT,
            vec![rgb; count],
            scale,
            0.0,
        )
    }

    /// The common constructor: `texels` (W * H, row 0 = +Y first) times `scale` (finite,
    /// >= 0), rotated by `rotation_degrees` (finite) about +Y. Negative components become 0.
    pub fn from_texels(
        width: u32,
        height: u32,
        texels: Vec<Vec3>,
        scale: f32,
        rotation_degrees: f32,
    ) -> Result<Environment, EnvironmentError> {
        if width == 0 || height == 0 {
            return Err(EnvironmentError::Empty { width, height });
        }
        if (width as usize).checked_mul(height as usize) != Some(texels.len()) {
            return Err(EnvironmentError::TexelCount {
                width,
                height,
                count: texels.len(),
            });
        }
        if !scale.is_finite() || scale < 0.0 {
            return Err(EnvironmentError::Scale { scale });
        }
        if !rotation_degrees.is_finite() {
            return Err(EnvironmentError::Rotation {
                degrees: rotation_degrees,
            });
        }
        let mut scaled = Vec::with_capacity(texels.len());
        for (i, &value) in texels.iter().enumerate() {
            let (x, y) = ((i % width as usize) as u32, (i / width as usize) as u32);
            if !value.is_finite() {
                return Err(EnvironmentError::NonFinite { x, y, value });
            }
            let v = value.max(Vec3::ZERO) * scale;
            if !v.is_finite() || !luminance(v).is_finite() {
                return Err(EnvironmentError::Overflow { x, y, scale });
            }
            scaled.push(v);
        }
        Ok(Self::build(
            width,
            height,
            scaled,
            rotation_degrees.to_radians(),
        ))
    }

    /// The tables of valid texels (finite, >= 0, W * H of them, W, H >= 1).
    fn build(width: u32, height: u32, texels: Vec<Vec3>, rotation: f32) -> Environment {
        let (w, h) = (width as usize, height as usize);
        let mut weights = vec![0.0f64; w * h];
        let mut total = 0.0f64;
        for y in 0..h {
            let sin_theta = row_sin_theta(y, h);
            for x in 0..w {
                let weight = luminance(texels[y * w + x]) as f64 * sin_theta;
                weights[y * w + x] = weight;
                total += weight;
            }
        }
        let luminance_integral = total * 2.0 * std::f64::consts::PI.powi(2) / (w * h) as f64;
        if total <= 0.0 {
            weights.fill(1.0);
        }
        let row_weights: Vec<f64> = weights.chunks(w).map(|row| row.iter().sum()).collect();
        let marginal_cdf = cdf_from_weights(&row_weights);
        let mut conditional_cdf = Vec::with_capacity(h * (w + 1));
        for row in weights.chunks(w) {
            conditional_cdf.extend(cdf_from_weights(row));
        }
        let mut texel_probability = Vec::with_capacity(w * h);
        for y in 0..h {
            let row_p = marginal_cdf[y + 1] - marginal_cdf[y];
            let cond = &conditional_cdf[y * (w + 1)..(y + 1) * (w + 1)];
            for x in 0..w {
                texel_probability.push(row_p * (cond[x + 1] - cond[x]));
            }
        }
        Environment {
            width,
            height,
            texels,
            rotation,
            marginal_cdf,
            conditional_cdf,
            texel_probability,
            luminance_integral,
        }
    }

    /// World direction -> map space (rotation by -rotation about +Y):
    /// `(c d.x - s d.z, d.y, s d.x + c d.z)`.
    pub fn to_map(&self, world: Vec3) -> Vec3 {
        let (s, c) = self.rotation.sin_cos();
        Vec3::new(
            c * world.x - s * world.z,
            world.y,
            s * world.x + c * world.z,
        )
    }

    /// Map space -> world direction (rotation by +rotation about +Y), the inverse of
    /// [`Environment::to_map`]: `(c l.x + s l.z, l.y, -s l.x + c l.z)`.
    pub fn to_world(&self, local: Vec3) -> Vec3 {
        let (s, c) = self.rotation.sin_cos();
        Vec3::new(
            c * local.x + s * local.z,
            local.y,
            -s * local.x + c * local.z,
        )
    }

    /// The (s, t) and texel (x, y) of a unit world direction.
    fn locate(&self, world_dir: Vec3) -> (f32, f32, usize, usize) {
        let (s, t) = direction_to_map(self.to_map(world_dir));
        let (x, y) = texel_of(s, t, self.width, self.height);
        (s, t, x as usize, y as usize)
    }

    /// The texel (x, y) a unit world direction looks up.
    pub fn texel_of_direction(&self, world_dir: Vec3) -> (u32, u32) {
        let (_, _, x, y) = self.locate(world_dir);
        (x as u32, y as u32)
    }

    /// Radiance arriving from unit world direction `world_dir` (nearest texel).
    pub fn radiance(&self, world_dir: Vec3) -> Vec3 {
        let (_, _, x, y) = self.locate(world_dir);
        self.texels[y * self.width as usize + x]
    }

    /// The conditional CDF of row y (W + 1 entries).
    pub fn row_cdf(&self, y: usize) -> &[f32] {
        let w1 = self.width as usize + 1;
        &self.conditional_cdf[y * w1..(y + 1) * w1]
    }

    /// The solid-angle pdf of texel probability `p` at map coordinate t (0 at the poles).
    fn solid_angle_pdf(&self, p: f32, t: f32) -> f32 {
        let sin_theta = (t * PI).sin();
        if sin_theta.is_nan() || sin_theta <= 0.0 || p.is_nan() || p <= 0.0 {
            return 0.0;
        }
        p * self.width as f32 * self.height as f32 / (TWO_PI_SQUARED * sin_theta)
    }

    /// A direction from two uniforms (u, v) in [0, 1) and its solid-angle pdf; `None` where
    /// the pdf would be 0 (sin(theta) <= 0 or a texel of probability 0) or u, v is NaN.
    pub fn sample(&self, u: f32, v: f32) -> Option<(Vec3, f32)> {
        if u.is_nan() || v.is_nan() {
            return None;
        }
        let (w, h) = (self.width as usize, self.height as usize);
        let (y, fy) = cdf_lookup(&self.marginal_cdf, u);
        let (x, fx) = cdf_lookup(self.row_cdf(y), v);
        let s = (x as f32 + fx) / w as f32;
        let t = (y as f32 + fy) / h as f32;
        let pdf = self.solid_angle_pdf(self.texel_probability[y * w + x], t);
        if pdf <= 0.0 {
            return None;
        }
        Some((self.to_world(map_to_direction(s, t)), pdf))
    }

    /// The solid-angle pdf with which [`Environment::sample`] produces unit `world_dir`:
    /// `texel_probability * W * H / (2 pi^2 sin theta)` of its texel (0 where sin theta <= 0).
    pub fn pdf(&self, world_dir: Vec3) -> f32 {
        let (_, t, x, y) = self.locate(world_dir);
        self.solid_angle_pdf(self.texel_probability[y * self.width as usize + x], t)
    }

    /// The (u, v) that [`Environment::sample`] maps to unit `world_dir`:
    /// `u = cdf[y] + fy (cdf[y+1] - cdf[y])`, fy = t H - y, and v likewise within row y.
    pub fn sample_coordinates(&self, world_dir: Vec3) -> (f32, f32) {
        let (s, t, x, y) = self.locate(world_dir);
        let fy = (t * self.height as f32 - y as f32).clamp(0.0, 1.0);
        let fx = (s * self.width as f32 - x as f32).clamp(0.0, 1.0);
        let m = &self.marginal_cdf;
        let c = self.row_cdf(y);
        let u = m[y] + fy * (m[y + 1] - m[y]);
        let v = c[x] + fx * (c[x + 1] - c[x]);
        (u, v)
    }

    /// `pi r^2 * integral of Y(L(w)) dw` (per-row-centre quadrature, module docs): the power a
    /// continuum of directional lights sends through the disc of a bounding sphere of radius
    /// `scene_radius`, as for a directional light in `lights.rs`.
    pub fn power(&self, scene_radius: f32) -> f64 {
        std::f64::consts::PI * (scene_radius as f64).powi(2) * self.luminance_integral
    }

    /// The solid-angle-weighted mean radiance over the sphere (per row centre:
    /// `sum of texel sin(theta_y) / sum of sin(theta_y)`); `rgb * scale` for a constant map.
    pub fn mean_radiance(&self) -> Vec3 {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut sum = [0.0f64; 3];
        let mut weight = 0.0f64;
        for y in 0..h {
            let sin_theta = row_sin_theta(y, h);
            for texel in &self.texels[y * w..(y + 1) * w] {
                for (acc, c) in sum.iter_mut().zip(texel.to_array()) {
                    *acc += c as f64 * sin_theta;
                }
                weight += sin_theta;
            }
        }
        Vec3::new(
            (sum[0] / weight) as f32,
            (sum[1] / weight) as f32,
            (sum[2] / weight) as f32,
        )
    }
}
