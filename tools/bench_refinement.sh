#!/usr/bin/env bash
# Refined against uniform, back to back on this machine (issue 11): each pair of cases is run
# to its end with `splashdown run` (no particle snapshots), measured with `splashdown compare`,
# and one figure line printed per run: case, steps, wall time and the accuracy metric, then the
# refined run's wall time as a fraction of the uniform one's.
#
#   Zhao drop, measured velocity: uniform dp 2.5 mm  vs  10 mm refined to 2.5 mm near the wedge
#   10° wedge at 5 m/s:           uniform dp 1.25 mm vs  5 mm refined to 1.25 mm near the wedge
#
# Usage: tools/bench_refinement.sh [--threads N] [zhao|wedge10]...   (default: both pairs)
# The uniform runs take about 6 minutes each on two cores. The machine's speed drifts over an
# hour: compare only runs made back to back, as here.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=()
pairs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) threads=(--threads "$2"); shift 2 ;;
    zhao|wedge10) pairs+=("$1"); shift ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
[ ${#pairs[@]} -gt 0 ] || pairs=(zhao wedge10)
cargo build --release --quiet --bin splashdown
bin=target/release/splashdown
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# run NAME CASE REFERENCE METRIC: prints "name particles steps wall metric" and the wall time.
run() {
  local name=$1 case=$2 reference=$3 metric=$4
  local log="$out/$name.log"
  "$bin" run "$case" "${threads[@]}" --set /output/snapshots=false --out "$out/$name.mcap" >"$log" 2>&1
  local line wall steps
  line=$(grep "steps to t" "$log" | tail -1)
  steps=$(echo "$line" | sed -E 's/.*: ([0-9]+) steps.*/\1/')
  wall=$(echo "$line" | sed -E 's/.* in ([0-9.]+) s .*/\1/')
  local value
  value=$("$bin" compare "$out/$name.mcap" --reference "$reference" | grep -F "$metric" | head -1 \
    | sed -E 's/^ +//; s/  +/ | /g')
  printf '%-34s steps %6s  wall %7.1f s  %s\n' "$name" "$steps" "$wall" "$value" >&2
  echo "$wall"
}

for p in "${pairs[@]}"; do
  case "$p" in
    zhao)
      u=$(run zhao_uniform_2.5mm cases/zhao1996_wedge30_measured_velocity_2d.json \
        zhao1996_wedge30_drop "peak section force vs nonlinear 2D")
      r=$(run zhao_refined_10_to_2.5mm cases/zhao1996_wedge30_measured_velocity_refined_2d.json \
        zhao1996_wedge30_drop "peak section force vs nonlinear 2D")
      "$bin" compare "$out/zhao_refined_10_to_2.5mm.mcap" --reference zhao1996_wedge30_drop \
        | grep -F -e "time of peak vs nonlinear 2D" -e "time of peak plateau vs nonlinear 2D" >&2
      ;;
    wedge10)
      u=$(run wedge10_uniform_1.25mm cases/wedge10_constant_speed_2d.json \
        wedge_constant_speed "force coefficient C vs similarity")
      r=$(run wedge10_refined_5_to_1.25mm cases/wedge10_constant_speed_refined_2d.json \
        wedge_constant_speed "force coefficient C vs similarity")
      ;;
  esac
  awk -v u="$u" -v r="$r" -v p="$p" \
    'BEGIN { printf "%s: refined wall time %.1f s = 1/%.1f of uniform %.1f s\n", p, r, u / r, u }' >&2
done
