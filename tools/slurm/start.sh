#!/usr/bin/env bash
# Brings up a single-node Slurm on this machine, loopback only, for tests/slurm.rs and for
# trying `splashdown sweep --emit slurm` by hand:
#   eval "$(tools/slurm/start.sh)"     # prints `export SLURM_CONF=...`
# Installs Debian's slurm-wlm and munge if they are missing (needs root and apt-get), writes a
# slurm.conf under target/slurm/ (or $SLURM_DIR), starts munged, slurmctld and slurmd, and
# waits until the node is idle. Running it again with everything up only checks the node.
# tools/slurm/stop.sh stops what it started.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
dir="${SLURM_DIR:-$root/target/slurm}"
mkdir -p "$dir"/state "$dir"/spool
conf="$dir/slurm.conf"
log() { echo "start.sh: $*" >&2; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
        log "slurm-wlm and munge are not installed and cannot be installed here (needs root and apt-get)"
        exit 2
    fi
    log "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >&2 || true
    apt-get install -y -q --no-install-recommends slurm-wlm munge >&2
fi

# munge: a key (the package normally makes one) and the daemon.
if [ ! -s /etc/munge/munge.key ]; then
    log "creating /etc/munge/munge.key"
    mkdir -p /etc/munge
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
    chmod 400 /etc/munge/munge.key
fi
mkdir -p /run/munge /var/log/munge /var/lib/munge
if ! munge -n >/dev/null 2>&1; then
    log "starting munged"
    if id munge >/dev/null 2>&1; then
        chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge
        su -s /bin/sh munge -c "munged" >&2 || munged --force >&2
    else
        munged --force >&2
    fi
    for _ in $(seq 50); do munge -n >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n >/dev/null || { log "munged did not start"; exit 1; }
fi

cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
cat > "$conf.new" <<CONF
# Single-node Slurm for splashdown's tests, written by tools/slurm/start.sh. Loopback only.
ClusterName=splashdown
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmctldParameters=enable_configless
AuthType=auth/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SchedulerType=sched/backfill
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
mv "$conf.new" "$conf"
export SLURM_CONF="$conf"

alive() { [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }
if ! alive "$dir/slurmctld.pid"; then
    log "starting slurmctld"
    slurmctld -f "$conf" -i >&2 || { tail -20 "$dir/slurmctld.log" >&2; exit 1; }
fi
if ! alive "$dir/slurmd.pid"; then
    log "starting slurmd"
    slurmd -f "$conf" -N localhost >&2 || { tail -20 "$dir/slurmd.log" >&2; exit 1; }
fi

state=""
for _ in $(seq 300); do
    state=$(sinfo -h -N -n localhost -o %T 2>/dev/null || true)
    case "$state" in
        idle*|mixed*|allocated*) break ;;
        down*|drain*) scontrol update NodeName=localhost State=RESUME >/dev/null 2>&1 || true ;;
    esac
    sleep 0.2
done
case "$state" in
    idle*|mixed*|allocated*) ;;
    *) log "node localhost is '$state' after 60 s"; tail -20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2; exit 1 ;;
esac
log "node localhost is $state ($cpus CPUs); SLURM_CONF=$conf"
echo "export SLURM_CONF=$conf"
