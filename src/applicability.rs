//! Which of `restir render`'s options apply to which render, and a warning that names those the
//! user gave that do not: `--bias pairwise --method nee` renders nee, which never reads
//! `--bias`, and says so instead of ignoring it silently.
//!
//! The rule is one table, [`CONDITIONAL`]: an option (by its clap id) and what it needs of the
//! render to have any effect ([`Needs`]), read from how the renderer uses each setting
//! (`restir_gpu::settings`, `renderer.rs` and the shaders). An option not in the table applies
//! to every render. Only options given on the command line count ([`Given`]); defaults never
//! warn.

use std::collections::BTreeSet;

use clap::parser::ValueSource;
use restir_gpu::{Method, RenderSettings};

use crate::args::RenderArgs;

/// The options given on the command line (clap's ids: the long name with `_` for `-`), not
/// those left at their defaults.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Given(BTreeSet<String>);

impl Given {
    /// The options of `matches` (one subcommand's) whose value came from the command line.
    pub fn from_matches(matches: &clap::ArgMatches) -> Given {
        Given(
            matches
                .ids()
                .filter(|id| matches.value_source(id.as_str()) == Some(ValueSource::CommandLine))
                .map(|id| id.as_str().to_owned())
                .collect(),
        )
    }

    pub fn contains(&self, id: &str) -> bool {
        self.0.contains(id)
    }
}

/// What an option needs of the render to have any effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Needs {
    /// RIS candidates: ris or restir.
    Candidates,
    /// restir.
    Restir,
    /// restir with a reuse pass: spatial passes, or reuse across iterations or frames (the
    /// neighbourhood of both).
    RestirReuse,
    /// restir that reuses a history: across iterations or frames (the cap on its M).
    RestirHistory,
    /// restir with a bias mode that can shade the inputs (not none or post-mis, which always
    /// shade the selected sample).
    RestirShading,
    /// nee, or the path tracer's vertices (--max-depth 2 or more).
    NeeOrPaths,
    /// Russian roulette: paths that reach vertex --rr-start (--max-depth >= --rr-start).
    Roulette,
    /// An environment light: --env or --env-color.
    Environment,
    /// An environment map (--env): a constant one does not turn.
    EnvironmentMap,
    /// --frames.
    Frames,
    /// --orbit.
    Orbit,
    /// restir with --frames (reuse across frames).
    RestirFrames,
}

/// Every option of `restir render` that applies only to some renders, and what it needs, in
/// the order of `--help` (the warnings name them in this order). A new option that some
/// renders ignore is one line here.
pub const CONDITIONAL: &[(&str, Needs)] = &[
    ("bias", Needs::Restir),
    ("visibility", Needs::Restir),
    ("reuse_iterations", Needs::Restir),
    ("no_reuse_iterations", Needs::Restir),
    ("shading", Needs::RestirShading),
    ("nee_strategy", Needs::NeeOrPaths),
    ("candidates", Needs::Candidates),
    ("bsdf_candidates", Needs::Restir),
    ("light_tiles", Needs::Restir),
    ("spatial_passes", Needs::Restir),
    ("neighbors", Needs::RestirReuse),
    ("radius", Needs::RestirReuse),
    ("m_cap", Needs::RestirHistory),
    ("rr_start", Needs::Roulette),
    ("env_scale", Needs::Environment),
    ("env_rotation", Needs::EnvironmentMap),
    ("fps", Needs::Frames),
    ("orbit_elevation", Needs::Orbit),
    ("no_temporal", Needs::RestirFrames),
];

/// What the render is, as far as [`Needs`] asks.
pub struct Render<'a> {
    /// The final settings (with reuse across frames resolved for --frames).
    pub settings: &'a RenderSettings,
    pub env_map: bool,
    pub env_color: bool,
    pub frames: bool,
    pub orbit: bool,
}

