#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on localhost, to test the Slurm profile
# (profiles/slurm/) end to end: tests/test_slurm.py drives it, a developer can too.
#
#   local_slurm.sh install          apt-get install Debian's slurm-wlm and munge (root)
#   local_slurm.sh start STATE_DIR  write /etc/slurm/slurm.conf, start munged (unless one is
#                                   already answering), slurmctld and slurmd; wait until the
#                                   node is idle
#   local_slurm.sh stop STATE_DIR   stop the daemons this script started (by the process ids it
#                                   recorded in STATE_DIR), restore a previous slurm.conf
#
# Why it looks like this:
# - slurm.conf sits at Slurm's default location, not behind SLURM_CONF: the Snakemake jobstep
#   plugin strips SLURM_* variables inside jobs, so srun there would not find it otherwise.
# - There is no accounting database; MinJobAge=300 keeps finished jobs visible to squeue long
#   enough for Snakemake's status checks (the profile sets slurm-status-command: squeue).
# - munged refuses to run as root: it runs as the munge user (setpriv execs it, so the
#   recorded pid is munged's own).
# - The node has a fixed name (NODE_NAME) that differs from the host name, so slurmd gets -N.
# - Scheduling latency is cut for a test of short jobs: the FIFO scheduler (sched/builtin: no
#   backfill pass to wait for) and no delay before a submitted batch job is scheduled
#   (batch_sched_delay=0; sched_min_interval=0 does not throttle scheduling after each event).
# Every wait is bounded (WAIT_SECONDS).
set -euo pipefail

NODE_NAME=eyebench-node
PARTITION=debug
SLURM_CONF=/etc/slurm/slurm.conf
MARKER="# written by eyebench workflow/cluster/local_slurm.sh"
WAIT_SECONDS=${WAIT_SECONDS:-60}

die() { echo "local_slurm.sh: $*" >&2; exit 1; }
need_root() { [ "$(id -u)" -eq 0 ] || die "must run as root"; }

wait_for() { # wait_for DESCRIPTION COMMAND...: retry COMMAND every 0.5 s up to WAIT_SECONDS
    local what=$1; shift
    local deadline=$((SECONDS + WAIT_SECONDS))
    until "$@" >/dev/null 2>&1; do
        [ "$SECONDS" -lt "$deadline" ] || return 1
        sleep 0.5
    done
    echo "local_slurm.sh: $what"
}

do_install() {
    need_root
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null \
        && command -v munged >/dev/null && command -v sbatch >/dev/null; then
        echo "local_slurm.sh: slurm-wlm and munge already installed"
        return
    fi
    command -v apt-get >/dev/null || die "apt-get not found"
    export DEBIAN_FRONTEND=noninteractive
    timeout 600 apt-get update -q
    timeout 900 apt-get install -y -q --no-install-recommends slurm-wlm munge
}

munge_ok() { munge -n </dev/null | unmunge >/dev/null; }

write_conf() {
    local dir=$1
    local cpus mem host
    cpus=$(nproc)
    # 80 % of the RAM, so that Snakemake's default mem_mb requests fit
    mem=$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.8}' /proc/meminfo)
    host=$(hostname -s)
    if [ -f "$SLURM_CONF" ] && ! grep -qF "$MARKER" "$SLURM_CONF"; then
        cp -p "$SLURM_CONF" "$dir/slurm.conf.orig"
    fi
    mkdir -p "$(dirname "$SLURM_CONF")"
    cat >"$SLURM_CONF" <<EOF
