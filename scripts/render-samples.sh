#!/usr/bin/env bash
# Renders every sample model of tests/data/gltf-samples/ and the bundled sphere grid at
# 256 x 256, 16 spp (restir's defaults otherwise), prints a Markdown table of wall seconds
# (load included: the whole `restir render` command) and load seconds, and tiles the previews
# into docs/images/samples.png (row-major, in the table's order).
#
#   scripts/render-samples.sh [OUT_DIR]      (default: target/samples)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/samples}
mkdir -p "$out" docs/images
cargo build --release --quiet --bin restir --example contact_sheet
restir=target/release/restir
models=()
shopt -s nullglob
for dir in tests/data/gltf-samples/*/; do
    files=("$dir"*.glb "$dir"*.gltf)
    # The models come without lights (viewers light them with an environment): restir's
    # default directional light, also beside WaterBottle's emissive label.
    models+=("$(basename "$dir")=${files[0]}=on")
done
models+=("sphere-grid=assets/sphere-grid.gltf=auto")
echo "| model | triangles | lights | non-finite pixels | load (s) | render command (s) |"
echo "|---|---:|---:|---:|---:|---:|"
pngs=()
for entry in "${models[@]}"; do
    IFS== read -r name file light <<<"$entry"
    start=$(date +%s.%N)
    "$restir" render "$file" --width 256 --height 256 --spp 16 -o "$out/$name.exr" \
        --png "$out/$name.png" --stats-json "$out/$name.json" --default-light "$light" \
        2>"$out/$name.log"
    end=$(date +%s.%N)
    python3 - "$out/$name.json" "$name" "$start" "$end" <<'PY'
import json, sys
stats = json.load(open(sys.argv[1]))
name, start, end = sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
print(f"| {name} | {stats['triangles']:,} | {stats['lights']:,} | {stats['non_finite_pixels']} "
      f"| {stats['seconds']['load']:.2f} | {end - start:.1f} |")
PY
    pngs+=("$out/$name.png")
done
target/release/examples/contact_sheet docs/images/samples.png --columns 3 "${pngs[@]}"
