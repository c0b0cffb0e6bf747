#!/usr/bin/env bash
# Renders one frame on a Slurm cluster: an array job of N tasks, each rendering one strip
# (scripts/slurm/render-array.sbatch), then a job that merges the strips into one EXR
# (scripts/slurm/merge.sbatch) once every task has succeeded (--dependency=afterok).
# Prints the two job ids. Run it from anywhere; OUTDIR must be on a file system that every
# node sees (and so must RESTIR and SCENE).
#
#   RESTIR=target/release/restir SCENE=assets/city.gltf N=8 OUTDIR=/nfs/frames/city \
#       RESTIR_ARGS="--width 1920 --height 1080 --spp 256" scripts/slurm/submit.sh --partition=gpu
#
# Arguments: passed to both sbatch calls (--partition, --account, --qos, ...).
# Environment:
#   RESTIR        the restir binary (default: target/release/restir, else restir on PATH)
#   SCENE         the scene (default: assets/many-lights.gltf)
#   N             how many strips (default: 4)
#   OUTDIR        the parts, the merged frame and the logs (default: restir-out)
#   OUTPUT        the merged EXR (default: $OUTDIR/merged.exr)
#   LOGDIR        the job logs (default: $OUTDIR/logs)
#   RESTIR_ARGS   further `restir render` options, split on whitespace
#   RENDER_SBATCH_ARGS  further sbatch options for the render tasks only, split on
#                 whitespace (e.g. "--gres=gpu:1 --cpus-per-task=8")
#   MAX_PARALLEL  at most this many render tasks at once (default: no limit)
set -euo pipefail

die() {
    echo "submit.sh: $*" >&2
    exit 1
}

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)

command -v sbatch >/dev/null 2>&1 || die "sbatch not found: run this on a Slurm login node (or see scripts/slurm/test-single-node.sh)"

if [ -z "${RESTIR:-}" ]; then
    if [ -x "$repo/target/release/restir" ]; then
        RESTIR=$repo/target/release/restir
    else
        RESTIR=restir
    fi
fi
case "$RESTIR" in
    */*)
        if ! { [ -f "$RESTIR" ] && [ -x "$RESTIR" ]; }; then
            die "restir binary '$RESTIR' not found or not executable: build it (cargo build --release) or set RESTIR=/path/to/restir"
        fi
        RESTIR=$(realpath "$RESTIR")
        ;;
    *)
        RESTIR=$(command -v "$RESTIR") || die "restir binary '$RESTIR' not on PATH: build it (cargo build --release) or set RESTIR=/path/to/restir"
        ;;
esac
SCENE=${SCENE:-$repo/assets/many-lights.gltf}
[ -f "$SCENE" ] || die "scene '$SCENE' not found: set SCENE=/path/to/scene.gltf"
SCENE=$(realpath "$SCENE")
N=${N:-4}
case "$N" in
    '' | *[!0-9]* | 0) die "N='$N' is not a positive number of strips" ;;
esac
N=$((10#$N))
OUTDIR=${OUTDIR:-restir-out}
mkdir -p "$OUTDIR"
OUTDIR=$(realpath "$OUTDIR")
OUTPUT=$(realpath -m "${OUTPUT:-$OUTDIR/merged.exr}")
LOGDIR=${LOGDIR:-$OUTDIR/logs}
mkdir -p "$LOGDIR"   # Slurm does not create the directory of --output: without it the log is lost
LOGDIR=$(realpath "$LOGDIR")
RESTIR_ARGS=${RESTIR_ARGS:-}
read -r -a render_sbatch_args <<<"${RENDER_SBATCH_ARGS:-}"
array="0-$((N - 1))"
if [ -n "${MAX_PARALLEL:-}" ]; then
    case "$MAX_PARALLEL" in
        *[!0-9]* | 0) die "MAX_PARALLEL='$MAX_PARALLEL' is not a positive number" ;;
    esac
    array="$array%$MAX_PARALLEL"
fi
export RESTIR SCENE N OUTDIR OUTPUT RESTIR_ARGS

# --parsable prints "jobid" or "jobid;cluster".
array_job=$(sbatch --parsable --export=ALL --array="$array" \
    --output="$LOGDIR/render-%A_%a.log" "${render_sbatch_args[@]}" "$@" \
    "$here/render-array.sbatch") || die "sbatch could not submit the render array (its error is above)"
array_job=${array_job%%;*}
[ -n "$array_job" ] || die "sbatch printed no job id for the render array"
if ! merge_job=$(sbatch --parsable --export=ALL --dependency="afterok:$array_job" \
    --kill-on-invalid-dep=yes --output="$LOGDIR/merge-%j.log" "$@" "$here/merge.sbatch"); then
    scancel "$array_job" || true
    die "submitting the merge job failed; cancelled the render array $array_job"
fi
merge_job=${merge_job%%;*}

echo "render array job: $array_job (tasks $array, logs $LOGDIR/render-${array_job}_I.log)"
echo "merge job: $merge_job (after the array succeeds; log $LOGDIR/merge-$merge_job.log)"
echo "output: $OUTPUT"
echo "ARRAY_JOB_ID=$array_job"
echo "MERGE_JOB_ID=$merge_job"