impl<'a> Render<'a> {
    /// The render of `args` with `settings`.
    pub fn of(args: &RenderArgs, settings: &'a RenderSettings) -> Render<'a> {
        Render {
            settings,
            env_map: args.transport.env.is_some(),
            env_color: args.transport.env_color.is_some(),
            frames: args.animation.frames.is_some(),
            orbit: args.animation.orbit.is_some(),
        }
    }
}

impl Needs {
    /// None where the need is met; else why the option does not apply, as the end of "--x
    /// does not apply ...".
    pub fn unmet(self, r: &Render) -> Option<String> {
        let s = r.settings;
        let method = s.method.name();
        let restir = s.method.restir_settings();
        let restir_only = || Some(format!("to --method {method} (restir only)"));
        let reuses_history = s.reuses_iterations();
        match self {
            Needs::Candidates => matches!(s.method, Method::Nee)
                .then(|| format!("to --method {method} (ris and restir only)")),
            Needs::Restir => restir.is_none().then(restir_only).flatten(),
            Needs::RestirReuse => match restir {
                None => restir_only(),
                Some(r) if r.spatial_passes == 0 && !reuses_history => Some(
                    "to restir without reuse (--spatial-passes 0, no reuse across iterations \
                     or frames)"
                        .into(),
                ),
                Some(_) => None,
            },
            Needs::RestirHistory => match restir {
                None => restir_only(),
                Some(_) if !reuses_history => Some(
                    "to restir without reuse across iterations or frames (--reuse-iterations, \
                     or --frames with temporal reuse)"
                        .into(),
                ),
                Some(_) => None,
            },
            Needs::RestirShading => match restir {
                None => restir_only(),
                Some(r) if !r.shades_inputs() => Some(format!(
                    "with --bias {} (it always shades the selected sample)",
                    r.bias
                )),
                Some(_) => None,
            },
            Needs::NeeOrPaths => (!matches!(s.method, Method::Nee) && s.max_depth < 2).then(|| {
                format!(
                    "to --method {method} with --max-depth 1 (nee only, or the path tracer's \
                     vertices with --max-depth 2 or more)"
                )
            }),
            Needs::Roulette => (s.max_depth < s.rr_start).then(|| {
                format!(
                    "with --max-depth {} (paths end before vertex {}, where Russian roulette \
                     would start)",
                    s.max_depth, s.rr_start
                )
            }),
            Needs::Environment | Needs::EnvironmentMap if !r.env_map && !r.env_color => {
                Some("without an environment light (--env or --env-color)".into())
            }
            Needs::Environment => None,
            Needs::EnvironmentMap => (!r.env_map).then(|| {
                "to a constant environment (--env-color; only a map, --env, turns)".into()
            }),
            Needs::Frames => (!r.frames).then(|| "without --frames".into()),
            Needs::Orbit => (!r.orbit).then(|| "without --orbit".into()),
            Needs::RestirFrames => match restir {
                None => restir_only(),
                Some(_) if !r.frames => Some("without --frames".into()),
                Some(_) => None,
            },
        }
    }
}

/// `--x-y` of the clap id `x_y`.
fn flag(id: &str) -> String {
    format!("--{}", id.replace('_', "-"))
}

/// The warnings (without `warning: `) about the options in `given` that do not apply to `r`:
/// one line per reason, naming the options in the table's order, e.g. `--bias, --neighbors do
/// not apply to --method nee (restir only); ignored`.
pub fn warnings(given: &Given, r: &Render) -> Vec<String> {
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for (id, needs) in CONDITIONAL {
        if !given.contains(id) {
            continue;
        }
        let Some(why) = needs.unmet(r) else {
            continue;
        };
        match groups.iter_mut().find(|(w, _)| *w == why) {
            Some((_, flags)) => flags.push(flag(id)),
            None => groups.push((why, vec![flag(id)])),
        }
    }
    groups
        .into_iter()
        .map(|(why, flags)| {
            let verb = if flags.len() == 1 { "does" } else { "do" };
            format!("{} {verb} not apply {why}; ignored", flags.join(", "))
        })
        .collect()
}

/// Prints [`warnings`] on stderr, one line each.
pub fn warn(given: &Given, r: &Render) {
    for w in warnings(given, r) {
        eprintln!("warning: {w}");
    }
}

#[cfg(test)]
mod tests {
    use clap::{CommandFactory, FromArgMatches};

    use super::*;
    use crate::args::RenderCommand;

    /// The warnings of `restir render ARGS` (a still, or --frames's settings with temporal
    /// reuse as `frames` resolves it).
    fn warned(args: &[&str]) -> Vec<String> {
        let argv = ["restir"].iter().chain(args);
        let matches = RenderCommand::command().try_get_matches_from(argv).unwrap();
        let args = RenderCommand::from_arg_matches(&matches).unwrap().args;
        let mut settings = args.settings().unwrap();
        let restir = settings.method.restir_settings().is_some();
        settings.temporal = args.animation.temporal(restir, settings.region.is_none());
        warnings(
            &Given::from_matches(&matches),
            &Render::of(&args, &settings),
        )
    }

