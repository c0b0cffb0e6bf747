//! The argument structs of the subcommands, apart from the commands that run them: the
//! resampling and estimator parameters `render` and `compare` share, and `render`'s and
//! `experiments`' own. Every default is the settings' (`restir_gpu::settings`), read from
//! their `Default` impls. `compare`'s own arguments are in its module.

use std::{path::PathBuf, time::Duration};

use anyhow::Result;
use clap::Args;
use restir_gpu::{
    constants::{BvhLayout, MAX_NEIGHBORS},
    settings::DEFAULT_CANDIDATES,
    BiasMode, LightSampler, Method, NeeStrategy, Region, RenderSettings, RestirSettings, Shading,
    Visibility,
};

pub use crate::or_auto::OrAuto;

/// Every restir default.
fn restir_defaults() -> RestirSettings {
    RestirSettings::default()
}

/// Every render default.
fn render_defaults() -> RenderSettings {
    RenderSettings::default()
}

/// A flag's state as `--help` says it.
fn on_off(on: bool) -> &'static str {
    if on {
        "on"
    } else {
        "off"
    }
}

/// Indirect light, shared by `render` and `compare`.
#[derive(Args, Debug, Clone)]
pub struct TransportArgs {
    /// Scattering vertices of a path. 1 is direct light only. N >= 2 adds
    /// N - 1 bounces of indirect light, path traced with next-event estimation and MIS
    /// against BSDF sampling; the first hit's direct light stays the method's (nee, ris or
    /// restir). Russian roulette ends paths from --rr-start on.
    #[arg(long, default_value_t = render_defaults().max_depth)]
    pub max_depth: u32,
    /// The first path vertex (the camera's hit is vertex 1) at which Russian roulette may end
    /// a path.
    #[arg(long, default_value_t = render_defaults().rr_start)]
    pub rr_start: u32,
    /// An environment light: an equirectangular (latitude-longitude) map in a .hdr or .exr
    /// file, linear radiance, its top row up (+Y) and its centre towards -Z. Importance-sampled
    /// by luminance x sin(theta) as one light of the light table; rays that escape see it.
    #[arg(long, value_name = "FILE.hdr|FILE.exr", conflicts_with = "env_color")]
    pub env: Option<PathBuf>,
    /// A constant environment light of this linear radiance.
    #[arg(long, value_name = "R,G,B")]
    pub env_color: Option<ColorArg>,
    /// Multiplies the environment's radiance.
    #[arg(long, default_value_t = 1.0)]
    pub env_scale: f32,
    /// Turns the environment about the up axis (+Y) by this many degrees (positive: the map's
    /// centre moves from -Z towards -X).
    #[arg(long, default_value_t = 0.0)]
    pub env_rotation: f32,
}

/// `--env-color R,G,B`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorArg(pub glam::Vec3);

impl std::str::FromStr for ColorArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<f32> = s
            .split(',')
            .map(|p| p.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                format!("`{s}` is not a colour: give R,G,B, three numbers, e.g. 0.5,0.6,1.0")
            })?;
        match parts[..] {
            [r, g, b] if [r, g, b].iter().all(|c| c.is_finite() && *c >= 0.0) => {
                Ok(ColorArg(glam::Vec3::new(r, g, b)))
            }
            [_, _, _] => Err(format!(
                "`{s}`: the environment's colour is a radiance, finite and not negative"
            )),
            _ => Err(format!(
                "`{s}` is not a colour: give R,G,B, three numbers, e.g. 0.5,0.6,1.0"
            )),
        }
    }
}

impl TransportArgs {
    /// The environment light these arguments ask for (None without --env or --env-color).
    pub fn environment(&self) -> Result<Option<restir_scene::Environment>> {
        let env = match (&self.env, self.env_color) {
            (Some(path), _) => {
                restir_scene::Environment::load(path, self.env_scale, self.env_rotation)?
            }
            (None, Some(ColorArg(rgb))) => {
                restir_scene::Environment::try_constant(rgb, self.env_scale)?
            }
            (None, None) => return Ok(None),
        };
        Ok(Some(env))
    }

