"""Shared fixtures: the CLI binary the Python renders are compared with, and a temp folder."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """Runs `restir ARGS...` (target/debug/restir, or $RESTIR_CLI), returning stderr; a
    failure fails the test with the CLI's message."""
    exe = pathlib.Path(os.environ.get("RESTIR_CLI", ROOT / "target" / "debug" / "restir"))
    if not exe.exists():
        pytest.fail(f"{exe} is missing: run `cargo build` first (or set RESTIR_CLI)")

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            pytest.fail(f"restir {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    return run
