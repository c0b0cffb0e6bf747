#!/usr/bin/env bash
# The Python package's tests: a virtual environment (target/python-venv, kept between runs),
# the package pip-installed from crates/restir-py in cargo's dev profile (sharing target/
# with `cargo test`: wgpu and naga are not built again), then pytest. Run after `cargo test`
# (or `cargo build`), whose target/debug/restir the tests compare the Python renders with.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
    export XDG_RUNTIME_DIR="$(mktemp -d)"
    chmod 0700 "$XDG_RUNTIME_DIR"
fi
venv="${RESTIR_PYTHON_VENV:-target/python-venv}"
python="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    'maturin>=1.16,<2' pytest numpy
# The build backend runs the venv's `maturin`.
export PATH="$PWD/$venv/bin:$PATH"
# The CLI the tests compare with: built by `cargo test` (with its features: a plain `cargo
# build` here would build restir-gpu again without them), else built here.
if [ ! -x target/debug/restir ]; then
    cargo build --locked --quiet --bin restir
fi
# --no-build-isolation: the maturin just installed builds it (no download per run); the dev
# profile and the feature that shares cargo test's artifacts (crates/restir-py/Cargo.toml).
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-build-isolation \
    --force-reinstall --no-deps \
    --config-settings=build-args='--profile dev --locked --features share-test-build' \
    ./crates/restir-py
cd crates/restir-py/tests
exec "../../../$venv/bin/python" -m pytest -q -p no:cacheprovider "$@"
