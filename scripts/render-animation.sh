#!/usr/bin/env bash
# Renders a camera move through the many-light city (assets/city.gltf), restir with reuse
# across frames, to EXR and PNG frames; where ffmpeg is installed, also an H.264 MP4 of the
# PNGs. MOVE=street (the default) walks the camera down the street from where the file's
# camera stands (a --camera-path written next to the frames); MOVE=orbit circles the scene
# from outside (--orbit). Either takes FRAMES / FPS seconds.
#
#   scripts/render-animation.sh [OUT_DIR]      (default: target/animation)
#
# Environment (defaults): RESTIR=target/release/restir (built when unset), SCENE=assets/city.gltf,
# MOVE=street, FRAMES=60, FPS=30, WIDTH=256, HEIGHT=256, SPP=4, RESTIR_ARGS (more options).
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
seconds=$(python3 -c "print(max($frames - 1, 1) / $fps)")
case "${MOVE:-street}" in
    street)
        # From the file's camera (1.2, 1.7, 36), down the road (|x| < 5) past two cross
        # streets, swaying a little, the gaze on the street's far end.
        python3 - "$out/path.json" "$seconds" <<'PY'
import json, sys
path, t = sys.argv[1], float(sys.argv[2])
keys = [
    (0.0, [1.2, 1.7, 36.0], [0.0, 4.0, -100.0]),
    (0.35, [-1.5, 2.4, 5.0], [0.5, 4.5, -130.0]),
    (0.7, [1.5, 3.0, -30.0], [-0.5, 5.0, -160.0]),
    (1.0, [0.0, 2.2, -60.0], [0.0, 4.0, -170.0]),
]
json.dump({"keyframes": [{"time": f * t, "position": p, "target": q, "yfov_degrees": 50}
                         for f, p, q in keys]}, open(path, "w"), indent=1)
PY
        move=(--camera-path "$out/path.json")
        ;;
    orbit) move=(--orbit "$(python3 -c "print($frames / $fps)")") ;;
    *) echo "MOVE is street or orbit, not ${MOVE}" >&2; exit 2 ;;
esac
# shellcheck disable=SC2086 # RESTIR_ARGS is a list of options
"$RESTIR" render "$scene" --frames "0..$((frames - 1))" --fps "$fps" "${move[@]}" \
    --width "${WIDTH:-256}" --height "${HEIGHT:-256}" --spp "${SPP:-4}" ${RESTIR_ARGS:-} \
    -o "$out/frame.%04d.exr" --png "$out/frame.%04d.png" --stats-json "$out/frames.json"
echo "wrote $frames frames to $out/frame.NNNN.{exr,png} and $out/frames.json"
if command -v ffmpeg >/dev/null; then
    ffmpeg -loglevel error -y -framerate "$fps" -i "$out/frame.%04d.png" \
        -c:v libx264 -pix_fmt yuv420p -crf 18 "$out/city.mp4"
    echo "wrote $out/city.mp4"
else
    echo "ffmpeg is not installed: no MP4 (the PNG frames are in $out)"
fi
