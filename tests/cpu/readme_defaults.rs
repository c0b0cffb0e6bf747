//! Every default that docs/USAGE.md's usage block states is clap's, every option and
//! subcommand it names exists, and it names every subcommand and option clap has; the README's first two commands are the set-up (a render of the
//! bundled scene, and the test command that `.ci/run` runs), and the README is short (at most
//! `README_LINES` lines: the options live in USAGE, and the README states no defaults).
//!
//! The usage block is the first fenced block after its heading, one line per subcommand or
//! option:
//! - `restir SUBCOMMAND ...` (unindented) starts a subcommand; a `[default: X]` on it is the
//!   default of its positional argument;
//! - `  -o, --name VALUE  text  [default: X]` (indented, starting with `-`) is an option of
//!   that subcommand. `--[no-]name` is a pair of flags, whose default is `on` or `off` as
//!   `restir render` with neither behaves (and as `--name`'s help says);
//! - any other indented line continues the description above it.
//!
//! An option with a clap default must state it; one without must not state any. A flag may
//! say `[default: off]`.

use clap::{Arg, ArgAction, Command, CommandFactory, Parser};
use restir::cli::{Cli, Command as Sub};

const README: &str = include_str!("../../README.md");
const USAGE: &str = include_str!("../../docs/USAGE.md");
const CI: &str = include_str!("../../.ci/run");
/// The heading of USAGE's usage block.
const USAGE_HEADING: &str = "## The commands in full";
/// The most lines the README may have.
const README_LINES: usize = 120;

/// The lines of the first fenced block after the line `heading`.
fn block_after<'a>(text: &'a str, heading: &str) -> Result<Vec<&'a str>, String> {
    let mut lines = text.lines().skip_while(|l| l.trim_end() != heading);
    lines.next().ok_or(format!("no heading `{heading}`"))?;
    let mut lines = lines.skip_while(|l| !l.starts_with("```"));
    lines
        .next()
        .ok_or(format!("no fenced block after `{heading}`"))?;
    Ok(lines.take_while(|l| !l.starts_with("```")).collect())
}

/// The `X` of a line's `[default: X]`.
fn stated_default(line: &str) -> Option<&str> {
    let start = line.rfind("[default: ")? + "[default: ".len();
    Some(&line[start..start + line[start..].find(']')?])
}

/// clap's default of `arg`, its values joined by commas.
fn clap_default(arg: &Arg) -> Option<String> {
    let values: Vec<_> = arg
        .get_default_values()
        .iter()
        .map(|v| v.to_string_lossy())
        .collect();
    (!values.is_empty()).then(|| values.join(","))
}

/// What `restir render` does with neither `--NAME` nor `--no-NAME`: `on` or `off`.
fn pair_default(name: &str) -> Result<&'static str, String> {
    let settings = |flag: Option<String>| {
        let argv = ["restir".to_string(), "render".to_string()]
            .into_iter()
            .chain(flag);
        match Cli::try_parse_from(argv)
            .map_err(|e| e.to_string())?
            .command
        {
            Sub::Render(r) => r
                .settings()
                .map(|s| format!("{s:?}"))
                .map_err(|e| e.to_string()),
            _ => unreachable!("parsed as render"),
        }
    };
    let neither = settings(None)?;
    let on = neither == settings(Some(format!("--{name}")))?;
    let off = neither == settings(Some(format!("--no-{name}")))?;
    match (on, off) {
        (true, false) => Ok("on"),
        (false, true) => Ok("off"),
        _ => Err(format!(
            "--[no-]{name} does not switch one setting on and off"
        )),
    }
}

