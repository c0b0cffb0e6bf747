//! `restir compare`: the measured comparison of the estimators on one scene.
//!
//! A high-spp `nee` render (or an EXR written earlier) is the reference. Every configuration
//! of [`standard_configurations`] is rendered twice: at equal spp (N iterations each) and at
//! equal wall time (each renders until the time `nee` took for its N iterations, or a given
//! budget, is spent). Each render is scored against the reference by
//!
//! - relMSE = mean over pixels and RGB channels of (a - b)^2 / (b^2 + 0.01) (a the render,
//!   b the reference; the 0.01 keeps black pixels from dominating), [`rel_mse`];
//! - its ratio to the relMSE of `nee` under the same budget;
//! - the mean-luminance ratio (render / reference), [`luminance_ratio`]: 1 for an unbiased
//!   estimator up to noise, below 1 where a biased one darkens.
//!
//! The reference's own noise adds to every relMSE: for a reference of R iterations with
//! per-pixel sample variance s^2, the expected addition is mean(s^2 / R / (b^2 + 0.01))
//! ([`reference_noise_floor`]), which the report prints so that one can see that it is
//! negligible. The reference is rendered with a seed distinct from the test renders' so that
//! the two are independent (an `nee` test render with the reference's seed would repeat the
//! reference's first iterations and look better than it is).
//!
//! Every pipeline is compiled before anything is timed: llvmpipe compiles a shader at its first
//! dispatch, so each method is first run once on a tiny image.

use std::{
    collections::BTreeMap,
    fmt::Write as _,
    path::{Path, PathBuf},
    sync::Arc,
    time::Duration,
};

use anyhow::{Context, Result};
use clap::Args;
use restir_gpu::{BiasMode, GpuContext, Method, RenderOutput, RenderSettings, Renderer, Shading};
use restir_scene::lights::{luminance, LightTable};
use serde_json::json;

use crate::{cli, output};

/// The constant in relMSE's denominator, (a - b)^2 / (b^2 + EPSILON).
pub const REL_MSE_EPSILON: f64 = 0.01;

/// Added to `--seed` for the reference render, so that it is independent of the test renders.
pub const REFERENCE_SEED_OFFSET: u32 = 0x5EED_0000;

/// Iterations a time-budgeted render may run at most (the budget ends it long before).
const EQUAL_TIME_MAX_SPP: u32 = 1 << 24;

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The scene (.gltf or .glb). Without one, the bundled Cornell box.
    pub scene: Option<PathBuf>,
    #[arg(long, default_value_t = 128)]
    pub width: u32,
    #[arg(long, default_value_t = 128)]
    pub height: u32,
    /// Iterations (samples per pixel) of every configuration at equal spp.
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Iterations of the `nee` reference render.
    #[arg(long, default_value_t = 4096)]
    pub reference_spp: u32,
    /// Use this EXR as the reference instead of rendering one (e.g. from `restir render
    /// --method nee --spp 65536 --seed 12345`; use a --seed other than this command's).
    #[arg(long, conflicts_with = "reference_spp")]
    pub reference: Option<PathBuf>,
    /// Write the rendered reference to this EXR, for reuse with --reference.
    #[arg(long, conflicts_with = "reference")]
    pub save_reference: Option<PathBuf>,
    /// The equal-time budget in seconds [default: the time `nee` took for --spp iterations].
    #[arg(long)]
    pub time_budget: Option<f64>,
    /// Skip the equal-time renders.
    #[arg(long, conflicts_with = "time_budget")]
    pub no_equal_time: bool,
    /// Only these configurations (comma-separated labels: nee, ris, restir-none,
    /// restir-naive, restir-mis, restir-hmis, restir-pairwise, restir-mis-no-reuse,
    /// restir-mis-selected, restir-mis-no-reuse-selected); nee is always rendered, as the
    /// baseline of the ratios.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    #[command(flatten)]
    pub resampling: crate::cli::ResamplingArgs,
    /// Seed of the test renders (the reference uses seed + 0x5EED0000).
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Write the rows (and the reference's details) as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// One estimator configuration of the comparison. The restir parameters other than the bias
/// mode and reuse across iterations (candidates, passes, neighbours, radius, M cap) come from
/// the base settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Configuration {
    pub method: Method,
    /// Only meaningful for `restir`.
    pub bias: BiasMode,
    /// Only meaningful for `restir`.
    pub reuse_iterations: bool,
    /// Only meaningful for `restir`.
    pub shading: Shading,
}

