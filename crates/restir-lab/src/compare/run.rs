//! The comparison's orchestration: the warm-up, the reference, one measured render per
//! configuration and budget (the `compare` subcommand around them is the CLI's).

use std::{
    collections::{BTreeMap, BTreeSet},
    time::Duration,
};

use anyhow::{Context, Result};
use restir_gpu::{schedule::schedule, RenderOutput, RenderSettings, Renderer};

use super::{
    blocks::{BlockComparison, BlockImage},
    metrics::{luminance_ratio, rel_mse, standard_errors, Reference},
    plan::{Budget, Configuration, EqualTime, Plan},
};

/// Added to `--seed` for the reference render, so that it is independent of the test renders.
pub const REFERENCE_SEED_OFFSET: u32 = 0x5EED_0000;

impl Reference {
    /// Renders `spp` iterations of `nee` with `base`'s size and seed + [`REFERENCE_SEED_OFFSET`].
    pub fn render(
        renderer: &mut Renderer,
        base: &RenderSettings,
        spp: u32,
    ) -> Result<(Self, RenderOutput)> {
        let settings = RenderSettings {
            seed: base.seed.wrapping_add(REFERENCE_SEED_OFFSET),
            ..Budget::EqualSpp(spp).apply(Configuration::nee().settings(base))
        };
        let out = renderer
            .render(&settings, &mut |_| {})
            .context("rendering the nee reference")?;
        Ok((Self::from_output(&out, settings.seed), out))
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
    /// The render against the reference block by block. The render's standard errors are
    /// its pixels' (from its iterations' variance): for restir, whose spatial reuse
    /// correlates neighbouring pixels, they understate a block's, so its |z| reads high.
    pub blocks: BlockComparison,
}

impl Row {
    /// GPU milliseconds per iteration, all passes.
    pub fn gpu_ms_per_iteration(&self) -> f64 {
        gpu_ms_per_iteration(&self.gpu_ms, self.spp)
    }

    /// The passes by GPU time, biggest first, in ms per iteration.
    pub fn passes_by_time(&self) -> Vec<(&str, f64)> {
        passes_by_time(&self.gpu_ms, self.spp)
    }
}

/// GPU milliseconds per iteration, all passes, of a render's per-pass totals
/// ([`RenderOutput::gpu_ms`]) over its `iterations`.
pub fn gpu_ms_per_iteration(gpu_ms: &BTreeMap<String, f64>, iterations: u32) -> f64 {
    gpu_ms.values().sum::<f64>() / iterations.max(1) as f64
}

/// A render's passes by GPU time ([`RenderOutput::gpu_ms`] over its `iterations`), biggest
/// first, in ms per iteration.
pub fn passes_by_time(gpu_ms: &BTreeMap<String, f64>, iterations: u32) -> Vec<(&str, f64)> {
    let mut passes: Vec<(&str, f64)> = gpu_ms
        .iter()
        .map(|(k, v)| (k.as_str(), v / iterations.max(1) as f64))
        .collect();
    passes.sort_by(|a, b| b.1.total_cmp(&a.1));
    passes
}

/// Renders `config` under `budget` and scores it against `reference`, block by block in
/// blocks of `block` pixels.
pub fn measure(
    renderer: &mut Renderer,
    base: &RenderSettings,
    config: Configuration,
    budget: Budget,
    reference: &Reference,
    block: u32,
) -> Result<(Row, RenderOutput)> {
    reference.check_size(base)?;
    let settings = budget.apply(config.settings(base));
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
        blocks: render_blocks(&out, block, reference),
        settings,
    };
    Ok((row, out))
}

/// The blocks of `block` pixels of a render, their standard errors from its pixels'
/// iterations (independent pixels: nee, ris; restir's reuse correlates them).
pub fn output_blocks(out: &RenderOutput, block: u32) -> BlockImage {
    let se = standard_errors(out);
    BlockImage::from_rgb(out.width, out.height, block, &out.mean, |i| {
        se[i].map(|e| e as f64)
    })
}

/// `out` against `reference` in blocks of `block` pixels.
pub fn render_blocks(out: &RenderOutput, block: u32, reference: &Reference) -> BlockComparison {
    BlockComparison::new(&output_blocks(out, block), &reference.blocks(block))
}

/// Compiles every pipeline the configurations (and `nee`) use by rendering, on an 8 x 8
/// image for two iterations (the second records the reuse across iterations), each
/// configuration whose schedule has a pass not dispatched yet, so that no timed render pays
/// for llvmpipe's compile-at-first-dispatch.
pub fn warm_up(
    renderer: &mut Renderer,
    base: &RenderSettings,
    configs: &[Configuration],
) -> Result<()> {
    let mut dispatched = BTreeSet::new();
    for config in std::iter::once(Configuration::nee()).chain(configs.iter().copied()) {
        let settings = RenderSettings {
            width: 8,
            height: 8,
            ..Budget::EqualSpp(2).apply(config.settings(base))
        };
        let passes: BTreeSet<&str> = (0..settings.spp)
            .flat_map(|i| schedule(&settings, i))
            .filter_map(|step| step.pass().map(|p| p.name))
            .collect();
        if passes.is_subset(&dispatched) {
            continue;
        }
        renderer
            .render(&settings, &mut |_| {})
            .with_context(|| format!("warming up {}", config.label()))?;
        dispatched.extend(passes);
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
        .find(|r| r.config == Configuration::nee())
        .map_or(f64::NAN, |r| r.rel_mse);
    for r in rows {
        r.rel_mse_vs_nee = r.rel_mse / nee;
    }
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
        .filter(|&c| c != Configuration::nee())
        .collect();
    configs.insert(0, Configuration::nee());
    warm_up(renderer, base, &configs)?;

    let mut equal_spp = Vec::new();
    for &c in &configs {
        progress(&format!("{} at {spp} spp", c.label()));
        equal_spp.push(
            measure(
                renderer,
                base,
                c,
                Budget::EqualSpp(spp),
                &reference,
                plan.block,
            )?
            .0,
        );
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
            rows.push(
                measure(
                    renderer,
                    base,
                    c,
                    Budget::EqualTime(t),
                    &reference,
                    plan.block,
                )?
                .0,
            );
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
