#!/usr/bin/env bash
# The device checks of issues 22 and 30, one short script: on a machine with a GPU whose Vulkan driver has
# VK_KHR_ray_query, the ray throughput of every traversal (bench-rays: bvh2, cwbvh, hw and
# obvhs' CPU, on the bundled stage and on a million triangles) and the equal-time compare of
# the estimators with --bvh cwbvh and --bvh hw, into $OUT (default: gpu-bench-hw/).
#
#   scripts/gpu-bench-hw.sh [RESTIR_BINARY]
#
# The binary defaults to target/release/restir (build it first: cargo build --release). Each
# step has its own timeout so that one slow step leaves the others' figures. Prints the
# adapter first: the figures are that GPU's (README: name it beside them).
set -u
bin=${1:-target/release/restir}
out=${OUT:-gpu-bench-hw}
mkdir -p "$out"
command -v vulkaninfo >/dev/null && vulkaninfo --summary 2>/dev/null | grep -iE "deviceName|driverInfo|apiVersion" | tee "$out/adapter.txt"
step() {
    local name=$1 limit=$2
    shift 2
    echo "== $name"
    timeout "$limit" "$@" >"$out/$name.txt" 2>"$out/$name.err"
    echo "rc $?" >>"$out/$name.txt"
    cat "$out/$name.txt"
}
step bench-rays-stage 120 "$bin" bench-rays --width 512 --height 512 --json "$out/bench-rays-stage.json"
step bench-rays-1m 240 "$bin" bench-rays --generated-triangles 1000000 --width 512 --height 512 \
    --rounds 5 --json "$out/bench-rays-1m.json"
for bvh in cwbvh hw; do
    step "compare-$bvh" 120 "$bin" compare --bvh "$bvh" --width 256 --height 256
done
# Issue 30's rows at 1920 x 1080: the GPU ms of every pass (--stats-json's gpu_ms) of nee, ris
# and restir on the stage and the street city, then nee against restir at equal time (the
# time Mitsuba 3 takes for 16 spp on the device machine's CPU) against a 256-spp Mitsuba
# reference of 4 passes on the stage.
for scene in many-lights city; do
    for method in nee ris restir; do
        step "passes-$scene-$method" 120 "$bin" render "assets/$scene.gltf" --method "$method" \
            --width 1920 --height 1080 --spp 16 -o "$out/passes-$scene-$method.exr" \
            --stats-json "$out/passes-$scene-$method.json"
    done
done
step equal-time-1080p 420 "$bin" bench-equal-time --scene assets/many-lights.gltf \
    --width 1920 --height 1080 --mitsuba-spp 16 --reference-spp 256 --reference-passes 4 \
    --method 'nee=--method nee' --method 'restir=--method restir' \
    --cache "$out/bench-equal-time" --json "$out/equal-time-1080p.json"