impl Configuration {
    pub const fn nee() -> Self {
        Self {
            method: Method::Nee,
            bias: BiasMode::Mis,
            reuse_iterations: false,
            shading: Shading::Inputs,
        }
    }

    pub const fn ris() -> Self {
        Self {
            method: Method::Ris,
            bias: BiasMode::Mis,
            reuse_iterations: false,
            shading: Shading::Inputs,
        }
    }

    pub const fn restir(bias: BiasMode, reuse_iterations: bool) -> Self {
        Self {
            method: Method::Restir,
            bias,
            reuse_iterations,
            shading: Shading::Inputs,
        }
    }

    /// This configuration with `shading` (for restir).
    pub const fn with_shading(self, shading: Shading) -> Self {
        Self { shading, ..self }
    }

    /// `nee`, `ris`, `restir-<bias>[-no-reuse][-selected]`.
    pub fn label(&self) -> String {
        if self.method != Method::Restir {
            return self.method.name().to_string();
        }
        let mut label = format!("restir-{}", self.bias.name());
        if !self.reuse_iterations {
            label.push_str("-no-reuse");
        }
        if self.shading == Shading::Selected {
            label.push_str("-selected");
        }
        label
    }

    /// The shading's name for restir, `-` otherwise.
    pub fn shading_name(&self) -> &'static str {
        match self.method {
            Method::Restir => self.shading.name(),
            _ => "-",
        }
    }

    /// The bias mode's name, `-` where the method has none.
    pub fn bias_name(&self) -> &'static str {
        match self.method {
            Method::Restir => self.bias.name(),
            _ => "-",
        }
    }

    /// `on`/`off` for restir, `-` otherwise.
    pub fn reuse_name(&self) -> &'static str {
        match (self.method, self.reuse_iterations) {
            (Method::Restir, true) => "on",
            (Method::Restir, false) => "off",
            _ => "-",
        }
    }

    /// `base` with this configuration's method, bias mode and reuse switch.
    pub fn settings(&self, base: &RenderSettings) -> RenderSettings {
        RenderSettings {
            method: self.method,
            bias: self.bias,
            reuse_iterations: self.method == Method::Restir && self.reuse_iterations,
            shading: self.shading,
            ..base.clone()
        }
    }
}

/// nee; ris; restir with every bias mode (reuse across iterations on, shading the inputs);
/// restir mis with the other three combinations of reuse across iterations and shading.
/// `nee` comes first: the other rows' ratios refer to it.
pub fn standard_configurations() -> Vec<Configuration> {
    let mut configs = vec![Configuration::nee(), Configuration::ris()];
    configs.extend(
        BiasMode::ALL
            .iter()
            .map(|&b| Configuration::restir(b, true)),
    );
    let mis = |reuse| Configuration::restir(BiasMode::Mis, reuse);
    configs.extend([
        mis(false),
        mis(true).with_shading(Shading::Selected),
        mis(false).with_shading(Shading::Selected),
    ]);
    configs
}

/// relMSE of `test` against `reference`: the mean over pixels and the RGB channels (alpha is
/// ignored) of (a - b)^2 / (b^2 + 0.01).
pub fn rel_mse(test: &[[f32; 4]], reference: &[[f32; 4]]) -> f64 {
    assert_eq!(test.len(), reference.len(), "images of different sizes");
    assert!(!test.is_empty(), "relMSE of an empty image");
    let sum: f64 = test
        .iter()
        .zip(reference)
        .flat_map(|(a, b)| (0..3).map(move |c| (a[c] as f64, b[c] as f64)))
        .map(|(a, b)| (a - b) * (a - b) / (b * b + REL_MSE_EPSILON))
        .sum();
    sum / (3 * test.len()) as f64
}