    /// `base` with these settings.
    pub fn apply(&self, base: RenderSettings) -> RenderSettings {
        RenderSettings {
            max_depth: self.max_depth,
            rr_start: self.rr_start,
            ..base
        }
    }
}

/// The resampling parameters, shared by `render` and `compare`.
#[derive(Args, Debug, Clone)]
pub struct ResamplingArgs {
    /// RIS candidates per pixel (M), or auto: 8 for ris, 16 for restir (what measured best at
    /// equal time).
    #[arg(long, default_value = "auto")]
    pub candidates: OrAuto<u32>,
    /// BSDF-sampled RIS candidates per pixel beside the light candidates (restir), combined
    /// with them by MIS; one closest-hit ray each.
    #[arg(long, default_value_t = restir_defaults().bsdf_candidates)]
    pub bsdf_candidates: u32,
    /// Draw restir's light candidates from presampled light tiles: with the power pmf, shared
    /// tiles; with the light BVH, one per 8 x 8 block (`false`: from the sampler directly).
    #[arg(long, default_value_t = restir_defaults().light_tiles, action = clap::ArgAction::Set)]
    pub light_tiles: bool,
    /// Spatial reuse passes (restir).
    #[arg(long, default_value_t = restir_defaults().spatial_passes)]
    pub spatial_passes: u32,
    #[arg(
        long,
        default_value_t = restir_defaults().neighbors,
        help = format!("Neighbours per reuse pass (restir), at most {MAX_NEIGHBORS}")
    )]
    pub neighbors: u32,
    /// Neighbourhood radius in pixels (restir).
    #[arg(long, default_value_t = restir_defaults().radius)]
    pub radius: f32,
    /// Cap on the previous iteration's confidence (the reused history reservoirs' M together),
    /// in multiples of --candidates.
    #[arg(long, default_value_t = restir_defaults().m_cap)]
    pub m_cap: f32,
}

impl ResamplingArgs {
    /// restir with these parameters and the other defaults.
    pub fn restir(&self) -> RestirSettings {
        RestirSettings {
            candidates: self.candidates.or(restir_defaults().candidates),
            bsdf_candidates: self.bsdf_candidates,
            light_tiles: self.light_tiles,
            spatial_passes: self.spatial_passes,
            neighbors: self.neighbors,
            radius: self.radius,
            m_cap: self.m_cap,
            ..Default::default()
        }
    }
}

/// The estimator of `render`: the method, its bias correction and reuse, and its parameters.
#[derive(Args, Debug, Clone)]
pub struct EstimatorArgs {
    /// Estimator: nee (baseline), ris (RIS + visibility, no reuse) or restir.
    #[arg(long, default_value = Method::default().name())]
    pub method: Method,
    /// Bias correction, with its shadow rays per pixel per reuse pass of K neighbours
    /// (--visibility reuse): none (biased 1/M; 0), naive (1/Z; about K(K+1)), mis (the
    /// balance heuristic over every pair; about K(K+1)), hmis (mis over similar neighbours),
    /// pairwise (2K), post-mis (the balance heuristic evaluated for the selected sample
    /// only; K).
    #[arg(long, default_value_t = restir_defaults().bias)]
    pub bias: BiasMode,
    /// Where visibility enters restir: reuse (a shadow ray per initial sample and V in every
    /// target and weight, the rays of --bias) or shade (no visibility in any target or
    /// weight, no ray in the reuse, one shadow ray when shading the selected sample).
    #[arg(long, default_value = restir_defaults().visibility.name())]
    pub visibility: Visibility,
    #[arg(
        long,
        overrides_with = "no_reuse_iterations",
        help = format!(
            "Reuse the previous iteration's reservoirs (restir) [default: {}]",
            on_off(restir_defaults().reuse_iterations)
        )
    )]
    pub reuse_iterations: bool,
    #[arg(
        long,
        help = format!(
            "Do not reuse reservoirs across iterations{}",
            if restir_defaults().reuse_iterations { "" } else { " (the default)" }
        )
    )]
    pub no_reuse_iterations: bool,
    /// Shading of restir's final reservoirs: inputs (the last reuse pass's expected value over
    /// its selection, sum m_i W_i f V: no colour noise from picking one light, no extra rays)
    /// or selected (f V W of the one selected sample). The biased mode none always shades
    /// the selected sample.
    #[arg(long, default_value = restir_defaults().shading.name())]
    pub shading: Shading,
    /// The halves of next-event estimation that nee takes (and the path tracer's vertices,
    /// with --max-depth above 1): light (the light sample alone, weight 1), bsdf (the BSDF
    /// sample alone, weight 1; punctual and directional lights, which no ray hits, go
    /// unseen) or mis (both, combined by the balance heuristic). Each alone is unbiased for
    /// emitters and the environment: a debugging estimator that localises MIS and
    /// light-sampling bugs.
    #[arg(long, default_value = render_defaults().nee_strategy.name())]
    pub nee_strategy: NeeStrategy,
    /// How a shading point picks its lights, for every method and the path tracer: power (an
    /// alias table over emitted power, the same everywhere), bvh (a light BVH over the
    /// emitters, by what each part of it can send to the point) or
    /// auto (what measured best at equal time: bvh for nee, power for ris and restir).
    #[arg(long, default_value = "auto")]
    pub light_sampler: OrAuto<LightSampler>,
    #[command(flatten)]
    pub resampling: ResamplingArgs,
}

