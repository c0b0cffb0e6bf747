//! The Python keywords of a render: `restir render`'s options, read from its clap definition
//! (`restir::args::RenderCommand`), so that a keyword has the option's name in snake case,
//! its default and its validation by construction. A call's keywords become the command line
//! `--kebab-case value ...`, which the CLI's own parser reads.

use clap::{ArgAction, CommandFactory, FromArgMatches};
use pyo3::{
    prelude::*,
    types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyRange, PyString, PyTuple},
};
use restir::{
    applicability::Given,
    args::{RenderArgs, RenderCommand},
};

use crate::SettingsError;

/// The options of `restir render` that are not keywords: the files it writes (a Python
/// render returns its image, AOVs and statistics instead).
pub const NOT_KEYWORDS: [&str; 3] = ["output", "png", "stats-json"];

/// How a keyword becomes command-line arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A flag (`--aovs`): True gives it, False does not.
    Flag,
    /// A flag with a `--no-` form (`--reuse-iterations`, `--no-reuse-iterations`): True gives
    /// the flag, False its `--no-` form, None (the default) neither.
    Paired,
    /// An option with a value (`--width 64`).
    Value,
}

/// One keyword: the CLI option it is, and what the Python side shows of it.
#[derive(Clone, Debug)]
pub struct Keyword {
    /// The option's long name (`max-depth`); the keyword is it in snake case.
    pub long: String,
    pub kind: Kind,
    /// The type in Python: int, float, bool, str, path, color (R,G,B), region
    /// (X0,Y0,X1,Y1) or frames (A..B).
    pub py_type: &'static str,
    /// The CLI's default as it writes it (None: unset).
    pub default: Option<String>,
    /// The values it takes, where clap knows them (enums).
    pub choices: Vec<String>,
    /// The option's help text (clap's).
    pub help: String,
}

impl Keyword {
    pub fn name(&self) -> String {
        self.long.replace('-', "_")
    }
}

/// The Python type of a value parser's Rust type, by its name.
fn py_type(rust_type: &str) -> &'static str {
    let short = rust_type.rsplit("::").next().unwrap_or(rust_type);
    match short {
        "u32" | "u64" | "usize" | "i32" | "i64" => "int",
        "f32" | "f64" => "float",
        "bool" => "bool",
        "PathBuf" => "path",
        "ColorArg" => "color",
        "RegionArg" => "region",
        "FrameRange" => "frames",
        _ if rust_type.contains("OrAuto<u32>") => "int_or_auto",
        _ => "str",
    }
}

/// Every keyword of a render, in the CLI's order.
pub fn keywords() -> Vec<Keyword> {
    let cmd = RenderCommand::command();
    let longs: Vec<String> = cmd
        .get_arguments()
        .filter_map(|a| a.get_long().map(str::to_owned))
        .collect();
    let mut out = Vec::new();
    for arg in cmd.get_arguments() {
        let Some(long) = arg.get_long() else {
            continue; // the scene: the first positional argument of the Python call
        };
        if NOT_KEYWORDS.contains(&long) || long == "help" || long == "version" {
            continue;
        }
        if let Some(base) = long.strip_prefix("no-") {
            if longs.iter().any(|l| l == base) {
                continue; // the False of `base`
            }
        }
        let flag = matches!(arg.get_action(), ArgAction::SetTrue);
        let kind = match flag {
            true if longs.iter().any(|l| *l == format!("no-{long}")) => Kind::Paired,
            true => Kind::Flag,
            false => Kind::Value,
        };
        let rust_type = format!("{:?}", arg.get_value_parser().type_id());
        let default = match kind {
            Kind::Value => arg
                .get_default_values()
                .first()
                .map(|v| v.to_string_lossy().into_owned()),
            Kind::Flag => Some("false".into()),
            Kind::Paired => None,
        };
        let choices = arg
            .get_possible_values()
            .iter()
            .map(|v| v.get_name().to_owned())
            .collect();
        let help = arg
            .get_long_help()
            .or(arg.get_help())
            .map(|h| h.to_string())
            .unwrap_or_default();
        out.push(Keyword {
            long: long.to_owned(),
            kind,
            py_type: if flag { "bool" } else { py_type(&rust_type) },
            default,
            choices,
            help,
        });
    }
    out
}

