//! The README says what the parser does: every default its usage block (and the full one of
//! docs/USAGE.md) states is clap's, every option and subcommand it names exists, and its first
//! two commands are the set-up: a render of the bundled scene, and the test command that
//! `.ci/run` runs.
//!
//! The usage block is the first fenced block after the `## Usage` heading (docs/USAGE.md:
//! after `## The commands in full`), one line per subcommand or option:
//! - `restir SUBCOMMAND ...` (unindented) starts a subcommand; a `[default: X]` on it is the
//!   default of the subcommand's positional argument that has one;
//! - `  -o, --name VALUE  text  [default: X]` or `  --name ...` (indented, starting with `-`)
//!   is an option of that subcommand; `--[no-]name` is a pair of flags whose default is `on`
//!   or `off` as `restir render` with neither behaves (and as `--name`'s help says);
//! - any other indented line continues the description above it.
//!
//! An option that takes a value and has a clap default must state it, and an option without
//! one must not state any.

use clap::{Arg, ArgAction, Command, CommandFactory, Parser};
use restir::cli::Cli;

const README: &str = include_str!("../README.md");
const USAGE: &str = include_str!("../docs/USAGE.md");
const CI: &str = include_str!("../.ci/run");

/// The lines of the first fenced block after the line `heading`.
fn block_after<'a>(text: &'a str, heading: &str) -> Result<Vec<&'a str>, String> {
    let mut lines = text.lines().skip_while(|l| l.trim_end() != heading);
    if lines.next().is_none() {
        return Err(format!("no heading `{heading}`"));
    }
    let mut lines = lines.skip_while(|l| !l.starts_with("```"));
    if lines.next().is_none() {
        return Err(format!("no fenced block after `{heading}`"));
    }
    let block: Vec<&str> = lines.take_while(|l| !l.starts_with("```")).collect();
    Ok(block)
}

/// The `X` of a line's `[default: X]`.
fn stated_default(line: &str) -> Option<&str> {
    let start = line.rfind("[default: ")? + "[default: ".len();
    let end = start + line[start..].find(']')?;
    Some(&line[start..end])
}

/// clap's default of `arg`, its values joined by commas.
fn clap_default(arg: &Arg) -> Option<String> {
    let values = arg.get_default_values();
    (!values.is_empty()).then(|| {
        values
            .iter()
            .map(|v| v.to_string_lossy())
            .collect::<Vec<_>>()
            .join(",")
    })
}

/// `restir render ARGS...`'s settings, as text to compare.
fn render_settings(args: &[&str]) -> Result<String, String> {
    let argv = ["restir", "render"].iter().chain(args);
    let cli = Cli::try_parse_from(argv).map_err(|e| e.to_string())?;
    match cli.command {
        restir::cli::Command::Render(r) => r
            .settings()
            .map(|s| format!("{s:?}"))
            .map_err(|e| e.to_string()),
        _ => unreachable!("parsed as render"),
    }
}

/// What `restir render` does with neither `--name` nor `--no-name`: `on` or `off`.
fn pair_default(name: &str) -> Result<&'static str, String> {
    let neither = render_settings(&[])?;
    let on = render_settings(&[&format!("--{name}")])?;
    let off = render_settings(&[&format!("--no-{name}")])?;
    match (neither == on, neither == off) {
        (true, false) => Ok("on"),
        (false, true) => Ok("off"),
        _ => Err(format!(
            "--[no-]{name}: the pair does not switch one setting on and off"
        )),
    }
}