/// Checks one option line of `sub`; returns whether it stated a default.
fn check_option(sub: &Command, line: &str) -> Result<bool, String> {
    let name = sub.get_name();
    let mut words = line.split_whitespace();
    let mut word = words.next().unwrap_or("");
    let short = word.strip_prefix('-').and_then(|s| s.strip_suffix(','));
    if short.is_some() {
        word = words.next().unwrap_or("");
    }
    let long = word
        .strip_prefix("--")
        .ok_or(format!("{name}: `{word}` is not an option (--name)"))?;
    let find = |long: &str| {
        sub.get_arguments()
            .find(|a| a.get_long() == Some(long))
            .ok_or(format!("{name}: clap has no option --{long}"))
    };
    let stated = stated_default(line);
    let actual = if let Some(pair) = long.strip_prefix("[no-]") {
        let (on, off) = (find(pair)?, find(&format!("no-{pair}"))?);
        if name != "render" || on.get_action().takes_values() || off.get_action().takes_values() {
            return Err(format!("{name}: --{long} is not a pair of render's flags"));
        }
        let actual = pair_default(pair)?;
        let help = on.get_help().map(|h| h.to_string()).unwrap_or_default();
        if !help.contains(&format!("[default: {actual}]")) {
            return Err(format!(
                "{name}: --{pair}'s help does not say [default: {actual}]"
            ));
        }
        Some(actual.to_string())
    } else {
        let arg = find(long)?;
        if short.is_some_and(|c| arg.get_short().map(String::from).as_deref() != Some(c)) {
            return Err(format!(
                "{name}: --{long} has no short form -{}",
                short.unwrap()
            ));
        }
        match arg.get_action() {
            ArgAction::SetTrue | ArgAction::SetFalse if stated.is_none() => None,
            ArgAction::SetTrue => Some("off".to_string()),
            ArgAction::SetFalse => Some("on".to_string()),
            _ => clap_default(arg),
        }
    };
    match (stated, actual) {
        (Some(s), Some(a)) if s == a => Ok(true),
        (Some(s), Some(a)) => Err(format!("{name}: --{long}: [default: {s}], restir's: {a}")),
        (Some(s), None) => Err(format!("{name}: --{long}: [default: {s}], but it has none")),
        (None, Some(a)) => Err(format!("{name}: --{long}: state its default ({a})")),
        (None, None) => Ok(false),
    }
}