/// A Python value as the CLI writes it.
fn value_text(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if value.is_instance_of::<PyBool>() {
        return Ok(if value.is_truthy()? { "true" } else { "false" }.into());
    }
    if value.is_instance_of::<PyString>()
        || value.is_instance_of::<PyInt>()
        || value.is_instance_of::<PyFloat>()
    {
        return Ok(value.str()?.to_string());
    }
    if let Ok(range) = value.cast::<PyRange>() {
        let (start, stop, step): (i64, i64, i64) = (
            range.getattr("start")?.extract()?,
            range.getattr("stop")?.extract()?,
            range.getattr("step")?.extract()?,
        );
        if step != 1 || stop <= start {
            return Err(SettingsError::new_err(format!(
                "{key}={}: give a range of consecutive frames, e.g. range(0, 60)",
                value.repr()?
            )));
        }
        return Ok(format!("{start}..{}", stop - 1));
    }
    if value.is_instance_of::<PyTuple>() || value.is_instance_of::<PyList>() {
        let parts: Vec<String> = value
            .try_iter()?
            .map(|v| v.and_then(|v| value_text(key, &v)))
            .collect::<PyResult<_>>()?;
        return Ok(parts.join(","));
    }
    // A path (os.PathLike) or anything else that has a text form the parser may take.
    let os = value.py().import("os")?;
    if let Ok(path) = os.call_method1("fspath", (value,)) {
        return Ok(path.str()?.to_string());
    }
    Ok(value.str()?.to_string())
}

/// The command line of `restir render` that `options` (keyword -> value) stand for.
pub fn argv(options: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let keywords = keywords();
    let mut argv = vec!["restir render".to_string()];
    let Some(options) = options else {
        return Ok(argv);
    };
    for (key, value) in options.iter() {
        let key: String = key.extract()?;
        let Some(kw) = keywords.iter().find(|k| k.name() == key) else {
            let known: Vec<String> = keywords.iter().map(Keyword::name).collect();
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "unexpected keyword argument '{key}': the keywords are restir render's options \
                 in snake case: {}",
                known.join(", ")
            )));
        };
        if value.is_none() {
            continue; // the CLI's default
        }
        let flag = format!("--{}", kw.long);
        match kw.kind {
            Kind::Flag | Kind::Paired => {
                if !value.is_instance_of::<PyBool>() {
                    return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                        "{key} is a flag: give True or False, not {}",
                        value.repr()?
                    )));
                }
                match (value.is_truthy()?, kw.kind) {
                    (true, _) => argv.push(flag),
                    (false, Kind::Paired) => argv.push(format!("--no-{}", kw.long)),
                    (false, _) => {}
                }
            }
            Kind::Value => argv.push(format!("{flag}={}", value_text(&key, &value)?)),
        }
    }
    Ok(argv)
}

/// clap's message for a parse error, without its usage lines.
fn clap_message(e: &clap::Error) -> String {
    let text = e.to_string();
    let text = text.split("\n\nUsage:").next().unwrap_or(&text);
    let text = text
        .split("\n\nFor more information")
        .next()
        .unwrap_or(text);
    text.trim().trim_start_matches("error: ").to_string()
}

/// The CLI's arguments of `argv`, and which were given, as `restir render` parses them.
pub fn parse(argv: &[String]) -> PyResult<(RenderArgs, Given)> {
    let matches = RenderCommand::command()
        .try_get_matches_from(argv)
        .map_err(|e| SettingsError::new_err(clap_message(&e)))?;
    let command = RenderCommand::from_arg_matches(&matches)
        .map_err(|e| SettingsError::new_err(clap_message(&e)))?;
    Ok((command.args, Given::from_matches(&matches)))
}

/// The keywords as Python sees them: a list of dicts (name, kind, type, default as the CLI
/// writes it, choices, help).
#[pyfunction]
pub fn render_options(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    keywords()
        .into_iter()
        .map(|k| {
            let d = PyDict::new(py);
            d.set_item("name", k.name())?;
            d.set_item("option", format!("--{}", k.long))?;
            let kind = match k.kind {
                Kind::Flag => "flag",
                Kind::Paired => "paired_flag",
                Kind::Value => "value",
            };
            d.set_item("kind", kind)?;
            d.set_item("type", k.py_type)?;
            d.set_item("default", k.default)?;
            d.set_item("choices", k.choices)?;
            d.set_item("help", k.help)?;
            Ok(d)
        })
        .collect()
}

/// The `restir render` command line that these keywords stand for (without the scene and
/// the output files): what `restir.render` parses.
#[pyfunction]
#[pyo3(signature = (**options))]
pub fn command_line(options: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut argv = argv(options)?;
    argv.remove(0);
    Ok(argv)
}