/// Checks one option line of `sub`; returns whether it stated a default.
fn check_option(sub: &Command, line: &str) -> Result<bool, String> {
    let name = sub.get_name();
    let mut rest = line.trim_start();
    let mut short = None;
    let bytes = rest.as_bytes();
    if bytes.len() >= 3 && bytes[0] == b'-' && bytes[1] != b'-' && bytes[2] == b',' {
        short = Some(bytes[1] as char);
        rest = rest[3..].trim_start();
    }
    let token = rest.split_whitespace().next().unwrap_or("");
    let Some(long) = token.strip_prefix("--") else {
        return Err(format!("{name}: `{token}` is not an option (--name)"));
    };
    let long = long.split('=').next().unwrap();
    let find = |long: &str| {
        sub.get_arguments()
            .find(|a| a.get_long() == Some(long))
            .ok_or_else(|| format!("{name}: clap has no option --{long}"))
    };
    let stated = stated_default(line);
    if let Some(pair) = long.strip_prefix("[no-]") {
        for long in [pair.to_string(), format!("no-{pair}")] {
            let arg = find(&long)?;
            if arg.get_action().takes_values() {
                return Err(format!(
                    "{name}: --{long} takes a value, not a flag of a pair"
                ));
            }
        }
        if name != "render" {
            return Err(format!(
                "{name}: --[no-]{pair} pairs are checked for render only"
            ));
        }
        let actual = pair_default(pair)?;
        // --help says it too (clap prints no default for a flag).
        let help = find(pair)?
            .get_help()
            .map(|h| h.to_string())
            .unwrap_or_default();
        if !help.contains(&format!("[default: {actual}]")) {
            return Err(format!(
                "{name}: --{pair}'s help does not say [default: {actual}]"
            ));
        }
        return match stated {
            Some(s) if s == actual => Ok(true),
            Some(s) => Err(format!(
                "{name}: --[no-]{pair}: the text says [default: {s}], restir does `{actual}`"
            )),
            None => Err(format!(
                "{name}: --[no-]{pair}: state its default ({actual})"
            )),
        };
    }
    let arg = find(long)?;
    if let Some(c) = short {
        if arg.get_short() != Some(c) {
            return Err(format!("{name}: --{long} has no short form -{c}"));
        }
    }
    if !arg.get_action().takes_values() {
        // A flag: clap's default is false; the text may say off.
        let actual = match arg.get_action() {
            ArgAction::SetTrue => "off",
            ArgAction::SetFalse => "on",
            _ => return Ok(false),
        };
        return match stated {
            None => Ok(false),
            Some(s) if s == actual => Ok(true),
            Some(s) => Err(format!("{name}: --{long}: [default: {s}], clap: {actual}")),
        };
    }
    match (stated, clap_default(arg)) {
        (Some(s), Some(c)) if s == c => Ok(true),
        (Some(s), Some(c)) => Err(format!("{name}: --{long}: [default: {s}], clap: {c}")),
        (Some(s), None) => Err(format!(
            "{name}: --{long}: [default: {s}], but clap has no default"
        )),
        (None, Some(c)) => Err(format!("{name}: --{long}: state its default ({c})")),
        (None, None) => Ok(false),
    }
}

/// Checks a subcommand line's stated default against its positional argument's.
fn check_subcommand_default(sub: &Command, line: &str) -> Result<bool, String> {
    let Some(stated) = stated_default(line) else {
        return Ok(false);
    };
    let name = sub.get_name();
    let positional: Vec<String> = sub
        .get_positionals()
        .filter_map(clap_default)
        .collect::<Vec<_>>();
    match &positional[..] {
        [c] if c == stated => Ok(true),
        [c] => Err(format!("{name}: [default: {stated}], clap: {c}")),
        _ => Err(format!(
            "{name}: [default: {stated}], but it has {} positional defaults",
            positional.len()
        )),
    }
}

/// Every error of the usage block after `heading` in `text`, and how many defaults it states.
fn check_usage(text: &str, heading: &str) -> (Vec<String>, usize) {
    let mut cli = Cli::command();
    cli.build();
    let lines = match block_after(text, heading) {
        Ok(lines) => lines,
        Err(e) => return (vec![e], 0),
    };
    let mut errors = Vec::new();
    let mut defaults = 0;
    let mut sub: Option<&Command> = None;
    for line in lines {
        let result = if let Some(rest) = line.strip_prefix("restir ") {
            let name = rest.split_whitespace().next().unwrap_or("");
            match cli.find_subcommand(name) {
                Some(s) => {
                    sub = Some(s);
                    check_subcommand_default(s, line)
                }
                None => {
                    sub = None;
                    Err(format!("restir has no subcommand `{name}`"))
                }
            }
        } else if line.trim().is_empty() {
            Ok(false)
        } else if !line.starts_with(' ') {
            Err(format!("not a `restir SUBCOMMAND` line: `{line}`"))
        } else if line.trim_start().starts_with('-') {
            match sub {
                Some(s) => check_option(s, line),
                None => Err(format!("an option outside a subcommand: `{line}`")),
            }
        } else {
            Ok(false)
        };
        match result {
            Ok(stated) => defaults += stated as usize,
            Err(e) => errors.push(e),
        }
    }
    (errors, defaults)
}

#[test]
fn readme_usage_states_claps_defaults() {
    let (errors, defaults) = check_usage(README, "## Usage");
    assert!(
        errors.is_empty(),
        "README.md's usage block:\n{}",
        errors.join("\n")
    );
    // The main render options are there (a block whose format changed would check nothing).
    assert!(defaults >= 25, "only {defaults} defaults found");
}

#[test]
fn full_usage_states_claps_defaults() {
    let (errors, defaults) = check_usage(USAGE, "## The commands in full");
    assert!(
        errors.is_empty(),
        "docs/USAGE.md's usage block:\n{}",
        errors.join("\n")
    );
    assert!(defaults >= 40, "only {defaults} defaults found");
}

/// README.md with `from` replaced by `to` (which must be there once).
fn planted(from: &str, to: &str) -> String {
    assert_eq!(
        README.matches(from).count(),
        1,
        "`{from}` once in README.md"
    );
    README.replacen(from, to, 1)
}

