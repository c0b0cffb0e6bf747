//! `restir bench-equal-time`: the command line over the lab's bench
//! ([`restir_lab::bench_equal_time`]: the estimators against Mitsuba 3 at equal wall time),
//! and the parsing of its methods' `restir render` arguments.

use std::{path::PathBuf, time::Duration};

use anyhow::{Context, Result};
use clap::{Args, CommandFactory, Parser, ValueEnum};
use restir_lab::bench_equal_time::{
    self as lab, bench, Common, EqualTimeBench, MethodArg, Prepared, Scenes,
};
use restir_lab::mitsuba::Mitsuba;

use crate::args::{OrAuto, RenderArgs, RenderCommand};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SceneSet {
    /// The bundled 400-light stage, and the held-out 10k- and 100k-emitter cities.
    HeldOut,
    /// The bundled stage and street city, and the tuning 10k- and 100k-emitter cities.
    Tuning,
}

#[derive(Args, Debug)]
pub struct BenchEqualTimeArgs {
    /// The scenes: held-out (for reporting; its city seeds are never tuned on) or tuning.
    #[arg(long, value_enum, default_value_t = SceneSet::HeldOut)]
    pub set: SceneSet,
    /// Bench these scene files instead of a set (repeatable; exactly Lambertian, as the
    /// Mitsuba converter requires).
    #[arg(long = "scene", value_name = "FILE")]
    pub scenes: Vec<PathBuf>,
    #[arg(long, default_value_t = 256)]
    pub width: u32,
    #[arg(long, default_value_t = 256)]
    pub height: u32,
    /// Mitsuba's samples per pixel; their render time is every method's budget.
    #[arg(long, default_value_t = 256)]
    pub mitsuba_spp: u32,
    /// Samples per pixel of the Mitsuba reference.
    #[arg(long, default_value_t = 4096)]
    pub reference_spp: u32,
    /// Independent passes of the reference (its standard error; at least 2, dividing
    /// --reference-spp).
    #[arg(long, default_value_t = 16)]
    pub reference_passes: u32,
    /// Where the references and generated scenes are kept between runs.
    #[arg(long, default_value = "target/bench-equal-time")]
    pub cache: PathBuf,
    /// A method to render, NAME='RESTIR RENDER ARGS' (repeatable; replaces the default list:
    /// nee, ris and restir with their defaults, nee with --light-sampler power and restir
    /// with --candidates 8 --bsdf-candidates 0, its previous defaults). The bench gives the size, seed and time budget; a method's own --spp
    /// caps its iterations.
    #[arg(long = "method", value_name = "NAME=ARGS")]
    pub methods: Vec<MethodArg>,
    /// The most iterations of a method's equal-time render.
    #[arg(long, default_value_t = 1 << 20)]
    pub max_spp: u32,
    /// Seed of the renders (Mitsuba's and restir's; the reference uses seed + 1000).
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Only render (and cache) the references, then stop: the long untimed part, e.g. while
    /// the machine is busy, before a timed run on a quiet one.
    #[arg(long)]
    pub references_only: bool,
    /// Also write the results as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// The Python with Mitsuba 3 (scripts/ensure-mitsuba.sh).
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// The glTF -> Mitsuba converter and renderer.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/mitsuba_reference.py"))]
    pub mitsuba_script: PathBuf,
    /// A Mitsuba variant to time (repeatable; replaces the default list): T is the fastest
    /// time of those that render, and one that fails (llvm_ad_rgb without a usable libLLVM)
    /// is reported and left out. The reference renders in the script's variant (scalar_rgb).
    #[arg(long = "mitsuba-variant", value_name = "VARIANT",
          default_values_t = lab::DEFAULT_VARIANTS.map(String::from))]
    pub mitsuba_variants: Vec<String>,
}

impl SceneSet {
    fn lab(self) -> lab::SceneSet {
        match self {
            SceneSet::HeldOut => lab::SceneSet::HeldOut,
            SceneSet::Tuning => lab::SceneSet::Tuning,
        }
    }
}