$MARKER (state in $dir)
ClusterName=eyebench
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MinJobAge=300
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
Waittime=0
NodeName=$NODE_NAME NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=$PARTITION Nodes=$NODE_NAME Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
    need_root
    local dir=${1:?usage: local_slurm.sh start STATE_DIR}
    mkdir -p "$dir"/state "$dir"/spool "$dir"/log
    dir=$(cd "$dir" && pwd)
    for d in munged slurmctld slurmd; do
        if [ -f "$dir/$d.started" ] && kill -0 "$(cat "$dir/$d.started")" 2>/dev/null; then
            die "$d already started from $dir (pid $(cat "$dir/$d.started")); stop it first"
        fi
    done
    for exe in munged slurmctld slurmd sbatch; do
        command -v "$exe" >/dev/null || die "$exe not found: run 'local_slurm.sh install' first"
    done

    if munge_ok; then
        echo "local_slurm.sh: a munged is already answering; using it"
    else
        install -d -o munge -g munge -m 0755 /run/munge
        [ -s /etc/munge/munge.key ] || setpriv --reuid=munge --regid=munge --init-groups mungekey --create
        # -F: stay in the foreground, so that $! is the daemon's pid
        nohup setpriv --reuid=munge --regid=munge --init-groups \
            munged -F --log-file="$dir/log/munged.log" \
            >"$dir/log/munged.out" 2>&1 &
        echo $! >"$dir/munged.started"
        wait_for "munged is up" munge_ok || die "munged did not answer within ${WAIT_SECONDS}s"
    fi

    write_conf "$dir"
    nohup slurmctld -D -i >"$dir/log/slurmctld.out" 2>&1 &
    echo $! >"$dir/slurmctld.started"
    wait_for "slurmctld is up" scontrol ping \
        || { tail -20 "$dir/log/slurmctld.out" "$dir/log/slurmctld.log" >&2 || true
             die "slurmctld did not answer within ${WAIT_SECONDS}s"; }
    nohup slurmd -D -N "$NODE_NAME" >"$dir/log/slurmd.out" 2>&1 &
    echo $! >"$dir/slurmd.started"
    node_idle() { sinfo -h -n "$NODE_NAME" -o %T | grep -q '^idle'; }
    wait_for "node $NODE_NAME is idle" node_idle \
        || { tail -20 "$dir/log/slurmd.out" "$dir/log/slurmd.log" >&2 || true
             sinfo -N -l >&2 || true
             die "node $NODE_NAME not idle within ${WAIT_SECONDS}s"; }
}

stop_pid() { # stop_pid NAME DIR: TERM the recorded pid, KILL it after WAIT_SECONDS
    local name=$1 dir=$2 pid
    [ -f "$dir/$name.started" ] || return 0
    pid=$(cat "$dir/$name.started")
    if kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid" 2>/dev/null || true
        wait_for "$name (pid $pid) stopped" sh -c "! kill -0 $pid" \
            || { kill -KILL "$pid" 2>/dev/null || true; echo "local_slurm.sh: killed $name ($pid)"; }
    fi
    rm -f "$dir/$name.started"
}

stop() {
    local dir=${1:?usage: local_slurm.sh stop STATE_DIR}
    [ -d "$dir" ] || die "no state directory $dir"
    dir=$(cd "$dir" && pwd)
    if [ -f "$dir/slurmctld.started" ] && kill -0 "$(cat "$dir/slurmctld.started")" 2>/dev/null; then
        # jobs left by an interrupted run: their job steps would outlive slurmd
        timeout 20 scancel --state=PENDING,RUNNING --user="$(id -un)" 2>/dev/null || true
        no_jobs() { [ -z "$(squeue -h -t RUNNING,COMPLETING -o %i 2>/dev/null)" ]; }
        wait_for "no job left running" no_jobs || echo "local_slurm.sh: jobs still running" >&2
    fi
    stop_pid slurmd "$dir"
    stop_pid slurmctld "$dir"
    stop_pid munged "$dir"
    if [ -f "$dir/slurm.conf.orig" ]; then
        cp -p "$dir/slurm.conf.orig" "$SLURM_CONF"
    elif [ -f "$SLURM_CONF" ] && grep -qF "$MARKER (state in $dir)" "$SLURM_CONF"; then
        rm -f "$SLURM_CONF"
    fi
}

case "${1:-}" in
    install) do_install ;;
    start) start "${2:-}" ;;
    stop) stop "${2:-}" ;;
    *) echo "usage: $0 install | start STATE_DIR | stop STATE_DIR" >&2; exit 2 ;;
esac