#[test]
fn a_wrong_or_unknown_option_in_the_readme_fails() {
    let failing = |text: String, expect: &str| {
        let (errors, _) = check_usage(&text, "## Usage");
        assert!(
            errors.iter().any(|e| e.contains(expect)),
            "expected an error with `{expect}`, got {errors:?}"
        );
    };
    let line = |name: &str| {
        README
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("--{name} ")))
            .unwrap_or_else(|| panic!("--{name} in README.md"))
            .to_string()
    };
    // A wrong default, of a number, an enum and a float.
    let candidates = line("candidates");
    failing(
        planted(
            &candidates,
            &candidates.replace("[default: 8]", "[default: 32]"),
        ),
        "--candidates: [default: 32], clap: 8",
    );
    let shading = line("shading");
    failing(
        planted(&shading, &shading.replace("selected]", "inputs]")),
        "--shading: [default: inputs], clap: selected",
    );
    let radius = line("radius");
    failing(
        planted(&radius, &radius.replace("[default: 30]", "[default: 30.5]")),
        "--radius",
    );
    // The pair's default is what restir does.
    let reuse = line("[no-]reuse-iterations");
    failing(
        planted(&reuse, &reuse.replace("[default: off]", "[default: on]")),
        "the text says [default: on], restir does `off`",
    );
    // A default left out, and one stated where clap has none.
    failing(
        planted(&candidates, "  --candidates N"),
        "state its default (8)",
    );
    let png = line("png");
    failing(
        planted(&png, &format!("{png} [default: out.png]")),
        "--png: [default: out.png], but clap has no default",
    );
    // An option or a subcommand clap does not have.
    failing(
        planted(&candidates, &format!("{candidates}\n  --candidate-count N")),
        "clap has no option --candidate-count",
    );
    failing(
        planted(&candidates, &format!("{candidates}\n  -c, --candidates N")),
        "has no short form -c",
    );
    failing(
        planted("restir merge ", "restir join "),
        "no subcommand `join`",
    );
    // A positional default.
    failing(
        planted("[default: assets]", "[default: scenes]"),
        "generate-assets: [default: scenes], clap: assets",
    );
}

/// The fenced blocks of `text`, each as its lines, with the line number of its opening fence.
fn fenced_blocks(text: &str) -> Vec<(usize, Vec<&str>)> {
    let mut blocks = Vec::new();
    let mut open: Option<(usize, Vec<&str>)> = None;
    for (i, line) in text.lines().enumerate() {
        match (&mut open, line.starts_with("```")) {
            (None, true) => open = Some((i, Vec::new())),
            (Some(_), true) => blocks.push(open.take().unwrap()),
            (Some((_, lines)), false) => lines.push(line),
            (None, false) => {}
        }
    }
    blocks
}

#[test]
fn readme_starts_with_the_two_set_up_commands() {
    let blocks = fenced_blocks(README);
    let usage = README
        .lines()
        .position(|l| l == "## Usage")
        .expect("a ## Usage section");
    let [(render_at, render), (test_at, test), ..] = &blocks[..] else {
        panic!("README.md has fewer than two fenced blocks");
    };
    assert!(
        *render_at < usage && *test_at < usage,
        "the two commands come first"
    );
    let [render] = render[..] else {
        panic!("the render command is one line: {render:?}");
    };
    let [test] = test[..] else {
        panic!("the test command is one line: {test:?}");
    };

    // 1. The software Vulkan driver where none is installed, then a render of the bundled
    //    scene to an EXR that restir's parser accepts.
    let args = render
        .strip_prefix("scripts/ensure-vulkan.sh && cargo run -- ")
        .unwrap_or_else(|| panic!("the render command: {render}"));
    let argv: Vec<&str> = std::iter::once("restir")
        .chain(args.split_whitespace())
        .collect();
    let cli = Cli::try_parse_from(&argv).unwrap_or_else(|e| panic!("{render}: {e}"));
    let restir::cli::Command::Render(r) = cli.command else {
        panic!("the first command renders: {render}");
    };
    assert!(r.scene.is_none(), "it renders the bundled scene");
    assert_eq!(r.output.extension().unwrap(), "exr");
    r.settings().expect("valid settings");

    // 2. The test command, as .ci/run runs it (which may add --locked).
    assert!(
        test.starts_with("scripts/ensure-vulkan.sh && ") && test.contains("cargo test --workspace"),
        "the test command: {test}"
    );
    let ci = CI
        .lines()
        .find_map(|l| l.strip_prefix(test))
        .unwrap_or_else(|| panic!(".ci/run does not run the README's test command `{test}`"));
    assert!(
        ci.split_whitespace().all(|a| a == "--locked"),
        ".ci/run adds `{ci}` to the README's test command"
    );

    // The scripts they run exist and are executable.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for command in [render, test] {
        for script in command
            .split_whitespace()
            .filter(|w| w.starts_with("scripts/"))
        {
            let meta =
                std::fs::metadata(root.join(script)).unwrap_or_else(|e| panic!("{script}: {e}"));
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                assert!(
                    meta.permissions().mode() & 0o111 != 0,
                    "{script} is executable"
                );
            }
            #[cfg(not(unix))]
            let _ = meta;
        }
    }
}