/// The mean Rec. 709 luminance of an image.
pub fn mean_luminance(image: &[[f32; 4]]) -> f64 {
    assert!(!image.is_empty(), "mean luminance of an empty image");
    let sum: f64 = image
        .iter()
        .map(|p| luminance(glam::Vec3::new(p[0], p[1], p[2])) as f64)
        .sum();
    sum / image.len() as f64
}

/// Mean luminance of `test` over that of `reference`.
pub fn luminance_ratio(test: &[[f32; 4]], reference: &[[f32; 4]]) -> f64 {
    assert_eq!(test.len(), reference.len(), "images of different sizes");
    mean_luminance(test) / mean_luminance(reference)
}

/// The expected contribution of a reference's own noise to every relMSE measured against it:
/// mean over pixels and channels of (s^2 / n) / (b^2 + 0.01), with s^2 the per-pixel sample
/// variance of its `n` iterations and b its mean. (For an independent test image a,
/// E[(a - b)^2] = E[(a - L)^2] + Var[b].)
pub fn reference_noise_floor(mean: &[[f32; 4]], variance: &[[f32; 3]], iterations: u32) -> f64 {
    assert_eq!(
        mean.len(),
        variance.len(),
        "mean and variance of different sizes"
    );
    assert!(iterations > 0 && !mean.is_empty());
    let n = iterations as f64;
    let sum: f64 = mean
        .iter()
        .zip(variance)
        .flat_map(|(b, v)| (0..3).map(move |c| (b[c] as f64, v[c] as f64)))
        .map(|(b, v)| v / n / (b * b + REL_MSE_EPSILON))
        .sum();
    sum / (3 * mean.len()) as f64
}

/// The image the renders are scored against.
#[derive(Clone, Debug)]
pub struct Reference {
    pub width: u32,
    pub height: u32,
    pub mean: Vec<[f32; 4]>,
    /// Where it came from: `nee, 4096 spp, seed 1592655873` or the EXR's path.
    pub source: String,
    pub spp: Option<u32>,
    pub seed: Option<u32>,
    pub wall_s: Option<f64>,
    /// [`reference_noise_floor`], where the iterations' variance is known.
    pub noise_floor: Option<f64>,
}

impl Reference {
    /// Renders `spp` iterations of `nee` with `base`'s size and seed + [`REFERENCE_SEED_OFFSET`].
    pub fn render(
        renderer: &mut Renderer,
        base: &RenderSettings,
        spp: u32,
    ) -> Result<(Self, RenderOutput)> {
        let settings = RenderSettings {
            spp,
            seed: base.seed.wrapping_add(REFERENCE_SEED_OFFSET),
            time_budget: None,
            ..Configuration::nee().settings(base)
        };
        let out = renderer
            .render(&settings, &mut |_| {})
            .context("rendering the nee reference")?;
        let reference = Self {
            width: out.width,
            height: out.height,
            mean: out.mean.clone(),
            source: format!("nee, {} spp, seed {}", out.iterations, settings.seed),
            spp: Some(out.iterations),
            seed: Some(settings.seed),
            wall_s: Some(out.render_seconds),
            noise_floor: Some(reference_noise_floor(
                &out.mean,
                &out.variance,
                out.iterations,
            )),
        };
        Ok((reference, out))
    }

