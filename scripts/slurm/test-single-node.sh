#!/usr/bin/env bash
# Tests scripts/slurm/ for real on this one Debian/Ubuntu machine: installs Slurm and munge
# from the distribution where missing, starts a throw-away single-node cluster (munged,
# slurmctld, slurmd, as root, without systemd), renders a frame with scripts/slurm/submit.sh
# (N array tasks, then the merge), checks that every job COMPLETED and the merged EXR was
# written, prints the time of each phase and the job logs, and stops the daemons it started.
# Its configuration, state, daemon and job logs live in a temporary directory (removed at exit
# unless KEEP=1), so it can be run again. Needs root and, to install, apt.
#
#   scripts/slurm/test-single-node.sh
#   RESTIR=target/release/restir SCENE=assets/city.gltf N=8 scripts/slurm/test-single-node.sh
#
# Environment:
#   RESTIR       the restir binary (default: target/release/restir)
#   SCENE        the scene (default: assets/many-lights.gltf)
#   N            how many strips (default: 4)
#   RESTIR_ARGS  further `restir render` options (default: --width 256 --height 256 --spp 4 --method nee)
#   OUTDIR       the parts and the merged EXR (default: target/slurm-test; the job logs
#                are printed, and kept with the temporary directory only with KEEP=1)
#   RENDER_SBATCH_ARGS  sbatch options for the render tasks (default: --cpus-per-task=1)
#   TIMEOUT      seconds to wait for the jobs (default: 600)
#   SLURMCTLD_PORT, SLURMD_PORT  the daemons' ports (default: 6817, 6818)
#   KEEP=1       keep the temporary directory (configuration, state, daemon logs)
set -euo pipefail

# Milliseconds since the epoch, and a duration in ms as seconds with one decimal.
now_ms() {
    local us=${EPOCHREALTIME//[.,]/}
    echo $((us / 1000))
}
secs() {
    printf '%d.%d' $(($1 / 1000)) $(($1 % 1000 / 100))
}
start_total=$(now_ms)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)

die() {
    echo "test-single-node.sh: $*" >&2
    exit 1
}
log() {
    echo "== $*"
}

[ "$(id -u)" = 0 ] || die "run this as root: it installs packages and starts slurmd, which runs jobs as their users"

RESTIR=${RESTIR:-$repo/target/release/restir}
SCENE=${SCENE:-$repo/assets/many-lights.gltf}
N=${N:-4}
RESTIR_ARGS=${RESTIR_ARGS:---width 256 --height 256 --spp 4 --method nee}
OUTDIR=${OUTDIR:-$repo/target/slurm-test}
RENDER_SBATCH_ARGS=${RENDER_SBATCH_ARGS:---cpus-per-task=1}
TIMEOUT=${TIMEOUT:-600}
SLURMCTLD_PORT=${SLURMCTLD_PORT:-6817}
SLURMD_PORT=${SLURMD_PORT:-6818}
{ [ -f "$RESTIR" ] && [ -x "$RESTIR" ]; } || die "restir binary '$RESTIR' not found or not executable: cargo build --release, or set RESTIR"
[ -f "$SCENE" ] || die "scene '$SCENE' not found: set SCENE"

# --- install -------------------------------------------------------------------------
t0=$(now_ms)
need_install=0
for bin in slurmctld slurmd sbatch squeue sinfo scontrol munged munge unmunge; do
    command -v "$bin" >/dev/null 2>&1 || need_install=1
done
if [ "$need_install" = 1 ]; then
    log "installing slurm-wlm and munge with apt"
    command -v apt-get >/dev/null 2>&1 || die "Slurm is not installed and this is not a Debian/Ubuntu system (no apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
    for bin in slurmctld slurmd sbatch munged; do
        command -v "$bin" >/dev/null 2>&1 || die "installing slurm-wlm and munge did not provide $bin"
    done
    installed="installed slurm-wlm $(dpkg-query -W -f='${Version}' slurm-wlm)"
else
    installed="already installed"
