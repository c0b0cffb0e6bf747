#!/usr/bin/env bash
# Installs the independent reference renderer of the correctness tests: Mitsuba 3 and numpy
# from PyPI (the versions the tests were checked with), for scripts/mitsuba_reference.py.
# Safe to run again: pip does nothing when they are present.
set -euo pipefail
PYTHON="${PYTHON:-python3}"
if ! command -v "$PYTHON" >/dev/null 2>&1; then
    echo "The correctness tests need Python 3 (>= 3.8) with pip, for Mitsuba 3: install python3 and python3-pip." >&2
    exit 1
fi
if ! "$PYTHON" -c 'import mitsuba, numpy' >/dev/null 2>&1; then
    echo "Installing Mitsuba 3 and numpy (pip) for the reference renders of the tests..." >&2
    "$PYTHON" -m pip install --quiet --disable-pip-version-check --root-user-action=ignore \
        'mitsuba==3.9.1' 'numpy>=1.24,<3' \
        || "$PYTHON" -m pip install --quiet --disable-pip-version-check --break-system-packages \
            'mitsuba==3.9.1' 'numpy>=1.24,<3'
fi
"$PYTHON" -c 'import mitsuba as mi; mi.set_variant("scalar_rgb")' || {
    echo "Mitsuba 3 is installed but its scalar_rgb variant does not load." >&2
    exit 1
}