    /// Reads the RGBA layer of an EXR written by `restir render`.
    pub fn read_exr(path: &Path) -> Result<Self> {
        let image = exr::prelude::read_first_rgba_layer_from_file(
            path,
            |size, _| {
                (
                    size.width(),
                    vec![[0.0f32; 4]; size.width() * size.height()],
                )
            },
            |(width, pixels): &mut (usize, Vec<[f32; 4]>),
             pos,
             (r, g, b, a): (f32, f32, f32, f32)| {
                pixels[pos.y() * *width + pos.x()] = [r, g, b, a];
            },
        )
        .with_context(|| format!("reading the reference {}", path.display()))?;
        let size = image.layer_data.size;
        let (_, mean) = image.layer_data.channel_data.pixels;
        Ok(Self {
            width: size.width() as u32,
            height: size.height() as u32,
            mean,
            source: path.display().to_string(),
            spp: None,
            seed: None,
            wall_s: None,
            noise_floor: None,
        })
    }

    /// An error unless the reference has `base`'s image size.
    pub fn check_size(&self, base: &RenderSettings) -> Result<()> {
        anyhow::ensure!(
            (self.width, self.height) == (base.width, base.height),
            "the reference {} is {} x {}, the renders {} x {}: give --width {} --height {}",
            self.source,
            self.width,
            self.height,
            base.width,
            base.height,
            self.width,
            self.height
        );
        Ok(())
    }

    fn to_json(&self) -> serde_json::Value {
        json!({
            "source": self.source, "spp": self.spp, "seed": self.seed,
            "wall_s": self.wall_s, "noise_floor_rel_mse": self.noise_floor,
        })
    }
}

/// How long each configuration renders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    EqualSpp(u32),
    EqualTime(Duration),
}

impl Budget {
    pub fn name(&self) -> &'static str {
        match self {
            Budget::EqualSpp(_) => "equal spp",
            Budget::EqualTime(_) => "equal time",
        }
    }
}

/// One measured render.
#[derive(Clone, Debug)]
pub struct Row {
    pub config: Configuration,
    pub budget: Budget,
    pub settings: RenderSettings,
    /// Iterations actually rendered.
    pub spp: u32,
    pub wall_s: f64,
    /// GPU milliseconds per pass, summed over the iterations.
    pub gpu_ms: BTreeMap<String, f64>,
    pub rel_mse: f64,
    /// relMSE over that of `nee` under the same budget (NaN until known).
    pub rel_mse_vs_nee: f64,
    pub luminance_ratio: f64,
}

impl Row {
    /// GPU milliseconds per iteration, all passes.
    pub fn gpu_ms_per_iteration(&self) -> f64 {
        self.gpu_ms.values().sum::<f64>() / self.spp.max(1) as f64
    }

    /// The passes by GPU time, biggest first, in ms per iteration.
    pub fn passes_by_time(&self) -> Vec<(&str, f64)> {
        let mut passes: Vec<(&str, f64)> = self
            .gpu_ms
            .iter()
            .map(|(k, v)| (k.as_str(), v / self.spp.max(1) as f64))
            .collect();
        passes.sort_by(|a, b| b.1.total_cmp(&a.1));
        passes
    }

    fn to_json(&self) -> serde_json::Value {
        let per_iteration: BTreeMap<&str, f64> = self.passes_by_time().into_iter().collect();
        json!({
            "budget": match self.budget {
                Budget::EqualSpp(_) => "equal_spp",
                Budget::EqualTime(_) => "equal_time",
            },
            "label": self.config.label(),
            "method": self.config.method.name(),
            "bias": (self.config.method == Method::Restir).then(|| self.config.bias.name()),
            "reuse_iterations": (self.config.method == Method::Restir)
                .then_some(self.config.reuse_iterations),
            "shading": (self.config.method == Method::Restir).then(|| self.config.shading.name()),
            "spp": self.spp,
            "wall_s": self.wall_s,
            "gpu_ms_per_iteration": self.gpu_ms_per_iteration(),
            "gpu_ms_per_pass_per_iteration": per_iteration,
            "gpu_ms_per_pass_total": self.gpu_ms,
            "rel_mse": self.rel_mse,
            "rel_mse_vs_nee": self.rel_mse_vs_nee,
            "mean_luminance_ratio": self.luminance_ratio,
            "settings": cli::settings_json(&self.settings),
        })
    }
}

