#!/usr/bin/env bash
# A stand-in for `restir render --tile` and `restir merge`, to test scripts/slurm/ without
# building restir (or before a restir with those commands exists): it checks the arguments
# the scripts pass, as restir would, and writes small text files in place of the EXRs.
#   RESTIR=scripts/slurm/restir-stub.sh scripts/slurm/test-single-node.sh
# STUB_SLEEP: seconds a strip takes (default 2); STUB_FAIL_TASK=I: strip I fails.
set -euo pipefail
die() { echo "restir-stub: $*" >&2; exit 2; }
cmd=${1:-}; shift || true
case "$cmd" in
render)
    scene="" tile="" out="" extra=()
    while [ $# -gt 0 ]; do
        case "$1" in
            --tile) tile=$2; shift 2 ;;
            -o) out=$2; shift 2 ;;
            -*) extra+=("$1"); shift ;;
            *) if [ -z "$scene" ]; then scene=$1; else extra+=("$1"); fi; shift ;;
        esac
    done
    [ -f "$scene" ] || die "scene '$scene' missing"
    [ -n "$out" ] || die "no -o"
    case "$tile" in
        env/*) n=${tile#env/}
               if [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then i=$SLURM_ARRAY_TASK_ID
               elif [ -n "${JOB_COMPLETION_INDEX:-}" ]; then i=$JOB_COMPLETION_INDEX
               else die "--tile env/N: neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set"; fi ;;
        */*) i=${tile%/*} n=${tile#*/} ;;
        *) die "bad --tile '$tile'" ;;
    esac
    case "$n$i" in *[!0-9]*|'') die "bad --tile '$tile'";; esac
    [ "$i" -lt "$n" ] || die "tile $i outside $n"
    if [ "${STUB_FAIL_TASK:-}" = "$i" ]; then
        die "failing strip $i on purpose (STUB_FAIL_TASK)"
    fi
    sleep "${STUB_SLEEP:-2}"
    tmp="$out.tmp.$$"
    printf 'part %s/%s scene=%s args=%s\n' "$i" "$n" "$scene" "${extra[*]}" >"$tmp"
    mv "$tmp" "$out"
    echo "rendered strip $i/$n of $scene -> $out"
    ;;
merge)
    out="" parts=()
    while [ $# -gt 0 ]; do
        case "$1" in -o) out=$2; shift 2 ;; *) parts+=("$1"); shift ;; esac
    done
    [ -n "$out" ] || die "no -o"
    n=${#parts[@]}
    [ "$n" -gt 0 ] || die "no parts"
    seen=()
    for p in "${parts[@]}"; do
        [ -f "$p" ] || die "missing part $p"
        read -r _ frac _ <"$p"
        [ "${frac#*/}" = "$n" ] || die "$p is part of a $((${frac#*/}))-way split, not $n"
        i=${frac%/*}
        [ -z "${seen[$i]:-}" ] || die "overlap: strip $i twice"
        seen[i]=1
    done
    [ "${#seen[@]}" -eq "$n" ] || die "strips missing"
    tmp="$out.tmp.$$"
    cat "${parts[@]}" >"$tmp"
    mv "$tmp" "$out"
    echo "merged $n parts -> $out"
    ;;
*) die "unknown command '$cmd'" ;;
esac
