#!/bin/bash
# A one-node Slurm cluster on this machine, and the shard example end to
# end: installs Slurm and munge from the distribution's packages (Debian or
# Ubuntu; needs root), starts munged, slurmctld and slurmd on localhost,
# submits EXPERIMENT [default: experiments/unicycle.toml] in N = 4 shards
# (job array + dependent merge), waits, and checks the merged result
# against `diffeolab run --shards 4` with cmp.
#
#   sudo scripts/slurm/local-cluster.sh [EXPERIMENT] [WORK]
#   sudo DIFFEOLAB=/path/to/diffeolab scripts/slurm/local-cluster.sh   (a binary user: no cargo build)
#
# Leaves the cluster running (stop it with: scripts/slurm/local-cluster.sh --stop,
# which stops only the daemons this script started, by the PIDs it recorded).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
conf_dir=/etc/slurm
# The daemons this script started, one "NAME PID" a line; --stop stops
# exactly these (never a daemon someone else started).
started=/run/diffeolab-local-cluster.pids
if [ "${1:-}" = --stop ]; then
    [ -s "$started" ] || { echo "nothing to stop: $started lists no daemon this script started"; exit 0; }
    while read -r name pid; do
        if [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ]; then
            kill "$pid" || true
            for _ in $(seq 20); do [ -d "/proc/$pid" ] || break; sleep 0.5; done
            echo "stopped $name (pid $pid)"
        else
            echo "$name (pid $pid) is no longer running"
        fi
    done < "$started"
    rm -f "$started"
    exit 0
fi
EXPERIMENT=$(realpath "${1:-$repo/experiments/unicycle.toml}")
WORK=$(realpath -m "${2:-/tmp/diffeolab-slurm}")
N=4

step() { echo "== $*"; }

# Record a daemon this script started: its name and the PID from its pid
# file (waiting briefly for the file).
remember() {
    local name=$1 pidfile=$2 pid=""
    for _ in $(seq 20); do [ -s "$pidfile" ] && break; sleep 0.25; done
    pid=$(cat "$pidfile" 2>/dev/null || true)
    [ -n "$pid" ] || pid=$(pgrep -n -x "$name" || true)
    [ -n "$pid" ] && echo "$name $pid" >> "$started"
}

install() {
    if command -v slurmctld >/dev/null && command -v munged >/dev/null; then return; fi
    step "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
}

configure() {
    step "configuring a one-node cluster (localhost)"
    local cpus mem
    cpus=$(nproc)
    mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
    mkdir -p "$conf_dir" /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /var/lib/munge /var/log/munge
    chown -R munge:munge /run/munge /var/lib/munge /var/log/munge /etc/munge 2>/dev/null || true
    [ -s /etc/munge/munge.key ] || { mungekey --create 2>/dev/null || create-munge-key -f; }
    chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
    cat > "$conf_dir/slurm.conf" <<CONF
ClusterName=diffeolab-local
SlurmctldHost=localhost
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmdSpoolDir=/var/spool/slurmd
StateSaveLocation=/var/spool/slurmctld
SlurmUser=root
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
NodeName=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
    rm -f "$conf_dir/cgroup.conf"   # the defaults (cgroup/v1 or v2, autodetected) work here
}

start() {
    step "starting munged, slurmctld, slurmd"
    if ! pgrep -x munged >/dev/null; then
        runuser -u munge -- munged --force
        remember munged /run/munge/munged.pid
    fi
    for _ in $(seq 20); do [ -S /run/munge/munge.socket.2 ] && break; sleep 0.5; done
    if ! pgrep -x slurmctld >/dev/null; then slurmctld; remember slurmctld /run/slurmctld.pid; fi
    if ! pgrep -x slurmd >/dev/null; then slurmd; remember slurmd /run/slurmd.pid; fi
    for _ in $(seq 60); do
        sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
        scontrol update nodename=localhost state=resume >/dev/null 2>&1 || true
        sleep 1
    done
    sinfo
}

build() {
    if [ -n "${DIFFEOLAB:-}" ]; then
        DIFFEOLAB=$(command -v "$DIFFEOLAB" || true)
        [ -x "$DIFFEOLAB" ] || { echo "DIFFEOLAB is set but is not an executable: ${DIFFEOLAB:-?}" >&2; exit 2; }
        step "using the binary DIFFEOLAB=$DIFFEOLAB (no build)"
        export DIFFEOLAB
        return
    fi
    step "building diffeolab (release; set DIFFEOLAB to use a binary instead)"
    (cd "$repo" && cargo build --release --quiet)
    export DIFFEOLAB="$repo/target/release/diffeolab"
}

run_example() {
    step "submitting $EXPERIMENT in $N shards to Slurm (work: $WORK)"
    rm -rf "$WORK"; mkdir -p "$WORK"
    local t0 merge_job
    t0=$(date +%s)
    merge_job=$("$repo/scripts/slurm/submit.sh" "$EXPERIMENT" "$N" "$WORK")
    echo "merge job $merge_job"
    while squeue -h -j "$merge_job" 2>/dev/null | grep -q .; do sleep 2; done
    local state
    state=$(sacct -n -X -j "$merge_job" -o State 2>/dev/null | head -1 | tr -d ' ' || true)
    echo "Slurm run done in $(( $(date +%s) - t0 )) s ${state:+(merge job: $state)}"
    [ -f "$WORK/merged/model.npz" ] || { echo "FAIL: no merged model; see $WORK/*.out"; cat "$WORK"/*.out || true; exit 1; }
    step "the same on this machine: diffeolab run --shards $N"
    "$DIFFEOLAB" run "$EXPERIMENT" --shards "$N" --out "$WORK/run-shards" --state "$WORK/run-shards.npz" --quiet
    step "comparing (cmp)"
    for f in model.npz distance.csv anti_distance.csv summary.json; do
        # summary.json's "timings" line is wall time, not reproducible
        cmp <(grep -v '"timings"' "$WORK/merged/$f") <(grep -v '"timings"' "$WORK/run-shards/$f")
        echo "identical: $f"
    done
    cmp "$WORK/merged/state.npz" "$WORK/run-shards.npz"
    echo "identical: state.npz"
    echo "PASS: the Slurm job array + merge equals run --shards $N byte for byte"
}

install
configure
start
build
run_example
