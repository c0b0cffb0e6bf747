#!/usr/bin/env bash
# Renders an orbit of the many-light city (assets/city.gltf): FRAMES frames at FPS frames per
# second, one turn in FRAMES / FPS seconds, restir with temporal reuse across frames, to EXR
# and PNG frames; where ffmpeg is installed, also an H.264 MP4 of the PNGs.
#
#   scripts/render-animation.sh [OUT_DIR]      (default: target/animation)
#
# Environment (defaults): RESTIR=target/release/restir (built when unset), SCENE=assets/city.gltf,
# FRAMES=60, FPS=30, WIDTH=256, HEIGHT=256, SPP=4, RESTIR_ARGS (more `restir render` options).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/animation}
scene=${SCENE:-assets/city.gltf}
frames=${FRAMES:-60}
fps=${FPS:-30}
mkdir -p "$out"
if [[ -z "${RESTIR:-}" ]]; then
    cargo build --release --quiet --bin restir
    RESTIR=target/release/restir
fi
seconds=$(python3 -c "print($frames / $fps)")
# shellcheck disable=SC2086 # RESTIR_ARGS is a list of options
"$RESTIR" render "$scene" --frames "0..$((frames - 1))" --fps "$fps" --orbit "$seconds" \
    --width "${WIDTH:-256}" --height "${HEIGHT:-256}" --spp "${SPP:-4}" ${RESTIR_ARGS:-} \
    -o "$out/frame.%04d.exr" --png "$out/frame.%04d.png" --stats-json "$out/frames.json"
echo "wrote $frames frames to $out/frame.NNNN.{exr,png} and $out/frames.json"
if command -v ffmpeg >/dev/null; then
    ffmpeg -loglevel error -y -framerate "$fps" -i "$out/frame.%04d.png" \
        -c:v libx264 -pix_fmt yuv420p -crf 18 "$out/orbit.mp4"
    echo "wrote $out/orbit.mp4"
else
    echo "ffmpeg is not installed: no MP4 (the PNG frames are in $out)"
fi