/// Checks a subcommand line's stated default against its positional argument's.
fn check_subcommand(sub: &Command, line: &str) -> Result<bool, String> {
    let Some(stated) = stated_default(line) else {
        return Ok(false);
    };
    let name = sub.get_name();
    match &sub
        .get_positionals()
        .filter_map(clap_default)
        .collect::<Vec<_>>()[..]
    {
        [c] if c == stated => Ok(true),
        [c] => Err(format!("{name}: [default: {stated}], restir's: {c}")),
        p => Err(format!(
            "{name}: [default: {stated}], but {} positional defaults",
            p.len()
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
    let (mut errors, mut defaults) = (Vec::new(), 0);
    let mut sub: Option<&Command> = None;
    for line in lines {
        let result = if let Some(rest) = line.strip_prefix("restir ") {
            let name = rest.split_whitespace().next().unwrap_or("");
            sub = cli.find_subcommand(name);
            sub.ok_or(format!("restir has no subcommand `{name}`"))
                .and_then(|s| check_subcommand(s, line))
        } else if line.trim().is_empty() {
            Ok(false)
        } else if !line.starts_with(' ') {
            Err(format!("not a `restir SUBCOMMAND` line: `{line}`"))
        } else if line.trim_start().starts_with('-') {
            sub.ok_or(format!("an option outside a subcommand: `{line}`"))
                .and_then(|s| check_option(s, line))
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

/// Every subcommand and option of the parser that the usage block after `heading` does not
/// name (an option is named by `--NAME` anywhere in its subcommand's lines).
fn unnamed(text: &str, heading: &str) -> Vec<String> {
    let mut cli = Cli::command();
    cli.build();
    let lines = match block_after(text, heading) {
        Ok(lines) => lines,
        Err(e) => return vec![e],
    };
    let mut named: std::collections::BTreeMap<&str, Vec<String>> = Default::default();
    let mut sub = "";
    for line in lines {
        if let Some(rest) = line.strip_prefix("restir ") {
            sub = rest.split_whitespace().next().unwrap_or("");
            named.entry(sub).or_default();
        }
        let words = line.split(|c: char| !(c.is_ascii_alphanumeric() || "-[]".contains(c)));
        for word in words.filter_map(|w| w.strip_prefix("--")) {
            let list = named.entry(sub).or_default();
            match word.strip_prefix("[no-]") {
                Some(pair) => list.extend([pair.to_string(), format!("no-{pair}")]),
                None => list.push(word.to_string()),
            }
        }
    }
    let mut errors = Vec::new();
    for s in cli.get_subcommands().filter(|s| s.get_name() != "help") {
        let name = s.get_name();
        let Some(list) = named.get(name) else {
            errors.push(format!("restir {name} is not in the usage block"));
            continue;
        };
        for long in s.get_arguments().filter_map(|a| a.get_long()) {
            if long != "help" && !list.iter().any(|n| n == long) {
                errors.push(format!("{name}: --{long} is not in the usage block"));
            }
        }
    }
    errors
}

#[test]
fn the_usage_block_names_every_command_and_option() {
    let errors = unnamed(USAGE, USAGE_HEADING);
    assert!(
        errors.is_empty(),
        "docs/USAGE.md's usage block:\n{}",
        errors.join("\n")
    );
    // Planted: a subcommand's line and an option's line left out are named.
    let section = usage_section();
    let line = |start: &str| section.lines().find(|l| l.starts_with(start)).unwrap();
    let (sub, opt) = (line("restir experiments "), line("  --runs N"));
    let planted = USAGE.replacen(sub, "", 1).replacen(opt, "", 1);
    let errors = unnamed(&planted, USAGE_HEADING);
    assert!(
        errors
            .iter()
            .any(|e| e == "restir experiments is not in the usage block"),
        "{errors:?}"
    );
    let planted = USAGE.replacen(opt, "", 1);
    assert_eq!(
        unnamed(&planted, USAGE_HEADING),
        ["experiments: --runs is not in the usage block"]
    );
}

#[test]
fn full_usage_states_claps_defaults() {
    let (errors, defaults) = check_usage(USAGE, USAGE_HEADING);
    assert!(
        errors.is_empty(),
        "docs/USAGE.md's usage block:\n{}",
        errors.join("\n")
    );
    assert!(defaults >= 40, "only {defaults} defaults found");
}

/// The text of USAGE.md from its usage heading to the end of the usage block: what a planted
/// error is written into.
fn usage_section() -> &'static str {
    let start = USAGE
        .find(&format!("\n{USAGE_HEADING}\n"))
        .expect("USAGE's usage heading");
    let fences: Vec<usize> = USAGE[start..]
        .match_indices("\n```")
        .map(|(i, _)| i)
        .collect();
    let end = start + fences.get(1).expect("USAGE's usage block closes");
    &USAGE[start..end]
}

#[test]
fn a_wrong_or_unknown_option_in_the_usage_block_fails() {
    let section = usage_section();
    // USAGE.md with the one `from` of its usage block replaced by `to` must give an error
    // containing `expect`.
    let planted = |from: &str, to: &str, expect: &str| {
        assert_eq!(
            section.matches(from).count(),
            1,
            "`{from}` once in USAGE.md's usage block"
        );
        let text = USAGE.replacen(section, &section.replacen(from, to, 1), 1);
        let (errors, _) = check_usage(&text, USAGE_HEADING);
        assert!(
            errors.iter().any(|e| e.contains(expect)),
            "`{to}`: expected an error with `{expect}`, got {errors:?}"
        );
    };
    let line = |name: &str| {
        let start = format!("--{name} ");
        let found = section.lines().find(|l| l.trim_start().starts_with(&start));
        found
            .unwrap_or_else(|| panic!("--{name} in USAGE.md's usage block"))
            .to_string()
    };
    // A wrong default, of a number, an enum and a float.
    let candidates = line("candidates");
    let neighbors = line("neighbors");
    let wrong = neighbors.replace("[default: 4]", "[default: 32]");
    planted(
        &neighbors,
        &wrong,
        "--neighbors: [default: 32], restir's: 4",
    );
    let wrong = candidates.replace("[default: auto]", "[default: 8]");
    planted(
        &candidates,
        &wrong,
        "--candidates: [default: 8], restir's: auto",
    );
    let shading = line("shading");
    let wrong = shading.replace("[default: selected]", "[default: inputs]");
    planted(
        &shading,
        &wrong,
        "--shading: [default: inputs], restir's: selected",
    );
    let radius = line("radius");
    let wrong = radius.replace("[default: 30]", "[default: 30.5]");
    planted(&radius, &wrong, "--radius: [default: 30.5], restir's: 30");
    // The pair's default is what restir does.
    let reuse = line("[no-]reuse-iterations");
    let wrong = reuse.replace("[default: off]", "[default: on]");
    planted(&reuse, &wrong, "[default: on], restir's: off");
    // A default left out, and one stated where clap has none.
    planted(&neighbors, "  --neighbors N", "state its default (4)");
    let png = line("png");
    let wrong = format!("{png} [default: out.png]");
    planted(&png, &wrong, "--png: [default: out.png], but it has none");
    // An option, a short form or a subcommand clap does not have.
    let extra = format!("{candidates}\n  --candidate-count N");
    planted(&candidates, &extra, "clap has no option --candidate-count");
    let extra = format!("{candidates}\n  -c, --candidates N");
    planted(&candidates, &extra, "has no short form -c");
    planted("restir merge ", "restir join ", "no subcommand `join`");
    // A positional default.
    let expect = "generate-assets: [default: scenes], restir's: assets";
    planted("[default: assets]", "[default: scenes]", expect);
}

#[test]
fn readme_starts_with_the_two_set_up_commands() {
    // The contents of the README's fenced blocks, without their ```sh line.
    let blocks: Vec<&str> = README.split("```").skip(1).step_by(2).collect();
    let [render, test, ..] = blocks[..]
        .iter()
        .map(|b| b.split_once('\n').unwrap().1.trim_end())
        .collect::<Vec<_>>()[..]
    else {
        panic!("README.md has fewer than two fenced blocks");
    };
    for command in [render, test] {
        assert!(!command.contains('\n'), "a command of one line: {command}");
    }

    // 1. The software Vulkan driver where none is installed, then a render of the bundled
    //    scene to an EXR that restir's parser accepts.
    let args = render
        .strip_prefix("scripts/ensure-vulkan.sh && cargo run -- ")
        .unwrap_or_else(|| panic!("the render command: {render}"));
    let argv = std::iter::once("restir").chain(args.split_whitespace());
    let cli = Cli::try_parse_from(argv).unwrap_or_else(|e| panic!("{render}: {e}"));
    let Sub::Render(r) = cli.command else {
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
    let ci = CI.lines().find_map(|l| l.strip_prefix(test));
    let ci = ci.unwrap_or_else(|| panic!(".ci/run does not run the README's `{test}`"));
    assert!(
        ci.split_whitespace().all(|a| a == "--locked"),
        ".ci/run adds `{ci}` to the README's test command"
    );

    // The scripts they run exist and are executable.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for script in [render, test]
        .iter()
        .flat_map(|c| c.split_whitespace())
        .filter(|w| w.starts_with("scripts/"))
    {
        let meta = std::fs::metadata(root.join(script)).unwrap_or_else(|e| panic!("{script}: {e}"));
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

#[test]
fn the_readme_is_short_and_states_no_defaults() {
    let lines = README.lines().count();
    assert!(
        lines <= README_LINES,
        "README.md has {lines} lines, at most {README_LINES}: move the detail to docs/"
    );
    // Defaults are stated (and checked against clap) in USAGE.md only.
    let stated: Vec<&str> = README
        .lines()
        .filter(|l| l.contains("[default: "))
        .collect();
    assert!(
        stated.is_empty(),
        "README.md states defaults; docs/USAGE.md's usage block is their one home: {stated:?}"
    );
}
