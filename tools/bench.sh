#!/usr/bin/env bash
# Speed figures of this build (benches/speed.rs): one figure line per benchmark with particles,
# steps, wall time, particle-steps/s, pair interactions/s, bytes per particle, SIMD path and
# threads. Usage: tools/bench.sh [BENCH...] | [--case FILE] [--end-time T] [--threads N]
# (BENCH: dam_break_2d dam_break_3d_obstacle wedge30_half threads scaling; default all).
# tools/bench_speed.sh compares with an older commit. The machine's speed drifts over an hour:
# compare only runs made back to back.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --bench speed -- "$@"
