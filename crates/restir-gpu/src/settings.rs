//! What a render is asked to do: the image, the iterations and the estimator with its own
//! parameters. Every default is defined here, once; the CLI's defaults are these.

use std::time::Duration;

use restir_math::gris::BiasMode;
use serde::Serialize;

use crate::{
    constants::{DEFAULT_RR_START, MAX_NEIGHBORS, MAX_PATH_DEPTH},
    tiles::Region,
};

/// Most spatial reuse passes per iteration.
pub const MAX_SPATIAL_PASSES: u32 = 32;

/// RIS candidates per pixel (M) of `ris` unless set; restir's default is
/// [`DEFAULT_RESTIR_CANDIDATES`] (both chosen by equal-time measurement, docs/MEASUREMENTS.md).
pub const DEFAULT_CANDIDATES: u32 = 8;
/// restir's light candidates per pixel unless set: with one BSDF candidate beside them, 1.06x
/// and 1.33x lower relMSE at equal time than 8 without on the tuning cities, 1.19x higher on
/// the stage (docs/MEASUREMENTS.md, "Equal time against Mitsuba 3").
pub const DEFAULT_RESTIR_CANDIDATES: u32 = 16;

/// The estimator and its parameters (docs/ESTIMATORS.md, "Estimators").
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "name", rename_all = "lowercase")]
pub enum Method {
    /// One power-sampled light sample per pixel per iteration.
    Nee,
    /// Initial RIS over `candidates` light samples + visibility, no reuse.
    Ris { candidates: u32 },
    /// RIS + reuse across iterations and spatial reuse.
    Restir(RestirSettings),
}

impl Default for Method {
    fn default() -> Self {
        Method::Restir(RestirSettings::default())
    }
}

impl Method {
    /// `ris` with the default candidate count.
    pub fn ris() -> Self {
        Method::Ris {
            candidates: DEFAULT_CANDIDATES,
        }
    }

    /// `restir` with every default.
    pub fn restir() -> Self {
        Method::Restir(RestirSettings::default())
    }

    pub fn name(&self) -> &'static str {
        match self {
            Method::Nee => "nee",
            Method::Ris { .. } => "ris",
            Method::Restir(_) => "restir",
        }
    }

    /// The RIS candidate count, where the method draws candidates.
    pub fn candidates(&self) -> Option<u32> {
        match self {
            Method::Nee => None,
            Method::Ris { candidates } => Some(*candidates),
            Method::Restir(r) => Some(r.candidates),
        }
    }

    pub fn restir_settings(&self) -> Option<&RestirSettings> {
        match self {
            Method::Restir(r) => Some(r),
            _ => None,
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    /// The method named `s` with its default parameters.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "nee" => Ok(Method::Nee),
            "ris" => Ok(Method::ris()),
            "restir" => Ok(Method::restir()),
            _ => Err(format!("unknown method `{s}`: expected nee, ris or restir")),
        }
    }
}

/// The parameters only `restir` has.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RestirSettings {
    /// RIS candidates per pixel (M).
    pub candidates: u32,
    /// BSDF-sampled candidates per pixel beside the light candidates, combined by MIS (one
    /// closest-hit ray each).
    pub bsdf_candidates: u32,
    /// Draw the light candidates from presampled light tiles (one tile per 8 x 8 block).
    pub light_tiles: bool,
    pub spatial_passes: u32,
    /// Neighbours per reuse pass, at most [`MAX_NEIGHBORS`].
    pub neighbors: u32,
    /// Neighbourhood radius in pixels.
    pub radius: f32,
    pub bias: BiasMode,
    /// Reuse the previous iteration's final reservoirs.
    pub reuse_iterations: bool,
    /// Cap of the previous iteration's confidence (the M of the reused history reservoirs
    /// together), in multiples of `candidates`.
    pub m_cap: f32,
    /// How the final reservoirs are shaded.
    pub shading: Shading,
    /// Where visibility enters: the resampling (targets and weights) or only the shading.
    pub visibility: Visibility,
    /// Test only: a planted bias, for showing that the unbiasedness tests catch one.
    #[cfg(feature = "testing")]
    #[serde(skip)]
    pub planted: PlantedBias,
}

impl RestirSettings {
    /// Whether `Shading::Inputs` applies: every input's MIS weight must be known (not so
    /// after a post-selection weight) and sum to one (not in the biased mode `none`). With
    /// visibility in the reuse, the inputs' V is known; with visibility only in the shading,
    /// the last reuse pass traces V_q for each input instead (K rays, none in the weights).
    pub fn shades_inputs(&self) -> bool {
        self.bias != BiasMode::None && self.bias != BiasMode::PostMis
    }
}

