#!/usr/bin/env bash
# Merges the N strips that scripts/slurm/render-array.sbatch wrote ($OUTDIR/part-0.exr ..
# part-(N-1).exr) into one EXR with `restir merge`. scripts/slurm/submit.sh submits it with
# --dependency=afterok on the array; by hand:
#
#   N=8 OUTDIR=/nfs/frames/frame sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch
#
# The parts are listed from N, not globbed, so stale parts of an earlier run with another N
# are never merged in; a missing part is an error that names it.
#
# Environment (relative paths are relative to the directory sbatch was run from):
#   RESTIR   the restir binary (default: target/release/restir, else restir on PATH)
#   OUTDIR   where the parts are (default: restir-out)
#   N        how many parts (required)
#   OUTPUT   the merged EXR (default: $OUTDIR/merged.exr)
#
#SBATCH --job-name=restir-merge
#SBATCH --output=restir-merge-%j.log
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:15:00
set -euo pipefail

die() {
    echo "merge.sbatch: $*" >&2
    exit 1
}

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
OUTDIR=${OUTDIR:-restir-out}
N=${N:-}
case "$N" in
    '' | *[!0-9]* | 0) die "N='$N' is not a positive number of parts: set N to the render array's size" ;;
esac
N=$((10#$N))
OUTPUT=${OUTPUT:-$OUTDIR/merged.exr}

parts=()
missing=()
for ((i = 0; i < N; i++)); do
    part="$OUTDIR/part-$i.exr"
    parts+=("$part")
    [ -f "$part" ] || missing+=("$part")
done
if [ "${#missing[@]}" -gt 0 ]; then
    die "${#missing[@]} of $N parts missing: ${missing[*]} (did a render task fail? see its log)"
fi

mkdir -p "$(dirname "$OUTPUT")"
cmd=("$RESTIR" merge "${parts[@]}" -o "$OUTPUT")
echo "restir merge: $N parts, job ${SLURM_JOB_ID:-?} on $(hostname) at $(date -Is)"
echo "+ ${cmd[*]}"
SECONDS=0
"${cmd[@]}"
echo "wrote $OUTPUT in ${SECONDS} s"
