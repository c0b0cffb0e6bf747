#!/usr/bin/env bash
# Installs the independent reference renderer of the correctness tests: Mitsuba 3 and numpy
# from PyPI (the versions the tests were checked with), for scripts/mitsuba_reference.py.
# Safe to run again: pip does nothing when they are present.
#
# Also Debian's libllvm19 (apt, non-interactively, through sudo when not root), where the
# distribution has it and it is not installed, for Mitsuba's llvm_ad_rgb variant, which
# restir bench-equal-time times beside scalar_rgb. Dr.Jit loads the newest libLLVM it finds
# (DRJIT_LIBLLVM_PATH forces one); LLVM 15's, Debian 12's default, aborts at llvm_ad_rgb's
# first kernel ("Cannot select ... fmaximum"). Without a usable libLLVM this only warns:
# scalar_rgb is the tests' variant, and the bench then reports llvm_ad_rgb's failure and
# times scalar_rgb alone.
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

# libllvm19 for llvm_ad_rgb, where apt offers it and it is missing.
if command -v apt-cache >/dev/null 2>&1 && command -v dpkg-query >/dev/null 2>&1 \
    && [ "$(dpkg-query -W -f='${Status}' libllvm19 2>/dev/null)" != "install ok installed" ]; then
    candidate="$(apt-cache policy libllvm19 2>/dev/null | awk '/Candidate:/ { print $2 }')"
    if [ -n "$candidate" ] && [ "$candidate" != "(none)" ]; then
        sudo=()
        if [ "$(id -u)" -ne 0 ]; then
            sudo=(sudo -n)
        fi
        echo "Installing libllvm19 ($candidate, apt) for Mitsuba's llvm_ad_rgb variant..." >&2
        "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
            --no-install-recommends libllvm19 >/dev/null \
            || echo "warning: could not install libllvm19 (apt-get install -y libllvm19 as root does)." >&2
    fi
fi
# Whether llvm_ad_rgb renders (a tiny scene, in a process of its own: LLVM 15 aborts it).
llvm_probe() {
    "$PYTHON" - <<'PY'
import drjit as dr
import mitsuba as mi
mi.set_variant("llvm_ad_rgb")
scene = mi.load_dict({
    "type": "scene",
    "integrator": {"type": "direct"},
    "sensor": {"type": "perspective",
               "film": {"type": "hdrfilm", "width": 4, "height": 4},
               "sampler": {"type": "independent", "sample_count": 2}},
    "light": {"type": "constant"},
    "ball": {"type": "sphere", "center": [0, 0, 3], "radius": 1},
})
image = mi.render(scene).array
assert dr.all(dr.isfinite(image)) and dr.max(image)[0] > 0
PY
}
# (The subshell, not this shell, sees an abort: its report goes to /dev/null too.)
if ! (llvm_probe; exit $?) >/dev/null 2>&1; then
    echo "warning: Mitsuba's llvm_ad_rgb variant does not render here (no usable libLLVM: LLVM 15's aborts; DRJIT_LIBLLVM_PATH names one). The tests use scalar_rgb; restir bench-equal-time reports the failure and times scalar_rgb alone." >&2
fi
