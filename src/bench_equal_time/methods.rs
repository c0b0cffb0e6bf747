//! The methods the bench renders: `--method NAME='ARGS'` (restir render arguments), the
//! default list, and their in-process renders at a time budget.

use std::{path::Path, str::FromStr, sync::Arc, time::Duration};

use anyhow::{Context, Result};
use clap::{CommandFactory, Parser};
use restir_gpu::constants::BvhLayout;
use restir_gpu::{GpuContext, RenderOutput, RenderSettings, Renderer};
use restir_scene::{lights::LightTable, Scene};

use crate::args::{BvhArgs, RenderArgs, RenderCommand};

/// One method: a name (a row of the table) and the `restir render` arguments that select it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MethodArg {
    pub name: String,
    pub args: Vec<String>,
}

impl FromStr for MethodArg {
    type Err = String;

    /// `NAME=ARGS`: ARGS split at white space (no quoting).
    fn from_str(s: &str) -> Result<Self, String> {
        let (name, args) = s
            .split_once('=')
            .ok_or_else(|| format!("a method is NAME='RENDER ARGS', not {s:?}"))?;
        let name = name.trim();
        if name.is_empty() || name.contains('|') || name.contains(char::is_whitespace) {
            return Err(format!(
                "a method's name is one word without '|', not {name:?}"
            ));
        }
        Ok(Self {
            name: name.into(),
            args: args.split_whitespace().map(String::from).collect(),
        })
    }
}

/// Whether `restir render` takes the option `--LONG`.
pub fn render_accepts(long: &str) -> bool {
    RenderCommand::command()
        .get_arguments()
        .any(|a| a.get_long() == Some(long))
}

/// The default methods: nee, ris and restir with their defaults, and beside them nee with
/// the power pmf and restir with its previous defaults (8 light candidates, no BSDF one), which
/// the defaults replaced.
pub fn default_methods() -> Vec<MethodArg> {
    [
        ("nee", "--method nee"),
        ("nee-power", "--method nee --light-sampler power"),
        ("ris", "--method ris"),
        ("restir", "--method restir"),
        (
            "restir-8-no-bsdf",
            "--method restir --candidates 8 --bsdf-candidates 0",
        ),
    ]
    .into_iter()
    .map(|(n, a)| MethodArg::from_str(&format!("{n}={a}")).expect("valid default"))
    .collect()
}

/// A method's settings for the bench's image: `restir render`'s parser over the method's
/// arguments after the bench's own (size, seed, iteration cap, time budget). A method that
/// sets those itself is an error (clap's "cannot be used multiple times"), but for `--spp`:
/// its own cap on the iterations (e.g. a planted 1-iteration method).
pub struct Prepared {
    pub method: MethodArg,
    pub settings: RenderSettings,
    /// `--bvh`, resolved on the bench's device.
    pub bvh: BvhArgs,
}

/// What the bench fixes for every method.
#[derive(Clone, Copy, Debug)]
pub struct Common {
    pub width: u32,
    pub height: u32,
    pub seed: u32,
    pub max_spp: u32,
}

impl Prepared {
    pub fn new(method: &MethodArg, common: Common, budget: Duration) -> Result<Self> {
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
        Ok(Self {
            method: method.clone(),
            settings,
            bvh: args.bvh,
        })
    }
}

/// `restir render`'s arguments from `argv` (which starts with the program name).
fn parse_render(argv: &[String]) -> Result<RenderArgs> {
    RenderCommand::try_parse_from(argv)
        .map(|c| c.args)
        .map_err(|e| anyhow::anyhow!("{e}"))
}

/// Renderers of one scene, one per BVH layout the methods ask for.
pub struct SceneRenderers {
    ctx: Arc<GpuContext>,
    scene: Scene,
    lights: LightTable,
    renderers: Vec<(BvhLayout, Renderer)>,
}

impl SceneRenderers {
    pub fn load(ctx: Arc<GpuContext>, path: &Path) -> Result<Self> {
        let scene = crate::scene::load_scene(Some(path))?;
        let lights = LightTable::build(&scene);
        Ok(Self {
            ctx,
            scene,
            lights,
            renderers: Vec::new(),
        })
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The renderer of the method's BVH layout.
    pub fn renderer_for(&mut self, m: &Prepared) -> Result<&mut Renderer> {
        let layout = m.bvh.resolve(&self.ctx).0;
        self.renderer(layout)
    }

    fn renderer(&mut self, layout: BvhLayout) -> Result<&mut Renderer> {
        let i = match self.renderers.iter().position(|(l, _)| *l == layout) {
            Some(i) => i,
            None => {
                let r = Renderer::with_bvh(self.ctx.clone(), &self.scene, &self.lights, layout)?;
                self.renderers.push((layout, r));
                self.renderers.len() - 1
            }
        };
        Ok(&mut self.renderers[i].1)
    }

    /// Renders every method once at 8 x 8, 2 iterations, so that lavapipe has compiled every
    /// pipeline (at its first dispatch) before anything is timed.
    pub fn warm_up(&mut self, methods: &[Prepared]) -> Result<()> {
        for m in methods {
            let settings = RenderSettings {
                width: 8,
                height: 8,
                spp: 2,
                time_budget: None,
                ..m.settings.clone()
            };
            let layout = m.bvh.resolve(&self.ctx).0;
            self.renderer(layout)?
                .render(&settings, &mut |_| {})
                .with_context(|| format!("warming up {}", m.method.name))?;
        }
        Ok(())
    }

    /// The method's timed render.
    pub fn render(&mut self, m: &Prepared) -> Result<RenderOutput> {
        self.renderer_for(m)?
            .render(&m.settings, &mut |_| {})
            .with_context(|| format!("rendering {}", m.method.name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_args_parse_and_bad_ones_are_errors() {
        let m: MethodArg = "bad=--method nee  --nee-strategy bsdf".parse().unwrap();
        assert_eq!(m.name, "bad");
        assert_eq!(m.args, ["--method", "nee", "--nee-strategy", "bsdf"]);
        assert!("nee".parse::<MethodArg>().is_err());
        assert!("=--method nee".parse::<MethodArg>().is_err());
        assert!("a|b=--method nee".parse::<MethodArg>().is_err());
        let common = Common {
            width: 16,
            height: 16,
            seed: 1,
            max_spp: 100,
        };
        let t = Duration::from_millis(100);
        let p = Prepared::new(&m, common, t).unwrap();
        assert_eq!((p.settings.width, p.settings.time_budget), (16, Some(t)));
        let twice: MethodArg = "w=--width 8".parse().unwrap();
        let err = Prepared::new(&twice, common, t).err().unwrap();
        assert!(format!("{err:#}").contains("--width"), "{err:#}");
        let one: MethodArg = "one=--method nee --spp 1".parse().unwrap();
        let p = Prepared::new(&one, common, t).unwrap();
        assert_eq!((p.settings.spp, p.settings.time_budget), (1, Some(t)));
        let unknown: MethodArg = "u=--no-such-flag".parse().unwrap();
        assert!(Prepared::new(&unknown, common, t).is_err());
        assert!(render_accepts("nee-strategy") && !render_accepts("no-such-flag"));
        let names: Vec<String> = default_methods().into_iter().map(|m| m.name).collect();
        assert_eq!(
            names,
            ["nee", "nee-power", "ris", "restir", "restir-8-no-bsdf"]
        );
    }
}