fi
t_install=$(($(now_ms) - t0))
log "install: $installed ($(slurmctld -V)), $(secs "$t_install") s"

# --- daemons ---------------------------------------------------------------------------
t0=$(now_ms)
work=$(mktemp -d /tmp/restir-slurm-test.XXXXXX)
started_pids=()
munged_pid=""
cleanup() {
    local rc=$?
    set +e
    if [ "${#started_pids[@]}" -gt 0 ]; then
        log "stopping slurmd, slurmctld"
        # Only the jobs of this test's cluster are left if it failed: cancel them first.
        timeout 10 scancel --full --quiet --user=root 2>/dev/null
        for _ in $(seq 50); do
            [ -z "$(timeout 5 squeue -h 2>/dev/null)" ] && break
            sleep 0.2
        done
        for pid in "${started_pids[@]}"; do
            kill "$pid" 2>/dev/null
        done
        for pid in "${started_pids[@]}"; do
            wait "$pid" 2>/dev/null
        done
    fi
    if [ -n "$munged_pid" ]; then
        log "stopping munged"
        kill "$munged_pid" 2>/dev/null
    fi
    if [ "$rc" != 0 ] && [ -d "$work/log" ]; then
        for f in "$work"/log/*; do
            echo "--- $f (last 40 lines)"
            tail -n 40 "$f"
        done
    fi
    if [ "${KEEP:-0}" = 1 ]; then
        echo "kept $work"
    else
        rm -rf "$work"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

for d in slurmctld slurmd; do
    if pid=$(pgrep -x "$d"); then
        die "a $d is already running (pid $pid): this test starts its own single-node cluster; stop it first"
    fi
done

# munge: the key, then munged (the system's, on its default socket) unless one answers.
if [ ! -s /etc/munge/munge.key ]; then
    log "creating /etc/munge/munge.key"
    if command -v mungekey >/dev/null 2>&1; then
        mungekey --create --keyfile=/etc/munge/munge.key
    else
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
fi
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "starting munged"
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    chmod 0755 /run/munge
    setpriv --reuid=munge --regid=munge --init-groups munged --foreground >"$work/munged.out" 2>&1 &
    munged_pid=$!
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.1
    done
    munge -n | unmunge >/dev/null || die "munged did not start: $(cat "$work/munged.out")"
fi

host=$(hostname -s)
mkdir -p "$work/etc" "$work/state" "$work/spool" "$work/log" "$work/run"
# slurmd -C: "NodeName=host CPUs=.. Boards=.. SocketsPerBoard=.. CoresPerSocket=..
# ThreadsPerCore=.. RealMemory=..", then an UpTime line.
node=$(slurmd -C | head -n 1)
case "$node" in
    NodeName=*) ;;
    *) die "slurmd -C printed no node line: $node" ;;
esac
export SLURM_CONF=$work/etc/slurm.conf
cat >"$SLURM_CONF" <<CONF
# Single-node test cluster written by scripts/slurm/test-single-node.sh.
ClusterName=restirtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$SLURMCTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups (containers, no systemd as PID 1): processes tracked by parent pid.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MailProg=/bin/true
# Finished jobs stay visible to scontrol for an hour (there is no accounting for sacct).
MinJobAge=3600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -c -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
started_pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
started_pids+=($!)
state=""
for _ in $(seq 120); do
    state=$(sinfo -h -N -n "$host" -o '%T' 2>/dev/null || true)
    [ "$state" = idle ] && break
    for pid in "${started_pids[@]}"; do
        kill -0 "$pid" 2>/dev/null || die "a Slurm daemon exited at start (logs below)"
    done
    sleep 0.5
done
[ "$state" = idle ] || die "node $host is '$state', not idle, after 60 s (logs below)"
t_daemons=$(($(now_ms) - t0))
log "daemons up: node $host idle ($node), $(secs "$t_daemons") s"

# --- the render array and the merge ------------------------------------------------
# All of a job's records (an array has one per task, and one for its pending tasks) in a
# terminal state: print the states; else return 1.
job_states() {
    local states
    states=$(scontrol -o show job "$1" | grep -o 'JobState=[A-Z_]*' | cut -d= -f2) || return 1
    [ -n "$states" ] || return 1
    if grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE)$' <<<"$states"; then
        return 1
    fi
    echo "$states"
}
wait_job() {
    local deadline=$((SECONDS + TIMEOUT))
    until job_states "$1" >/dev/null; do
        [ "$SECONDS" -lt "$deadline" ] || die "job $1 did not finish in $TIMEOUT s: $(scontrol -o show job "$1")"
        sleep 0.2
    done
}

mkdir -p "$OUTDIR"
# Job ids start at 1 again in every run of this test: the job logs go to this run's
# temporary directory, not beside the parts, where an earlier run's would be mistaken for them.
logdir=$work/job-logs
touch "$work/submitted"
t0=$(now_ms)
log "submitting: N=$N RESTIR=$RESTIR SCENE=$SCENE RESTIR_ARGS=$RESTIR_ARGS"
submit_out=$(RESTIR=$RESTIR SCENE=$SCENE N=$N OUTDIR=$OUTDIR RESTIR_ARGS=$RESTIR_ARGS \
    RENDER_SBATCH_ARGS=$RENDER_SBATCH_ARGS OUTPUT="" LOGDIR="$logdir" "$here/submit.sh")
echo "$submit_out"
array_job=$(sed -n 's/^ARRAY_JOB_ID=//p' <<<"$submit_out")
merge_job=$(sed -n 's/^MERGE_JOB_ID=//p' <<<"$submit_out")
{ [ -n "$array_job" ] && [ -n "$merge_job" ]; } || die "submit.sh printed no job ids"
wait_job "$array_job"
t_array=$(($(now_ms) - t0))
log "array: job $array_job, $(secs "$t_array") s from submission to its last task's end"
t0=$(now_ms)
wait_job "$merge_job"
t_merge=$(($(now_ms) - t0))
log "merge: job $merge_job, $(secs "$t_merge") s after the array"

# --- checks ------------------------------------------------------------------------------
for f in "$logdir/render-${array_job}"_*.log "$logdir/merge-$merge_job.log"; do
    [ -f "$f" ] || continue
    echo "--- $f"
    cat "$f"
done
failed=0
echo "--- job states"
{ scontrol -o show job "$array_job"; scontrol -o show job "$merge_job"; } 2>/dev/null | awk '{
    for (i = 1; i <= NF; i++) if ($i ~ /^(JobId|ArrayTaskId|JobName|JobState|ExitCode|RunTime|NodeList)=/) printf "%s ", $i
    print ""
}' || true
array_states=$(job_states "$array_job")
tasks=$(wc -l <<<"$array_states")
if [ "$tasks" != "$N" ] || grep -qv '^COMPLETED$' <<<"$array_states"; then
    echo "FAIL: the array's $N tasks are not all COMPLETED: $(tr '\n' ' ' <<<"$array_states")" >&2
    failed=1
fi
merge_state=$(job_states "$merge_job")
echo "merge job $merge_job: $merge_state"
if [ "$merge_state" != COMPLETED ]; then
    echo "FAIL: the merge job is $merge_state" >&2
    failed=1
fi
output=$OUTDIR/merged.exr
if [ ! -s "$output" ] || [ -z "$(find "$output" -newer "$work/submitted")" ]; then
    echo "FAIL: $output was not written by this run" >&2
    failed=1
fi
[ "$failed" = 0 ] || exit 1

t_total=$(($(now_ms) - start_total))
echo "PASS: $N strips rendered by array job $array_job and merged by job $merge_job into $output"
printf 'timings (s): install %s, daemons up %s, array %s, merge %s, total %s (%s without the install)\n' \
    "$(secs "$t_install")" "$(secs "$t_daemons")" "$(secs "$t_array")" "$(secs "$t_merge")" \
    "$(secs "$t_total")" "$(secs $((t_total - t_install)))"