impl BenchEqualTimeArgs {
    fn check(&self) -> Result<()> {
        anyhow::ensure!(
            self.width >= 1 && self.height >= 1,
            "--width and --height must be at least 1"
        );
        anyhow::ensure!(self.mitsuba_spp >= 1, "--mitsuba-spp must be at least 1");
        anyhow::ensure!(
            self.reference_passes >= 2 && self.reference_spp.is_multiple_of(self.reference_passes),
            "--reference-passes must be at least 2 and divide --reference-spp"
        );
        anyhow::ensure!(self.max_spp >= 1, "--max-spp must be at least 1");
        anyhow::ensure!(
            !self.mitsuba_variants.is_empty()
                && self
                    .mitsuba_variants
                    .iter()
                    .all(|v| !v.is_empty() && !v.contains(char::is_whitespace)),
            "--mitsuba-variant must name a variant (one word)"
        );
        let mut variants: Vec<&str> = self.mitsuba_variants.iter().map(String::as_str).collect();
        variants.sort_unstable();
        if let Some(w) = variants.windows(2).find(|w| w[0] == w[1]) {
            anyhow::bail!("--mitsuba-variant {} is given twice", w[0]);
        }
        let mut names: Vec<&str> = self.methods.iter().map(|m| m.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            anyhow::bail!("two methods are named {}", w[0]);
        }
        Ok(())
    }

    /// The lab's bench of these arguments (checked).
    pub fn bench(&self) -> Result<EqualTimeBench> {
        self.check()?;
        Ok(EqualTimeBench {
            scenes: if self.scenes.is_empty() {
                Scenes::Set {
                    set: self.set.lab(),
                    assets: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets"),
                }
            } else {
                Scenes::Files(self.scenes.clone())
            },
            width: self.width,
            height: self.height,
            mitsuba_spp: self.mitsuba_spp,
            reference_spp: self.reference_spp,
            reference_passes: self.reference_passes,
            cache: self.cache.clone(),
            methods: self.methods.clone(),
            max_spp: self.max_spp,
            seed: self.seed,
            references_only: self.references_only,
            mitsuba: Mitsuba::new(self.python.clone(), self.mitsuba_script.clone()),
            mitsuba_variants: self.mitsuba_variants.clone(),
        })
    }
}

/// Whether `restir render` takes the option `--LONG`.
pub fn render_accepts(long: &str) -> bool {
    RenderCommand::command()
        .get_arguments()
        .any(|a| a.get_long() == Some(long))
}

/// A method's settings for the bench's image: `restir render`'s parser over the method's
/// arguments after the bench's own (size, seed, iteration cap, time budget). A method that
/// sets those itself is an error (clap's "cannot be used multiple times"), but for `--spp`:
/// its own cap on the iterations (e.g. a planted 1-iteration method). The lab's
/// [`restir_lab::bench_equal_time::Prepare`].
pub fn prepare(method: &MethodArg, common: Common, budget: Duration) -> Result<Prepared> {
    let mut argv: Vec<String> = vec!["restir render".into()];
    // A method may cap its own iterations (--spp), below the budget's.
    let own_spp = method
        .args
        .iter()
        .any(|a| a == "--spp" || a.starts_with("--spp="));
    for (k, v) in [
        ("--width", common.width.to_string()),
        ("--height", common.height.to_string()),
        ("--seed", common.seed.to_string()),
        ("--spp", common.max_spp.to_string()),
        ("--time-budget", format!("{}", budget.as_secs_f64())),
    ] {
        if k == "--spp" && own_spp {
            continue;
        }
        argv.push(k.into());
        argv.push(v);
    }
    argv.extend(method.args.iter().cloned());
    let args = parse_render(&argv).with_context(|| {
        format!(
            "method {}: restir render {}",
            method.name,
            method.args.join(" ")
        )
    })?;
    anyhow::ensure!(
        args.scene.is_none(),
        "method {}: give no scene in its arguments (the bench renders its own)",
        method.name
    );
    anyhow::ensure!(
        args.transport.environment()?.is_none(),
        "method {}: an environment light is not supported by the bench",
        method.name
    );
    let settings = args
        .settings()
        .with_context(|| format!("method {}", method.name))?;
    anyhow::ensure!(
        settings.region.is_none(),
        "method {}: the bench renders whole images (no --region / --tile)",
        method.name
    );
    Ok(Prepared {
        method: method.clone(),
        settings,
        bvh: match args.bvh.layout {
            OrAuto::Value(layout) => Some(layout),
            OrAuto::Auto => None,
        },
    })
}