/// The defaults are the unbiased configuration with the lowest relMSE at equal time (2 s,
/// 256 x 256, lavapipe on 2 cores) over the bundled many-light scenes, the stage and the
/// city, from the search in docs/MEASUREMENTS.md ("Equal time, and how the defaults were
/// chosen"): 8 candidates, one spatial pass of 4 neighbours, pairwise MIS, no reuse across
/// iterations, visibility only in the shading of the selected sample, light candidates from
/// presampled light tiles (which halve initial_ris's cost on lavapipe). On a CPU rasteriser a
/// shadow ray costs about a third of a frame of nee, so the modes that trace rays in the
/// reuse lose there.
impl Default for RestirSettings {
    fn default() -> Self {
        Self {
            candidates: DEFAULT_RESTIR_CANDIDATES,
            bsdf_candidates: 1,
            light_tiles: true,
            spatial_passes: 1,
            neighbors: 4,
            radius: 30.0,
            bias: BiasMode::Pairwise,
            reuse_iterations: false,
            m_cap: 20.0,
            shading: Shading::Selected,
            visibility: Visibility::Shade,
            #[cfg(feature = "testing")]
            planted: PlantedBias::default(),
        }
    }
}

/// How `restir` turns its final reservoir into a pixel estimate (docs/ESTIMATORS.md, "Shading").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Shading {
    /// The last reuse pass's estimate averaged over its selection, sum_i m_i(X_i) W_i f(X_i)
    /// V(X_i): the expectation of `Selected` given the inputs, at no extra ray. The biased
    /// mode `none`, whose target has no visibility, always shades `Selected`.
    #[default]
    Inputs,
    /// f(Y) V(Y) W of the one selected sample Y (Bitterli et al. 2020).
    Selected,
}

impl Shading {
    pub fn name(self) -> &'static str {
        match self {
            Shading::Inputs => "inputs",
            Shading::Selected => "selected",
        }
    }
}

impl std::str::FromStr for Shading {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "inputs" => Ok(Shading::Inputs),
            "selected" => Ok(Shading::Selected),
            _ => Err(format!(
                "unknown shading `{s}`: expected inputs or selected"
            )),
        }
    }
}

/// Where `restir` accounts for visibility (docs/ESTIMATORS.md, "Bias-correction modes").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Visibility {
    /// A shadow ray for each pixel's initial sample (occluded: W = 0), and V in every target
    /// and MIS weight of the unbiased modes: the reuse concentrates on visible lights.
    #[default]
    Reuse,
    /// No visibility in any target or weight (no sample is discarded for being occluded), and
    /// one shadow ray when shading the selected sample: the reuse traces no ray at all. The
    /// reservoirs then estimate the unshadowed integrand, which includes the shadowed one.
    Shade,
}

impl Visibility {
    pub fn name(self) -> &'static str {
        match self {
            Visibility::Reuse => "reuse",
            Visibility::Shade => "shade",
        }
    }
}

impl std::str::FromStr for Visibility {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "reuse" => Ok(Visibility::Reuse),
            "shade" => Ok(Visibility::Shade),
            _ => Err(format!("unknown visibility `{s}`: expected reuse or shade")),
        }
    }
}