    #[test]
    fn every_option_in_the_table_is_one_of_renders() {
        let command = RenderCommand::command();
        for (id, _) in CONDITIONAL {
            let arg = command
                .get_arguments()
                .find(|a| a.get_id() == *id)
                .unwrap_or_else(|| panic!("{id} is not an option of restir render"));
            assert_eq!(arg.get_long().map(|l| format!("--{l}")), Some(flag(id)));
        }
    }

    #[test]
    fn defaults_never_warn() {
        assert_eq!(warned(&[]), Vec::<String>::new());
        for method in ["nee", "ris", "restir"] {
            assert_eq!(
                warned(&["--method", method]),
                Vec::<String>::new(),
                "{method}"
            );
        }
    }

    #[test]
    fn restir_options_warn_for_nee_and_ris() {
        assert_eq!(
            warned(&["--method", "nee", "--bias", "pairwise", "--neighbors", "4"]),
            ["--bias, --neighbors do not apply to --method nee (restir only); ignored"]
        );
        let all = [
            "--bsdf-candidates=2",
            "--light-tiles=false",
            "--spatial-passes=2",
            "--neighbors=3",
            "--radius=10",
            "--bias=mis",
            "--visibility=reuse",
            "--reuse-iterations",
            "--m-cap=5",
            "--shading=inputs",
        ];
        let w = warned(&[&["--method=ris"][..], &all].concat());
        assert_eq!(w.len(), 1, "{w:?}");
        for option in all {
            let name = option.split('=').next().unwrap();
            assert!(w[0].contains(name), "{name} in {w:?}");
        }
        assert!(w[0].contains("--method ris (restir only)"), "{w:?}");
        assert_eq!(
            warned(&["--method=nee", "--candidates=4"]),
            ["--candidates does not apply to --method nee (ris and restir only); ignored"]
        );
    }

    #[test]
    fn options_that_apply_do_not_warn() {
        let none: Vec<String> = Vec::new();
        assert_eq!(warned(&["--bias=mis", "--neighbors=3", "--radius=5"]), none);
        assert_eq!(warned(&["--method=ris", "--candidates=4"]), none);
        assert_eq!(warned(&["--method=nee", "--nee-strategy=light"]), none);
        assert_eq!(warned(&["--nee-strategy=light", "--max-depth=2"]), none);
        assert_eq!(warned(&["--max-depth=4", "--rr-start=4"]), none);
        assert_eq!(warned(&["--reuse-iterations", "--m-cap=5"]), none);
        // Light tiles apply with either sampler (the BVH's are block tiles).
        assert_eq!(
            warned(&["--light-tiles=false", "--light-sampler=bvh"]),
            none
        );
        assert_eq!(warned(&["--shading=inputs", "--bias=mis"]), none);
        assert_eq!(warned(&["--env-color=1,1,1", "--env-scale=2"]), none);
        assert_eq!(warned(&["--frames=0", "--fps=24", "--no-temporal"]), none);
        // Reuse across frames reuses a history, so --m-cap applies with --frames.
        assert_eq!(warned(&["--frames=0..1", "--m-cap=5"]), none);
    }

    #[test]
    fn conditions_beyond_the_method() {
        let one = |args: &[&str]| {
            let w = warned(args);
            assert_eq!(w.len(), 1, "{args:?}: {w:?}");
            w[0].clone()
        };
        assert!(one(&["--nee-strategy=bsdf"])
            .starts_with("--nee-strategy does not apply to --method restir with --max-depth 1"));
        assert!(one(&["--rr-start=5"]).starts_with("--rr-start does not apply with --max-depth 1"));
        assert!(one(&["--rr-start=5", "--max-depth=4"]).contains("--max-depth 4"));
        assert!(one(&["--m-cap=5"]).contains("without reuse across iterations or frames"));
        assert!(one(&["--spatial-passes=0", "--radius=5"]).contains("without reuse"));
        assert!(one(&["--shading=inputs", "--bias=none"]).contains("--bias none"));
        assert_eq!(
            one(&["--env-scale=2", "--env-rotation=90"]),
            "--env-scale, --env-rotation do not apply without an environment light (--env or \
             --env-color); ignored"
        );
        assert!(one(&["--env-color=1,1,1", "--env-rotation=90"]).contains("constant"));
        assert_eq!(
            one(&["--fps=24"]),
            "--fps does not apply without --frames; ignored"
        );
        assert!(one(&["--orbit-elevation=10"]).contains("without --orbit"));
        assert!(one(&["--frames=0", "--method=nee", "--no-temporal"]).contains("restir only"));
    }
}
