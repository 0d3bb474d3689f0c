#!/usr/bin/env bash
# One machine's cores as MPI ranks or as threads: whole `splashdown run` commands of a case
# on 1 rank x N threads (the MPI binary without mpiexec, the one-process path) and on N ranks
# x 1 thread (mpiexec -n N), alternating, PAIRS times; prints each wall time, the median
# ratio, and the ranks' halo bytes a step and redistributions (from the MPI run's summary).
# Builds the MPI binary with tools/mpi/build.sh.
#
# Usage: tools/bench_mpi.sh [--pairs N] [--ranks N] [CASE:END_TIME]
# Default: the 3D obstacle case to 0.05 s, 2 ranks, 2 pairs.
set -euo pipefail
cd "$(dirname "$0")/.."
pairs=2
ranks=2
case_arg=cases/dam_break_3d_obstacle.json:0.05
while [ $# -gt 0 ]; do
  case "$1" in
    --pairs) pairs="$2"; shift 2 ;;
    --ranks) ranks="$2"; shift 2 ;;
    *) case_arg="$1"; shift ;;
  esac
done
. tools/common.sh
bin=$(tools/mpi/build.sh)
machine_line
case_file=${case_arg%%:*}
end=${case_arg#*:}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
args=(run "$case_file" --out "$out/run.mcap")
[ -n "$end" ] && [ "$end" != "$case_file" ] && args+=(--end-time "$end")
wall() { # command... -> seconds of the whole command; its stderr kept in $out/log
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null 2>"$out/log"
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}
ratios=()
for p in $(seq "$pairs"); do
  a=$(wall "$bin" "${args[@]}" --threads "$ranks")
  b=$(wall mpiexec -n "$ranks" "$bin" "${args[@]}" --threads 1)
  # The MPI run's summary metadata (rank 0 writes it into the recording).
  halo=$(for k in load_imbalance halo_bytes_per_step redistributions rebalances; do
    strings "$out/run.mcap" | grep -o "\"$k\":[0-9.e+-]*" | head -1; done | tr '\n' ' ' || true)
  r=$(echo "$b / $a" | bc -l)
  ratios+=("$r")
  printf '%s: 1 rank x %s threads %.2f s, %s ranks x 1 thread %.2f s (%.3f of the threads'"'"'), %s\n' \
    "$case_arg" "$ranks" "$a" "$ranks" "$b" "$r" "$halo"
done
printf '%s\n' "${ratios[@]}" | sort -g | awk '{v[NR]=$1} END {m=(NR%2)?v[(NR+1)/2]:(v[NR/2]+v[NR/2+1])/2; printf "median ranks/threads time: %.3f\n", m}'