/// Test-only switches that plant a known bias, so that the unbiasedness tests can show they
/// would catch one.
#[cfg(feature = "testing")]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlantedBias {
    /// MIS weights replaced by M_i / sum M (whatever the bias mode).
    pub uniform_weights: bool,
    /// p_hat_j in the MIS weights evaluated without visibility.
    pub no_weight_visibility: bool,
    /// With visibility only in the shading, the canonical sample taken as visible when
    /// shading the inputs.
    pub canonical_visible: bool,
    /// Tiles without an apron: the spatial reuse of a pixel at a tile border loses the
    /// neighbours across it.
    pub no_apron: bool,
    /// Temporal reuse without the depth and normal test: a disoccluded pixel reuses the
    /// history of the surface that hid it.
    pub no_temporal_rejection: bool,
    /// Temporal reuse that back-projects with this frame's camera instead of the previous
    /// frame's (a wrong matrix).
    pub static_reprojection: bool,
    /// The history's MIS weights evaluated on this frame's surfaces at the back-projected
    /// pixels instead of the previous frame's.
    pub temporal_current_surfaces: bool,
    /// With block light tiles, the BSDF candidates' light pdf in the MIS weights from the
    /// pixel's own light BVH pmf instead of the block's mixture that drew the tile.
    pub block_tiles_pixel_pmf: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Iterations (samples per pixel); the maximum when `time_budget` is set.
    pub spp: u32,
    pub seed: u32,
    pub method: Method,
    /// Render iterations within this much wall time: each iteration is started only if, at
    /// the pace of those before it, it ends within the budget (the first always runs).
    #[serde(rename = "time_budget_s", serialize_with = "seconds")]
    pub time_budget: Option<Duration>,
    /// Camera rays through the pixel centres instead of uniformly over the pixel (a point-
    /// sampled image without the box filter's noise at edges: for measuring light transport).
    pub pixel_centers: bool,
    /// The part of the `width` x `height` image to render (None: all of it). Pixels keep
    /// their full-image coordinates, camera and random sequences.
    pub region: Option<Region>,
    /// The most pixels a tile's buffers may hold (None: as many as the device's limits
    /// allow). Smaller tiles need less GPU memory.
    pub max_tile_pixels: Option<u64>,
    /// Scattering vertices of a path: 1 is direct light only; N >= 2 follows N - 1 bounces
    /// after the first hit, whose direct light stays the method's (docs/ESTIMATORS.md, "Paths").
    pub max_depth: u32,
    /// The first path vertex (the camera's hit is vertex 1) at which Russian roulette may end
    /// a path.
    pub rr_start: u32,
    /// Which halves of next-event estimation `nee`'s pixels and the path tracer's vertices
    /// take: the light sample, the BSDF sample, or both combined by MIS.
    pub nee_strategy: NeeStrategy,
    /// How lights are picked for a shading point: by power alone, or from the light BVH for
    /// the point (nee's light sample, RIS and ReSTIR candidates, the path tracer's NEE, and
    /// the light pdf in the MIS weights of BSDF samples).
    pub light_sampler: LightSampler,
    /// The animation frame this render is (0 for a still image): mixed into every random
    /// sequence, so that the frames of a sequence are independent. With `temporal`, frame 0
    /// starts a sequence (it reuses no history of an earlier render) and a later frame goes
    /// on from the previous render's history.
    pub frame: u32,
    /// Reuse across frames (restir): the first iteration reuses the previous `render`
    /// call's final reservoirs, back-projected into this render's camera, with the previous
    /// frame's surfaces in their MIS weights (docs/ESTIMATORS.md, "Reuse across frames"); the
    /// later iterations reuse across iterations.
    /// The first render of a renderer, or one after a change of size, has no history.
    pub temporal: bool,
    /// Test only: Russian roulette without dividing by the survival probability.
    #[cfg(feature = "testing")]
    #[serde(skip)]
    pub planted_rr_bias: bool,
    /// Test only: shadow rays that end a fraction of the distance short of the unmoved light
    /// point (the self-occlusion bug near emitters far from the origin).
    #[cfg(feature = "testing")]
    #[serde(skip)]
    pub planted_short_shadow_rays: bool,
}

/// How a shading point picks a light (docs/ESTIMATORS.md, "Light sampling").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightSampler {
    /// The alias table over emitted power: the same pmf everywhere, two uniforms a sample.
    #[default]
    Power,
    /// The light BVH (Conty Estevez and Kulla 2018, as pbrt-v4): each light with probability
    /// by its bounds' importance for the point's position and normal, built over the emitters
    /// on the first render that uses it. Light tiles, presampled for a whole block, stay
    /// off with it.
    Bvh,
}

impl LightSampler {
    /// The sampler that measured best at equal time for `method` (`restir render
    /// --light-sampler auto`, the CLI's default; docs/MEASUREMENTS.md, "Equal time"): the
    /// BVH for nee, whose one light sample a point takes is worth its traversal; the power
    /// pmf for ris and restir, whose many candidates come cheaply from light tiles and whose
    /// resampling recovers much of what the BVH's importance would add.
    pub fn best_for(method: &Method) -> LightSampler {
        match method {
            Method::Nee => LightSampler::Bvh,
            Method::Ris { .. } | Method::Restir(_) => LightSampler::Power,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            LightSampler::Power => "power",
            LightSampler::Bvh => "bvh",
        }
    }
}

impl std::str::FromStr for LightSampler {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "power" => Ok(LightSampler::Power),
            "bvh" => Ok(LightSampler::Bvh),
            _ => Err(format!(
                "unknown light sampler `{s}`: expected power or bvh"
            )),
        }
    }
}

