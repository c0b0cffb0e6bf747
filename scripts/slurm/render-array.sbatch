#!/usr/bin/env bash
# One strip of a frame split N ways: task I of a Slurm array job renders strip I with
# `restir render --tile env/N` (restir reads I from SLURM_ARRAY_TASK_ID) into
# $OUTDIR/part-I.exr. scripts/slurm/submit.sh submits it with --array=0-(N-1) and the merge
# after it; by hand (from the repository, OUTDIR on a file system every node sees):
#
#   SCENE=assets/city.gltf OUTDIR=/nfs/frames/frame sbatch --array=0-7 scripts/slurm/render-array.sbatch
#
# Rerunning one failed task of that array: name N, since the array is then 1 task long:
#
#   N=8 SCENE=assets/city.gltf OUTDIR=/nfs/frames/frame sbatch --array=5 scripts/slurm/render-array.sbatch
#
# Environment (relative paths are relative to the directory sbatch was run from):
#   RESTIR       the restir binary (default: target/release/restir, else restir on PATH)
#   SCENE        the scene (default: assets/many-lights.gltf)
#   OUTDIR       where the parts go (default: restir-out; created if missing)
#   N            how many strips the frame is split into (default: SLURM_ARRAY_TASK_COUNT)
#   RESTIR_ARGS  further `restir render` options, split on whitespace
#                (e.g. "--width 1920 --height 1080 --spp 256")
#
#SBATCH --job-name=restir-render
#SBATCH --output=restir-render-%A_%a.log
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
# A GPU per task (remove one '#' to enable; Vulkan ignores CUDA_VISIBLE_DEVICES, so on
# nodes with several GPUs the site's cgroup.conf needs ConstrainDevices=yes or every task
# opens the first GPU):
##SBATCH --gres=gpu:1
set -euo pipefail

die() {
    echo "render-array.sbatch: $*" >&2
    exit 1
}

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    die "SLURM_ARRAY_TASK_ID is not set: submit this as an array job, e.g. sbatch --array=0-3 $0 (or use scripts/slurm/submit.sh)"
fi
cd "${SLURM_SUBMIT_DIR:-.}"

if [ -z "${RESTIR:-}" ]; then
    if [ -x target/release/restir ]; then
        RESTIR=target/release/restir
    else
        RESTIR=restir
    fi
fi
if ! command -v "$RESTIR" >/dev/null 2>&1; then
    die "restir binary '$RESTIR' not found or not executable on $(hostname): build it (cargo build --release) or set RESTIR=/path/to/restir"
fi
SCENE=${SCENE:-assets/many-lights.gltf}
[ -f "$SCENE" ] || die "scene '$SCENE' not found on $(hostname) (in $(pwd)): set SCENE=/path/to/scene.gltf"
OUTDIR=${OUTDIR:-restir-out}
N=${N:-${SLURM_ARRAY_TASK_COUNT:-}}
case "$N" in
    '' | *[!0-9]* | 0) die "N='$N' is not a positive number of strips: set N, or run as an array job" ;;
esac
N=$((10#$N))
if [ "$SLURM_ARRAY_TASK_ID" -ge "$N" ]; then
    die "array task $SLURM_ARRAY_TASK_ID is outside the $N strips (0-$((N - 1))): submit with --array=0-$((N - 1)) or set N"
fi
read -r -a extra_args <<<"${RESTIR_ARGS:-}"

mkdir -p "$OUTDIR"
part="$OUTDIR/part-$SLURM_ARRAY_TASK_ID.exr"
cmd=("$RESTIR" render "$SCENE" --tile "env/$N" -o "$part" "${extra_args[@]}")
echo "restir render: strip $SLURM_ARRAY_TASK_ID of $N, job ${SLURM_ARRAY_JOB_ID:-?}_$SLURM_ARRAY_TASK_ID on $(hostname) at $(date -Is)"
echo "+ ${cmd[*]}"
SECONDS=0
"${cmd[@]}"
echo "wrote $part in ${SECONDS} s"
