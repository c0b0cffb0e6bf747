#!/usr/bin/env bash
# Renders again the Mitsuba 3 references committed under tests/data/references/ that are
# missing or stale (the scene, the converter scripts/mitsuba_reference.py or a setting changed
# since they were made) and restir's own nee references there (stale when their scene file or
# the recipe their test gives changed), records them in tests/data/references/manifest.json and removes the
# files no entry names any more. Commit tests/data/references afterwards.
#
# The references of tests/data/scenes/ (the block-wise test's third-party scenes, 4096 spp at
# 256 x 256, made by another converter) are not rendered here; after editing one of those
# scenes, render it with
#   python3 scripts/mitsuba_reference.py tests/data/scenes/NAME.gltf -o tests/data/scenes/NAME.mitsuba.exr \
#     --stderr tests/data/scenes/NAME.mitsuba.stderr.exr --json tests/data/scenes/NAME.mitsuba.json \
#     --width 256 --height 256 --spp 4096 --passes 16
# and put the scene's new SHA-256 (sha256sum) into its manifest entry.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/ensure-mitsuba.sh
RESTIR_REGENERATE_REFERENCES=1 cargo test --locked --test stats generated::the_committed_references_are_current -- --exact
# restir's own nee references of the unbiasedness tests (crates/restir-lab/src/committed_estimates.rs),
# rendered by the tests that first ask for them.
RESTIR_REGENERATE_REFERENCES=1 cargo test --locked --test stats -- --exact \
    unbiased::the_reference_is_sharp_enough \
    unbiased_paths::the_path_traced_reference_is_sharp_and_has_indirect_light \
    temporal::the_reference_is_sharp_enough
# Files that no manifest entry names any more.
python3 - <<'PY'
import json, pathlib
d = pathlib.Path("tests/data/references")
keys = {e["key"] for e in json.loads((d / "manifest.json").read_text())["references"].values()}
for f in d.iterdir():
    if f.name not in ("manifest.json", "README.md") and not any(f.name.startswith(k + ".") for k in keys):
        print("removing", f)
        f.unlink()
PY
cargo test --locked --test stats generated::the_committed_references_are_current -- --exact