/// The halves of next-event estimation (docs/ESTIMATORS.md, "NEE"). Each alone is unbiased for
/// area lights and the environment (the BSDF sample never finds a punctual or directional
/// light): their disagreement localises bugs of light sampling, BSDF sampling or their MIS.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NeeStrategy {
    /// One light sample with a shadow ray, weight 1; a BSDF ray's emitter adds nothing.
    Light,
    /// One BSDF-sampled ray, the emission it finds with weight 1; no light sample.
    Bsdf,
    /// Both, combined by the balance heuristic (Mitsuba 3's `direct`).
    #[default]
    Mis,
}

impl NeeStrategy {
    pub fn name(self) -> &'static str {
        match self {
            NeeStrategy::Light => "light",
            NeeStrategy::Bsdf => "bsdf",
            NeeStrategy::Mis => "mis",
        }
    }
}

impl std::str::FromStr for NeeStrategy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "light" => Ok(NeeStrategy::Light),
            "bsdf" => Ok(NeeStrategy::Bsdf),
            "mis" => Ok(NeeStrategy::Mis),
            _ => Err(format!(
                "unknown NEE strategy `{s}`: expected light, bsdf or mis"
            )),
        }
    }
}

fn seconds<S: serde::Serializer>(d: &Option<Duration>, s: S) -> Result<S::Ok, S::Error> {
    match d {
        Some(d) => s.serialize_some(&d.as_secs_f64()),
        None => s.serialize_none(),
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            spp: 64,
            seed: 0,
            method: Method::default(),
            time_budget: None,
            pixel_centers: false,
            region: None,
            max_tile_pixels: None,
            max_depth: 1,
            rr_start: DEFAULT_RR_START,
            nee_strategy: NeeStrategy::Mis,
            light_sampler: LightSampler::default(),
            frame: 0,
            temporal: false,
            #[cfg(feature = "testing")]
            planted_rr_bias: false,
            #[cfg(feature = "testing")]
            planted_short_shadow_rays: false,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    #[error("the image must be at least 1 x 1 pixels (got {0} x {1})")]
    EmptyImage(u32, u32),
    #[error("--spp must be at least 1")]
    NoSamples,
    #[error("--candidates must be at least 1")]
    NoCandidates,
    #[error("--spatial-passes must be at most {MAX_SPATIAL_PASSES} (got {0})")]
    TooManyPasses(u32),
    #[error("--neighbors must be at most {MAX_NEIGHBORS} (got {0})")]
    TooManyNeighbors(u32),
    #[error("--radius must be at least 1 pixel (got {0})")]
    BadRadius(f32),
    #[error("--m-cap must be positive (got {0})")]
    BadMCap(f32),
    #[error("the region {region} is not a non-empty part of the {width} x {height} image: give X0,Y0,X1,Y1 with X0 < X1 <= {width} and Y0 < Y1 <= {height}")]
    BadRegion {
        region: Region,
        width: u32,
        height: u32,
    },
    #[error("--max-depth must be between 1 (direct light only) and {MAX_PATH_DEPTH} (got {0})")]
    BadMaxDepth(u32),
    #[error("--rr-start must be at least 2: Russian roulette never ends a path at its first vertex (got {0})")]
    BadRrStart(u32),
    #[error("the tile size must be at least 1 pixel")]
    NoTilePixels,
    #[error("reuse across frames (--temporal) is restir's: use --method restir, or --no-temporal")]
    TemporalNeedsRestir,
    #[error("reuse across frames (--temporal) renders the whole image: drop --region/--tile, or use --no-temporal")]
    TemporalRegion,
}

impl RenderSettings {
    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.width == 0 || self.height == 0 {
            return Err(SettingsError::EmptyImage(self.width, self.height));
        }
        if self.spp == 0 {
            return Err(SettingsError::NoSamples);
        }
        if let Some(region) = self.region {
            if region.is_empty() || !region.inside(self.width, self.height) {
                return Err(SettingsError::BadRegion {
                    region,
                    width: self.width,
                    height: self.height,
                });
            }
        }
        if self.max_depth == 0 || self.max_depth > MAX_PATH_DEPTH {
            return Err(SettingsError::BadMaxDepth(self.max_depth));
        }
        if self.rr_start < 2 {
            return Err(SettingsError::BadRrStart(self.rr_start));
        }
        if self.max_tile_pixels == Some(0) {
            return Err(SettingsError::NoTilePixels);
        }
        if self.method.candidates() == Some(0) {
            return Err(SettingsError::NoCandidates);
        }
        if self.temporal && self.method.restir_settings().is_none() {
            return Err(SettingsError::TemporalNeedsRestir);
        }
        if self.temporal
            && self
                .region
                .is_some_and(|r| r != Region::full(self.width, self.height))
        {
            return Err(SettingsError::TemporalRegion);
        }
        if let Some(r) = self.method.restir_settings() {
            if r.spatial_passes > MAX_SPATIAL_PASSES {
                return Err(SettingsError::TooManyPasses(r.spatial_passes));
            }
            if r.neighbors > MAX_NEIGHBORS {
                return Err(SettingsError::TooManyNeighbors(r.neighbors));
            }
            if r.radius.is_nan() || r.radius < 1.0 {
                return Err(SettingsError::BadRadius(r.radius));
            }
            if r.m_cap.is_nan() || r.m_cap <= 0.0 {
                return Err(SettingsError::BadMCap(r.m_cap));
            }
        }
        Ok(())
    }

    /// The part of the image to render.
    pub fn region(&self) -> Region {
        self.region.unwrap_or(Region::full(self.width, self.height))
    }

    /// Pixels around a tile that its spatial reuse may read: the radius once per reuse pass,
    /// the reuse across iterations included.
    pub fn apron(&self) -> u32 {
        self.method.restir_settings().map_or(0, |r| {
            #[cfg(feature = "testing")]
            if r.planted.no_apron {
                return 0;
            }
            (r.radius.ceil().min(1e6) as u32)
                .saturating_mul(r.spatial_passes + r.reuse_iterations as u32)
        })
    }

    /// Whether restir's light candidates come from light tiles (asked for): shared tiles of
    /// the power pmf (shaders/passes/light_tiles.wgsl) or, with the light BVH, a tile per
    /// image block ([`Self::uses_block_tiles`]).
    pub fn uses_light_tiles(&self) -> bool {
        self.method.restir_settings().is_some_and(|r| r.light_tiles)
    }

    /// Whether restir's light candidates come from a tile per image block drawn from the
    /// light BVH (crate::block_tiles).
    pub fn uses_block_tiles(&self) -> bool {
        self.uses_light_tiles() && self.light_sampler == LightSampler::Bvh
    }

    /// Whether restir's iterations after the first reuse the previous one's final reservoirs:
    /// asked for, or implied by reuse across frames (whose history then chains through every
    /// iteration of every frame, not only through each frame's first).
    pub fn reuses_iterations(&self) -> bool {
        self.method
            .restir_settings()
            .is_some_and(|r| r.reuse_iterations || self.temporal)
    }

    /// The restir parameters, mutably (None for nee and ris).
    pub fn restir_mut(&mut self) -> Option<&mut RestirSettings> {
        match &mut self.method {
            Method::Restir(r) => Some(r),
            _ => None,
        }
    }
}

