#!/usr/bin/env bash
# Whole `splashdown run` commands, as a user times them, on an older build and on this one,
# alternating old and new (the machine drifts 10-20 % over minutes): builds BASE (default
# 211ca48) in a worktree under target/bench-base, then runs each case PAIRS times each way with
# the case's own recording settings, and prints every wall time and the median ratio. The old
# build runs each case as the base commit shipped it (its own copy of the file, which need not
# know the newer fields) when the base has the file, else this tree's.
#
# Usage: tools/bench_run.sh [--base COMMIT] [--pairs N] [CASE:END_TIME ...]
# Default cases: the 2D dam break to 0.1 s, the 3D obstacle case to 0.05 s, the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
base=211ca48
pairs=3
cases=()
while [ $# -gt 0 ]; do
  case "$1" in
    --base) base="$2"; shift 2 ;;
    --pairs) pairs="$2"; shift 2 ;;
    *) cases+=("$1"); shift ;;
  esac
done
[ ${#cases[@]} -gt 0 ] || cases=(cases/dam_break_2d.json:0.1 cases/dam_break_3d_obstacle.json:0.05 cases/zhao1996_wedge30_measured_velocity_refined_2d.json:)
root=$(pwd)
. tools/common.sh
wt=$(base_worktree "$root" "$base")
echo "building $base (old) and this tree (new)..." >&2
(cd "$wt" && CARGO_TARGET_DIR="$root/target/bench-base/target-$base" cargo build --release --quiet)
cargo build --release --quiet
old="$root/target/bench-base/target-$base/release/splashdown"
new="${CARGO_TARGET_DIR:-$root/target}/release/splashdown"
machine_line
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
wall() { # binary case end -> seconds of the whole command
  local t0 t1
  t0=$(date +%s.%N)
  if [ -n "$3" ]; then "$1" run "$2" --end-time "$3" --out "$out/run.mcap" 2>/dev/null >/dev/null
  else "$1" run "$2" --out "$out/run.mcap" 2>/dev/null >/dev/null; fi
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }'
}
for spec in "${cases[@]}"; do
  c="${spec%%:*}"; e="${spec#*:}"
  oc="$c"
  if [ -f "$wt/$c" ]; then oc="$wt/$c"; fi
  ratios=()
  for _ in $(seq "$pairs"); do
    o=$(wall "$old" "$oc" "$e"); n=$(wall "$new" "$c" "$e")
    r=$(awk -v o="$o" -v n="$n" 'BEGIN { printf "%.3f", o / n }')
    ratios+=("$r")
    echo "$c${e:+ to $e s}: old $base $o s, new $n s, old/new $r"
  done
  med=$(printf '%s\n' "${ratios[@]}" | sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }')
  echo "median old/new  $c: ${med}x"
done