/// Renders `config` under `budget` and scores it against `reference`.
pub fn measure(
    renderer: &mut Renderer,
    base: &RenderSettings,
    config: Configuration,
    budget: Budget,
    reference: &Reference,
) -> Result<(Row, RenderOutput)> {
    reference.check_size(base)?;
    let mut settings = config.settings(base);
    match budget {
        Budget::EqualSpp(spp) => {
            settings.spp = spp;
            settings.time_budget = None;
        }
        Budget::EqualTime(t) => {
            settings.spp = EQUAL_TIME_MAX_SPP;
            settings.time_budget = Some(t);
        }
    }
    settings.validate()?;
    let out = renderer
        .render(&settings, &mut |_| {})
        .with_context(|| format!("rendering {} ({})", config.label(), budget.name()))?;
    let row = Row {
        config,
        budget,
        spp: out.iterations,
        wall_s: out.render_seconds,
        gpu_ms: out.gpu_ms.clone(),
        rel_mse: rel_mse(&out.mean, &reference.mean),
        rel_mse_vs_nee: f64::NAN,
        luminance_ratio: luminance_ratio(&out.mean, &reference.mean),
        settings,
    };
    Ok((row, out))
}

/// Compiles every pipeline the configurations use by rendering each method once (restir
/// twice, for the reuse across iterations) on an 8 x 8 image, so that no timed render pays
/// for llvmpipe's compile-at-first-dispatch.
pub fn warm_up(
    renderer: &mut Renderer,
    base: &RenderSettings,
    configs: &[Configuration],
) -> Result<()> {
    for method in [Method::Nee, Method::Ris, Method::Restir] {
        if method != Method::Nee && !configs.iter().any(|c| c.method == method) {
            continue;
        }
        let settings = RenderSettings {
            width: 8,
            height: 8,
            spp: 2,
            method,
            reuse_iterations: true,
            time_budget: None,
            ..base.clone()
        };
        renderer
            .render(&settings, &mut |_| {})
            .with_context(|| format!("warming up {}", method.name()))?;
    }
    Ok(())
}

/// What [`compare`] measured.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    pub reference: Reference,
    pub equal_spp: Vec<Row>,
    /// The budget of the equal-time rows (None where they were skipped).
    pub time_budget: Option<Duration>,
    pub equal_time: Vec<Row>,
}

/// Sets every row's relMSE ratio to the `nee` row's relMSE.
fn fill_ratios(rows: &mut [Row]) {
    let nee = rows
        .iter()
        .find(|r| r.config.method == Method::Nee)
        .map(|r| r.rel_mse)
        .unwrap_or(f64::NAN);
    for r in rows {
        r.rel_mse_vs_nee = r.rel_mse / nee;
    }
}

/// The equal-time budget of a comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EqualTime {
    /// No equal-time renders.
    Skip,
    /// The wall time `nee` took at equal spp.
    NeeTime,
    Budget(Duration),
}

/// What [`compare`] renders.
#[derive(Clone, Debug)]
pub struct Plan {
    /// `nee` is added first where missing.
    pub configs: Vec<Configuration>,
    /// Iterations of every configuration at equal spp.
    pub spp: u32,
    pub equal_time: EqualTime,
}