impl EstimatorArgs {
    /// restir with every parameter given (the defaults for the rest), whatever `--method`.
    pub fn restir(&self) -> RestirSettings {
        let reuse_iterations = match (self.reuse_iterations, self.no_reuse_iterations) {
            (true, _) => true,
            (_, true) => false,
            _ => restir_defaults().reuse_iterations,
        };
        RestirSettings {
            bias: self.bias,
            reuse_iterations,
            shading: self.shading,
            visibility: self.visibility,
            ..self.resampling.restir()
        }
    }

    /// The method of `--method` with the parameters given.
    pub fn method(&self) -> Method {
        let restir = self.restir();
        match self.method {
            Method::Nee => Method::Nee,
            Method::Ris { .. } => Method::Ris {
                candidates: self.resampling.candidates.or(DEFAULT_CANDIDATES),
            },
            Method::Restir(_) => Method::Restir(restir),
        }
    }

    /// `base` with this estimator, validated. Every parameter is checked, also those the
    /// method does not use, so that a bad flag is an error whatever `--method`.
    pub fn settings(&self, base: RenderSettings) -> Result<RenderSettings> {
        RenderSettings {
            method: Method::Restir(self.restir()),
            ..base.clone()
        }
        .validate()?;
        let settings = RenderSettings {
            method: self.method(),
            nee_strategy: self.nee_strategy,
            light_sampler: self
                .light_sampler
                .or(LightSampler::best_for(&self.method())),
            ..base
        };
        settings.validate()?;
        Ok(settings)
    }
}

/// `restir render`'s options alone, as a parser of their own (`restir bench-equal-time`
/// parses its methods with it).
#[derive(clap::Parser, Debug)]
#[command(name = "restir render")]
pub struct RenderCommand {
    #[command(flatten)]
    pub args: RenderArgs,
}