/// `restir render`'s arguments from `argv` (which starts with the program name).
fn parse_render(argv: &[String]) -> Result<RenderArgs> {
    RenderCommand::try_parse_from(argv)
        .map(|c| c.args)
        .map_err(|e| anyhow::anyhow!("{e}"))
}

/// The subcommand: the table on stdout, and the JSON.
pub fn run(args: BenchEqualTimeArgs) -> Result<()> {
    let report = bench(&args.bench()?, &prepare)?;
    if args.references_only {
        return Ok(());
    }
    crate::output::print_report(&report.markdown(), args.json.as_deref(), &report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::str::FromStr as _;

    #[test]
    fn methods_are_prepared_by_the_render_parser_and_bad_ones_are_errors() {
        let m = MethodArg::from_str("bad=--method nee  --nee-strategy bsdf").unwrap();
        let common = Common {
            width: 16,
            height: 16,
            seed: 1,
            max_spp: 100,
        };
        let t = Duration::from_millis(100);
        let p = prepare(&m, common, t).unwrap();
        assert_eq!((p.settings.width, p.settings.time_budget), (16, Some(t)));
        assert_eq!(p.bvh, None);
        let twice: MethodArg = "w=--width 8".parse().unwrap();
        let err = prepare(&twice, common, t).err().unwrap();
        assert!(format!("{err:#}").contains("--width"), "{err:#}");
        let one: MethodArg = "one=--method nee --spp 1".parse().unwrap();
        let p = prepare(&one, common, t).unwrap();
        assert_eq!((p.settings.spp, p.settings.time_budget), (1, Some(t)));
        let unknown: MethodArg = "u=--no-such-flag".parse().unwrap();
        assert!(prepare(&unknown, common, t).is_err());
        assert!(render_accepts("nee-strategy") && !render_accepts("no-such-flag"));
        let bvh2: MethodArg = "b=--method nee --bvh bvh2".parse().unwrap();
        assert!(prepare(&bvh2, common, t).unwrap().bvh.is_some());
    }

    #[test]
    fn the_mitsuba_variants_default_to_llvm_and_scalar_and_a_repeated_one_is_an_error() {
        #[derive(clap::Parser)]
        struct Command {
            #[command(flatten)]
            args: BenchEqualTimeArgs,
        }
        let parse = |extra: &[&str]| {
            let argv = ["bench-equal-time"].iter().chain(extra);
            <Command as clap::Parser>::try_parse_from(argv)
                .unwrap()
                .args
                .bench()
        };
        assert_eq!(
            parse(&[]).unwrap().mitsuba_variants,
            ["llvm_ad_rgb", "scalar_rgb"]
        );
        let one = parse(&["--mitsuba-variant", "scalar_rgb"]).unwrap();
        assert_eq!(one.mitsuba_variants, ["scalar_rgb"]);
        assert_eq!(
            one.mitsuba.variant, None,
            "the reference keeps the script's variant"
        );
        let twice = [
            "--mitsuba-variant",
            "scalar_rgb",
            "--mitsuba-variant",
            "scalar_rgb",
        ];
        let err = parse(&twice).err().unwrap();
        assert!(format!("{err:#}").contains("given twice"), "{err:#}");
        assert!(parse(&["--mitsuba-variant", "a b"]).is_err());
    }
}