/// Renders the plan's configurations at equal spp, then at equal time, and scores each
/// against `reference`. `progress` hears what is about to be rendered.
pub fn compare(
    renderer: &mut Renderer,
    base: &RenderSettings,
    plan: &Plan,
    reference: Reference,
    progress: &mut dyn FnMut(&str),
) -> Result<Comparison> {
    reference.check_size(base)?;
    let spp = plan.spp;
    let mut configs: Vec<Configuration> = plan
        .configs
        .iter()
        .copied()
        .filter(|c| c.method != Method::Nee)
        .collect();
    configs.insert(0, Configuration::nee());
    warm_up(renderer, base, &configs)?;

    let mut equal_spp = Vec::new();
    for &c in &configs {
        progress(&format!("{} at {spp} spp", c.label()));
        equal_spp.push(measure(renderer, base, c, Budget::EqualSpp(spp), &reference)?.0);
    }
    fill_ratios(&mut equal_spp);

    let mut rows = Vec::new();
    let budget = match plan.equal_time {
        EqualTime::Skip => None,
        EqualTime::NeeTime => Some(Duration::from_secs_f64(equal_spp[0].wall_s)),
        EqualTime::Budget(t) => Some(t),
    };
    if let Some(t) = budget {
        for &c in &configs {
            progress(&format!("{} for {:.2} s", c.label(), t.as_secs_f64()));
            rows.push(measure(renderer, base, c, Budget::EqualTime(t), &reference)?.0);
        }
        fill_ratios(&mut rows);
    }
    Ok(Comparison {
        width: base.width,
        height: base.height,
        reference,
        equal_spp,
        time_budget: budget,
        equal_time: rows,
    })
}

/// `1.234e-3`: relMSE spans decades.
fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3e}")
    } else {
        "-".into()
    }
}

impl Comparison {
    /// The rows as an aligned text table, one section per budget, with the reference's
    /// provenance and noise floor above.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} x {}, reference: {}{}",
            self.width,
            self.height,
            self.reference.source,
            match self.reference.noise_floor {
                Some(f) => format!(" (its own noise adds ~{} to every relMSE)", sci(f)),
                None => String::new(),
            }
        );
        let header = [
            "method",
            "bias",
            "reuse it.",
            "shading",
            "spp",
            "wall s",
            "gpu ms/it",
            "biggest passes (gpu ms/it)",
            "relMSE",
            "vs nee",
            "lum ratio",
        ];
        let mut sections = vec![("equal spp".to_string(), &self.equal_spp)];
        if let Some(t) = self.time_budget {
            sections.push((
                format!("equal time ({:.2} s)", t.as_secs_f64()),
                &self.equal_time,
            ));
        }
        for (title, rows) in sections {
            let cells: Vec<[String; 11]> = rows
                .iter()
                .map(|r| {
                    let passes = r
                        .passes_by_time()
                        .iter()
                        .take(3)
                        .map(|(n, ms)| format!("{n} {ms:.1}"))
                        .collect::<Vec<_>>()
                        .join(", ");
                    [
                        r.config.method.name().to_string(),
                        r.config.bias_name().to_string(),
                        r.config.reuse_name().to_string(),
                        r.config.shading_name().to_string(),
                        r.spp.to_string(),
                        format!("{:.2}", r.wall_s),
                        format!("{:.1}", r.gpu_ms_per_iteration()),
                        passes,
                        sci(r.rel_mse),
                        format!("{:.4}", r.rel_mse_vs_nee),
                        format!("{:.4}", r.luminance_ratio),
                    ]
                })
                .collect();
            let widths: Vec<usize> = (0..header.len())
                .map(|i| {
                    cells
                        .iter()
                        .map(|c| c[i].len())
                        .chain([header[i].len()])
                        .max()
                        .unwrap_or(0)
                })
                .collect();
            let line = |s: &mut String, cols: &[&str]| {
                let mut l = String::new();
                for (i, c) in cols.iter().enumerate() {
                    // Text left-aligned, numbers right-aligned.
                    if i < 4 || i == 7 {
                        let _ = write!(l, "{c:<w$}  ", w = widths[i]);
                    } else {
                        let _ = write!(l, "{c:>w$}  ", w = widths[i]);
                    }
                }
                let _ = writeln!(s, "{}", l.trim_end());
            };
            let _ = writeln!(s, "\n{title}");
            line(&mut s, &header);
            for c in &cells {
                line(&mut s, &c.each_ref().map(|x| x.as_str()));
            }
        }
        // A render always completes its first iteration: where one iteration outlasts the
        // budget, the equal-time row is not at equal time, and the reader must know.
        if let Some(t) = self.time_budget {
            for r in &self.equal_time {
                if r.wall_s > 1.5 * t.as_secs_f64() {
                    let _ = writeln!(
                        s,
                        "note: {} ran {:.2} s, over the {:.2} s budget: one iteration takes \
                         longer than the budget (give a larger --time-budget)",
                        r.config.label(),
                        r.wall_s,
                        t.as_secs_f64()
                    );
                }
            }
        }
        s
    }

    pub fn to_json(&self) -> serde_json::Value {
        json!({
            "width": self.width,
            "height": self.height,
            "reference": self.reference.to_json(),
            "time_budget_s": self.time_budget.map(|t| t.as_secs_f64()),
            "rows": self.equal_spp.iter().chain(&self.equal_time).map(Row::to_json)
                .collect::<Vec<_>>(),
        })
    }
}