#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// The scene (.gltf or .glb). Without one, the bundled Cornell box.
    pub scene: Option<PathBuf>,
    /// Output EXR, its name ending in .exr (linear Rec.709 radiance, RGBA f32).
    #[arg(short, long, default_value = "out.exr")]
    pub output: PathBuf,
    #[arg(long, default_value_t = render_defaults().width)]
    pub width: u32,
    #[arg(long, default_value_t = render_defaults().height)]
    pub height: u32,
    /// Iterations (samples per pixel); with --time-budget, the maximum.
    #[arg(long, default_value_t = render_defaults().spp)]
    pub spp: u32,
    #[arg(long, default_value_t = render_defaults().seed)]
    pub seed: u32,
    #[command(flatten)]
    pub estimator: EstimatorArgs,
    #[command(flatten)]
    pub transport: TransportArgs,
    /// Also write a tonemapped sRGB PNG preview, its name ending in .png.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// A directional light from above left of the camera, as viewers light a model: auto (only
    /// when the scene has no light at all), on (also beside the scene's lights, e.g. for a
    /// model whose only light is a faint emissive texture) or off (a scene without lights
    /// renders black but for what it emits).
    #[arg(long, value_enum, default_value_t = DefaultLight::Auto)]
    pub default_light: DefaultLight,
    /// Add albedo, normal and depth layers to the EXR.
    #[arg(long)]
    pub aovs: bool,
    /// Render iterations within this many seconds (equal-time comparisons): an iteration
    /// starts only if, at the pace so far, it ends within them (the first always runs). A
    /// render in several tiles gives the first tile its share and the others as many
    /// iterations as it did.
    #[arg(long)]
    pub time_budget: Option<f64>,
    /// Render only this window of the image: X0,Y0,X1,Y1 in pixels of the full image (X1 and
    /// Y1 exclusive), with the full image's camera and random sequences. The EXR's data
    /// window is the region and its display window the full image; `restir merge` joins
    /// regions.
    #[arg(long, value_name = "X0,Y0,X1,Y1", conflicts_with = "tile")]
    pub region: Option<RegionArg>,
    /// Render strip I (from 0) of N horizontal strips of the image, as --region does. `env/N`
    /// takes I from SLURM_ARRAY_TASK_ID (a Slurm array job) or JOB_COMPLETION_INDEX (a
    /// Kubernetes Indexed Job).
    #[arg(long, value_name = "I/N|env/N")]
    pub tile: Option<TileArg>,
    /// The most pixels one tile's GPU buffers may hold (default: as many as the device's
    /// buffer limits allow). Larger images are rendered tile by tile.
    #[arg(long)]
    pub max_tile_pixels: Option<u64>,
    /// Write timings, GPU ms per pass, the adapter and every setting as JSON.
    #[arg(long)]
    pub stats_json: Option<PathBuf>,
    #[command(flatten)]
    pub bvh: BvhArgs,
    #[command(flatten)]
    pub animation: crate::animation_args::AnimationArgs,
}

/// The scene's acceleration structure.
#[derive(Args, Debug, Clone, Copy)]
pub struct BvhArgs {
    /// BVH layout the GPU traverses: cwbvh (compressed 8-wide: faster on lavapipe, see
    /// `restir bench-rays`), bvh2 (binary), hw (the device's hardware ray queries,
    /// VK_KHR_ray_query: a GPU driver that has them, or Mesa >= 24.1's lavapipe) or auto (hw
    /// on a GPU that has ray queries, else cwbvh; the choice and why are printed and in
    /// --stats-json).
    #[arg(long = "bvh", default_value = "auto")]
    pub layout: OrAuto<BvhLayout>,
}

impl BvhArgs {
    /// The layout on `ctx`, and why it was chosen.
    pub fn resolve(&self, ctx: &restir_gpu::GpuContext) -> (BvhLayout, &'static str) {
        match self.layout {
            OrAuto::Value(layout) => (layout, "given (--bvh)"),
            OrAuto::Auto => ctx.auto_bvh_layout(),
        }
    }
}

impl RenderArgs {
    /// The settings these arguments ask for, validated.
    pub fn settings(&self) -> Result<RenderSettings> {
        self.settings_with_env(&|name| std::env::var(name).ok())
    }

