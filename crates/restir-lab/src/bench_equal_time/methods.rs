//! The methods the bench renders: `--method NAME='ARGS'` (restir render arguments), the
//! default list, and their in-process renders at a time budget (the arguments' parsing is
//! the caller's: [`Prepare`]).

use std::{path::Path, str::FromStr, sync::Arc, time::Duration};

use anyhow::{Context, Result};
use restir_gpu::constants::BvhLayout;
use restir_gpu::{GpuContext, RenderOutput, RenderSettings, Renderer};
use restir_scene::{lights::LightTable, Scene};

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

/// A method ready to render: its settings for the bench's image. They come from the caller's
/// [`Prepare`] (the CLI: `restir render`'s parser over the method's arguments after the
/// bench's own, size, seed, iteration cap and time budget, where a method that sets those
/// itself is an error, but for `--spp`: its own cap on the iterations).
#[derive(Clone, Debug)]
pub struct Prepared {
    pub method: MethodArg,
    pub settings: RenderSettings,
    /// The BVH layout the method asks for; None: the device's choice
    /// ([`GpuContext::auto_bvh_layout`]).
    pub bvh: Option<BvhLayout>,
}

/// What the bench fixes for every method.
#[derive(Clone, Copy, Debug)]
pub struct Common {
    pub width: u32,
    pub height: u32,
    pub seed: u32,
    pub max_spp: u32,
}

/// How a method's arguments become its settings, for the bench's image and a time budget:
/// the lab does not parse render arguments itself (the CLI does, `restir render`'s parser).
pub type Prepare<'a> = dyn Fn(&MethodArg, Common, Duration) -> Result<Prepared> + 'a;

impl Prepared {
    /// The layout on `ctx`.
    pub fn layout(&self, ctx: &GpuContext) -> BvhLayout {
        self.bvh.unwrap_or_else(|| ctx.auto_bvh_layout().0)
    }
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
        let scene = crate::files::load_scene(path)?;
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
        let layout = m.layout(&self.ctx);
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
            let layout = m.layout(&self.ctx);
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
        let names: Vec<String> = default_methods().into_iter().map(|m| m.name).collect();
        assert_eq!(
            names,
            ["nee", "nee-power", "ris", "restir", "restir-8-no-bsdf"]
        );
    }
}
