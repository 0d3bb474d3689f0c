#!/usr/bin/env bash
# Stops the slurmd and slurmctld that tools/slurm/start.sh started (munged is left running).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
dir="${SLURM_DIR:-$root/target/slurm}"
for d in slurmd slurmctld; do
    if [ -s "$dir/$d.pid" ]; then
        kill "$(cat "$dir/$d.pid")" 2>/dev/null || true
        rm -f "$dir/$d.pid"
    fi
done
