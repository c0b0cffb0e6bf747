"""Every keyword is a `restir render` option with the CLI's name and default, and the type
stub says so: the stub's keywords (parsed with ast) against the options that the CLI's parser
defines (through the module) and that `restir render --help` lists."""

import ast
import pathlib
import re

import restir

STUB = pathlib.Path(restir.__file__).with_name("__init__.pyi")
# The options a Python render returns instead of writing (files), and the `--no-` forms
# that are the False of their flag.
NOT_KEYWORDS = {"output", "png", "stats_json", "no_reuse_iterations", "no_temporal", "help"}


def stub_keywords(text, function):
    """{keyword: default} of `function` ("render" or "Renderer.__init__") in the stub."""
    tree = ast.parse(text)
    nodes = tree.body
    if "." in function:
        cls, function = function.split(".")
        nodes = next(n for n in nodes if isinstance(n, ast.ClassDef) and n.name == cls).body
    f = next(n for n in nodes if isinstance(n, ast.FunctionDef) and n.name == function)
    return {a.arg: ast.literal_eval(d) for a, d in zip(f.args.kwonlyargs, f.args.kw_defaults)}


def cli_keywords():
    """{keyword: default} of the CLI's options, as the module reads them from clap."""
    return {p.name: p.default for p in restir._parameters()}


def help_options(cli):
    text = cli("render", "--help").stdout
    return {m.replace("-", "_") for m in re.findall(r"^\s+(?:-\w, )?--([a-z0-9-]+)", text, re.M)}


def mismatches(stub_text, function, options, help_names):
    problems = []
    stub = stub_keywords(stub_text, function)
    for name in sorted(set(options) | set(stub)):
        if name not in stub:
            problems.append(f"{function}: the stub lacks the option {name}")
        elif name not in options:
            problems.append(f"{function}: the stub's {name} is no option of restir render")
        elif stub[name] != options[name]:
            problems.append(f"{function}: {name} defaults to {stub[name]!r}, the CLI's is "
                            f"{options[name]!r}")
    for name in sorted(help_names - NOT_KEYWORDS - set(stub)):
        problems.append(f"{function}: --help lists {name}, the stub does not")
    return problems


def test_the_stub_is_the_cli(cli):
    text = STUB.read_text()
    names = help_options(cli)
    for function in ("render", "Renderer.__init__"):
        assert mismatches(text, function, cli_keywords(), names) == []
    # The signature that help() shows is the CLI's too.
    import inspect

    sig = inspect.signature(restir.render).parameters
    assert {k: v.default for k, v in sig.items() if k != "scene"} == cli_keywords()
    assert (STUB.parent / "py.typed").exists()


def test_a_planted_mismatch_fails(cli):
    text = STUB.read_text()
    names = help_options(cli)
    options = cli_keywords()
    # An option in the stub only.
    planted = text.replace("    width: int = 512,", "    width: int = 512,\n    widht: int = 1,", 1)
    assert any("widht is no option" in p for p in mismatches(planted, "render", options, names))
    # An option of the CLI only.
    missing = re.sub(r"\n    spp: int = \d+,", "", text, count=1)
    assert any("lacks the option spp" in p for p in mismatches(missing, "render", options, names))
    # Another default.
    wrong = text.replace("    neighbors: int = 4,", "    neighbors: int = 5,", 1)
    assert wrong != text
    assert any("neighbors defaults" in p for p in mismatches(wrong, "render", options, names))
    # An option that --help lists and neither side has.
    assert any("--help lists brand_new" in p
               for p in mismatches(text, "render", options, names | {"brand_new"}))