    /// [`Self::settings`], reading `--tile env/N`'s index through `env`.
    pub fn settings_with_env(
        &self,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<RenderSettings> {
        let region = match (&self.region, &self.tile) {
            (Some(r), _) => Some(r.0),
            (None, Some(t)) => Some(t.region(self.width, self.height, env)?),
            (None, None) => None,
        };
        self.estimator
            .settings(self.transport.apply(RenderSettings {
                width: self.width,
                height: self.height,
                spp: self.spp,
                seed: self.seed,
                time_budget: time_budget(self.time_budget)?,
                region,
                max_tile_pixels: self.max_tile_pixels,
                ..Default::default()
            }))
    }
}

/// `--region X0,Y0,X1,Y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RegionArg(pub Region);

impl std::str::FromStr for RegionArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{s}` is not a region: give X0,Y0,X1,Y1, four pixel coordinates of the full \
                 image with X0 < X1 and Y0 < Y1 (X1, Y1 exclusive), e.g. 0,0,960,540"
            )
        };
        let v: Vec<u32> = s
            .split(',')
            .map(|c| c.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        let [x0, y0, x1, y1] = v[..] else {
            return Err(bad());
        };
        let region = Region { x0, y0, x1, y1 };
        if region.is_empty() {
            return Err(bad());
        }
        Ok(Self(region))
    }
}

/// `--tile I/N` or `--tile env/N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileArg {
    /// None: read from the job scheduler's environment.
    pub index: Option<u32>,
    pub count: u32,
}

/// The environment variables `--tile env/N` reads, in order.
pub const TILE_INDEX_VARIABLES: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

impl std::str::FromStr for TileArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{s}` is not a tile: give I/N (strip I, from 0, of N) or env/N (I from \
                 SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX), e.g. 0/4 or env/4"
            )
        };
        let (index, count) = s.split_once('/').ok_or_else(bad)?;
        let count: u32 = count.trim().parse().map_err(|_| bad())?;
        if count == 0 {
            return Err(format!("`{s}`: the number of tiles must be at least 1"));
        }
        let index = match index.trim() {
            "env" => None,
            i => {
                let i: u32 = i.parse().map_err(|_| bad())?;
                if i >= count {
                    return Err(format!(
                        "`{s}`: tile {i} does not exist, the tiles of a split into {count} are \
                         0 to {}",
                        count - 1
                    ));
                }
                Some(i)
            }
        };
        Ok(Self { index, count })
    }
}

impl TileArg {
    /// The strip of a `width` x `height` image this tile is, its index read through `env`
    /// where it comes from the environment.
    pub fn region(
        &self,
        width: u32,
        height: u32,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Region> {
        let n = self.count;
        let index = match self.index {
            Some(i) => i,
            None => {
                let (name, value) = TILE_INDEX_VARIABLES
                    .iter()
                    .find_map(|name| env(name).map(|v| (*name, v)))
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "--tile env/{n}: neither SLURM_ARRAY_TASK_ID nor \
                             JOB_COMPLETION_INDEX is set. Run it as a task of a Slurm array \
                             job (sbatch --array=0-{}) or of a Kubernetes Indexed Job, or give \
                             the index: --tile 0/{n}",
                            n - 1
                        )
                    })?;
                let i: u32 = value.trim().parse().map_err(|_| {
                    anyhow::anyhow!("--tile env/{n}: {name}={value:?} is not a tile index")
                })?;
                anyhow::ensure!(
                    i < n,
                    "--tile env/{n}: {name}={i}, but the tiles of a {n}-way split are 0 to {}: \
                     submit the array as --array=0-{}",
                    n - 1,
                    n - 1
                );
                i
            }
        };
        anyhow::ensure!(
            n <= height,
            "--tile {index}/{n}: a {height}-row image cannot be split into {n} strips"
        );
        Ok(Region::strip(width, height, index, n))
    }
}

#[derive(Args, Debug)]
pub struct ExperimentsArgs {
    /// Independent runs per estimator.
    #[arg(long, default_value_t = restir_math::experiments::DEFAULT_RUNS)]
    pub runs: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Write PNG histograms of the selected samples into this folder.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// `--time-budget`: a positive number of seconds, if given.
pub fn time_budget(seconds: Option<f64>) -> Result<Option<Duration>> {
    seconds
        .map(|t| {
            anyhow::ensure!(
                t.is_finite() && t > 0.0,
                "--time-budget must be a positive number of seconds"
            );
            Ok(Duration::from_secs_f64(t))
        })
        .transpose()
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    fn settings(args: &[&str]) -> Result<RenderSettings> {
        let argv = ["restir"].iter().chain(args);
        RenderCommand::try_parse_from(argv)?.args.settings()
    }

    #[test]
    fn defaults_are_the_settings_defaults() {
        assert_eq!(settings(&[]).unwrap(), RenderSettings::default());
    }

    #[test]
    fn the_light_sampler_follows_the_method_unless_given() {
        let sampler = |args: &[&str]| settings(args).unwrap().light_sampler;
        assert_eq!(sampler(&["--method=nee"]), LightSampler::Bvh);
        assert_eq!(sampler(&["--method=ris"]), LightSampler::Power);
        assert_eq!(sampler(&[]), LightSampler::Power);
        assert_eq!(
            sampler(&["--method=nee", "--light-sampler=power"]),
            LightSampler::Power
        );
        assert_eq!(sampler(&["--light-sampler=bvh"]), LightSampler::Bvh);
        let e = settings(&["--light-sampler=tree"]).unwrap_err().to_string();
        assert!(e.contains("power or bvh, or auto"), "{e}");
    }

    #[test]
    fn flags_override_the_defaults() {
        let s = settings(&[
            "--width=7",
            "--spp=3",
            "--neighbors=3",
            "--bias=pairwise",
            "--no-reuse-iterations",
            "--shading=selected",
            "--time-budget=0.5",
        ])
        .unwrap();
        assert_eq!((s.width, s.height, s.spp), (7, render_defaults().height, 3));
        assert_eq!(s.time_budget, Some(Duration::from_millis(500)));
        let expected = RestirSettings {
            neighbors: 3,
            bias: BiasMode::Pairwise,
            reuse_iterations: false,
            shading: Shading::Selected,
            ..Default::default()
        };
        assert_eq!(s.method, Method::Restir(expected));
        let s = settings(&["--no-reuse-iterations", "--reuse-iterations"]).unwrap();
        assert!(s.method.restir_settings().unwrap().reuse_iterations);
    }

    #[test]
    fn regions_and_tiles() {
        let s = settings(&["--width=100", "--height=70", "--region=10,20,30,40"]).unwrap();
        assert_eq!(
            s.region,
            Some(Region {
                x0: 10,
                y0: 20,
                x1: 30,
                y1: 40
            })
        );
        let s = settings(&["--width=100", "--height=70", "--tile=6/7"]).unwrap();
        assert_eq!(
            s.region,
            Some(Region {
                x0: 0,
                y0: 60,
                x1: 100,
                y1: 70
            })
        );
        for bad in [
            "--region=10,20,5,40",
            "--region=1,2,3",
            "--region=0,0,101,10",
            "--tile=7/7",
            "--tile=1/0",
            "--tile=a/2",
            "--tile=3",
        ] {
            assert!(
                settings(&["--width=100", "--height=70", bad]).is_err(),
                "{bad}"
            );
        }
        assert!(
            settings(&["--region=0,0,1,1", "--tile=0/2"]).is_err(),
            "both"
        );
        // env/N: SLURM_ARRAY_TASK_ID first, then JOB_COMPLETION_INDEX.
        let args = |tile: &str| {
            RenderCommand::try_parse_from(["restir", "--height=70", "--tile", tile])
                .unwrap()
                .args
        };
        let env = |vars: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                vars.iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        let region = |vars, tile: &str| {
            args(tile)
                .settings_with_env(&env(vars))
                .map(|s| s.region.unwrap().y0)
        };
        assert_eq!(
            region(&[("SLURM_ARRAY_TASK_ID", "1")], "env/7").unwrap(),
            10
        );
        assert_eq!(
            region(&[("JOB_COMPLETION_INDEX", "2")], "env/7").unwrap(),
            20
        );
        let both = &[("SLURM_ARRAY_TASK_ID", "3"), ("JOB_COMPLETION_INDEX", "2")];
        assert_eq!(region(both, "env/7").unwrap(), 30);
        let err = region(&[], "env/7").unwrap_err().to_string();
        assert!(err.contains("SLURM_ARRAY_TASK_ID"), "{err}");
        let err = region(&[("SLURM_ARRAY_TASK_ID", "7")], "env/7")
            .unwrap_err()
            .to_string();
        assert!(err.contains("--array=0-6"), "{err}");
        assert!(region(&[("SLURM_ARRAY_TASK_ID", "x")], "env/7").is_err());
    }

    #[test]
    fn other_methods_keep_only_their_parameters() {
        let s = settings(&["--method=ris", "--candidates=4"]).unwrap();
        assert_eq!(s.method, Method::Ris { candidates: 4 });
        assert_eq!(settings(&["--method=nee"]).unwrap().method, Method::Nee);
        // A parameter nee does not use is still checked.
        assert!(settings(&["--method=nee", "--neighbors=1000"]).is_err());
        assert!(settings(&["--time-budget=0"]).is_err());
    }
}

/// When `restir render` adds its default light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DefaultLight {
    Auto,
    On,
    Off,
}