/// Parses `--only` labels into configurations.
pub fn select_configurations(only: &[String]) -> Result<Vec<Configuration>> {
    let all = standard_configurations();
    if only.is_empty() {
        return Ok(all);
    }
    only.iter()
        .map(|label| {
            all.iter()
                .find(|c| c.label() == *label)
                .copied()
                .with_context(|| {
                    format!(
                        "unknown configuration `{label}` in --only: expected one of {}",
                        all.iter().map(|c| c.label()).collect::<Vec<_>>().join(", ")
                    )
                })
        })
        .collect()
}

/// The `compare` subcommand.
pub fn run(args: CompareArgs) -> Result<()> {
    anyhow::ensure!(args.spp >= 1, "--spp must be at least 1");
    anyhow::ensure!(
        args.reference_spp >= 1,
        "--reference-spp must be at least 1"
    );
    let time_budget = match args.time_budget {
        Some(t) => {
            anyhow::ensure!(
                t.is_finite() && t > 0.0,
                "--time-budget must be a positive number of seconds"
            );
            Some(Duration::from_secs_f64(t))
        }
        None => None,
    };
    let configs = select_configurations(&args.only)?;
    let mut base = RenderSettings {
        width: args.width,
        height: args.height,
        seed: args.seed,
        ..Default::default()
    };
    args.resampling.apply(&mut base);
    base.validate()?;

    let scene = cli::load_scene(args.scene.as_deref())?;
    let lights = LightTable::build(&scene);
    let ctx = Arc::new(GpuContext::new()?);
    let mut renderer = Renderer::new(ctx.clone(), &scene, &lights)?;

    let reference = match &args.reference {
        Some(path) => {
            let reference = Reference::read_exr(path)?;
            reference.check_size(&base)?;
            reference
        }
        None => {
            eprintln!(
                "rendering the reference: nee, {} spp at {} x {}",
                args.reference_spp, args.width, args.height
            );
            warm_up(&mut renderer, &base, &[Configuration::nee()])?;
            let (reference, out) = Reference::render(&mut renderer, &base, args.reference_spp)?;
            if let Some(path) = &args.save_reference {
                output::write_exr(path, &out, false)?;
                eprintln!("wrote the reference to {}", path.display());
            }
            reference
        }
    };
    let comparison = compare(
        &mut renderer,
        &base,
        &Plan {
            configs,
            spp: args.spp,
            equal_time: match (args.no_equal_time, time_budget) {
                (true, _) => EqualTime::Skip,
                (false, None) => EqualTime::NeeTime,
                (false, Some(t)) => EqualTime::Budget(t),
            },
        },
        reference,
        &mut |what| eprintln!("rendering {what}"),
    )?;

    println!(
        "scene: {}, adapter: {}",
        args.scene
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "bundled cornell-box".into()),
        ctx.adapter_info.name
    );
    print!("{}", comparison.table());
    if let Some(path) = &args.json {
        let mut value = comparison.to_json();
        value["scene"] = json!(args
            .scene
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "bundled cornell-box".into()));
        value["adapter"] = json!(ctx.adapter_description());
        output::write_atomically(path, |w| {
            serde_json::to_writer_pretty(&mut *w, &value)?;
            Ok(())
        })
        .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(value: f32, n: usize) -> Vec<[f32; 4]> {
        vec![[value, value, value, 1.0]; n]
    }

    #[test]
    fn rel_mse_of_a_planted_error() {
        // Reference 1 everywhere, the test 1.1 in every channel: 0.01 / 1.01.
        let r = rel_mse(&flat(1.1, 16), &flat(1.0, 16));
        assert!((r - 0.01 / 1.01).abs() < 1e-7, "{r}");
        // One wrong channel of one pixel out of 4: reference 2, test 2.5 in red only.
        let reference = flat(2.0, 4);
        let mut test = reference.clone();
        test[3][0] = 2.5;
        let expected = 0.25 / 4.01 / 12.0;
        let r = rel_mse(&test, &reference);
        assert!((r - expected).abs() < 1e-9, "{r} vs {expected}");
        // A black reference: the epsilon alone. Alpha never counts.
        let mut test = flat(0.1, 2);
        test[0][3] = 7.0;
        let r = rel_mse(&test, &flat(0.0, 2));
        assert!((r - 1.0).abs() < 1e-6, "{r}");
        assert_eq!(rel_mse(&reference, &reference), 0.0);
    }

    #[test]
    fn luminance_ratio_of_a_planted_scale() {
        let reference: Vec<[f32; 4]> = (0..10)
            .map(|i| [i as f32, 0.5 * i as f32, 2.0, 1.0])
            .collect();
        let darker: Vec<[f32; 4]> = reference
            .iter()
            .map(|p| [0.8 * p[0], 0.8 * p[1], 0.8 * p[2], p[3]])
            .collect();
        assert!((luminance_ratio(&darker, &reference) - 0.8).abs() < 1e-6);
        // Rec. 709 weights: pure green has luminance 0.7152.
        assert!((mean_luminance(&[[0.0, 1.0, 0.0, 1.0]]) - 0.7152).abs() < 1e-6);
    }

    #[test]
    fn noise_floor_is_variance_over_n() {
        let mean = flat(1.0, 3);
        let variance = vec![[2.02, 2.02, 2.02]; 3];
        let f = reference_noise_floor(&mean, &variance, 100);
        assert!((f - 0.02).abs() < 1e-9, "{f}");
    }

    #[test]
    fn configurations_and_labels() {
        let labels: Vec<String> = standard_configurations()
            .iter()
            .map(|c| c.label())
            .collect();
        assert_eq!(
            labels,
            [
                "nee",
                "ris",
                "restir-none",
                "restir-naive",
                "restir-mis",
                "restir-hmis",
                "restir-pairwise",
                "restir-mis-no-reuse",
                "restir-mis-selected",
                "restir-mis-no-reuse-selected"
            ]
        );
        let base = RenderSettings::default();
        let s = Configuration::restir(BiasMode::Pairwise, false).settings(&base);
        assert_eq!(
            (s.method, s.bias, s.reuse_iterations),
            (Method::Restir, BiasMode::Pairwise, false)
        );
        assert_eq!(
            (
                s.candidates,
                s.spatial_passes,
                s.neighbors,
                s.radius,
                s.m_cap
            ),
            (32, 2, 5, 30.0, 20.0)
        );
        assert!(!Configuration::ris().settings(&base).reuse_iterations);
        let picked = select_configurations(&["ris".into(), "restir-mis-no-reuse".into()]).unwrap();
        assert_eq!(
            picked,
            [
                Configuration::ris(),
                Configuration::restir(BiasMode::Mis, false)
            ]
        );
        assert!(select_configurations(&["restir-bogus".into()]).is_err());
    }
}