/// Whether another iteration fits a time budget: after `done` iterations in `elapsed`, one
/// more at the same pace ends within `budget`. The first always runs (`done` = 0), so a
/// method whose one iteration takes longer than the budget still renders one.
pub fn next_iteration_fits(elapsed: Duration, done: u32, budget: Duration) -> bool {
    done == 0 || elapsed.mul_f64((done + 1) as f64 / done as f64) <= budget
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_iteration_runs_only_where_it_ends_within_the_budget() {
        let ms = Duration::from_millis;
        // 100 ms iterations in 150 ms: one (a rule that starts any iteration before the
        // budget runs out would render two, 200 ms).
        assert!(next_iteration_fits(ms(0), 0, ms(150)));
        assert!(!next_iteration_fits(ms(100), 1, ms(150)));
        // 40 ms iterations: three (120 ms), not a fourth (160 ms).
        assert!(next_iteration_fits(ms(80), 2, ms(150)));
        assert!(!next_iteration_fits(ms(120), 3, ms(150)));
        // The first runs whatever the budget.
        assert!(next_iteration_fits(ms(0), 0, ms(1)));
        // One that ends exactly at the budget fits.
        assert!(next_iteration_fits(ms(50), 1, ms(100)));
    }

    #[test]
    fn settings_serialize_with_every_field() {
        let s = RenderSettings {
            time_budget: Some(Duration::from_millis(1500)),
            ..Default::default()
        };
        let v = serde_json::to_value(&s).unwrap();
        assert_eq!(v["method"]["name"], "restir");
        assert_eq!(v["method"]["bias"], "pairwise");
        assert_eq!(v["method"]["shading"], "selected");
        assert_eq!(v["method"]["visibility"], "shade");
        assert_eq!(v["method"]["m_cap"], 20.0);
        assert_eq!(v["time_budget_s"], 1.5);
        let ris = serde_json::to_value(Method::ris()).unwrap();
        assert_eq!(ris, serde_json::json!({"name": "ris", "candidates": 8}));
    }
}
