#!/usr/bin/env bash
# Speed figures on the benchmark case (default cases/dam_break_2d.json, to its end_time):
# particles, steps, wall time, particle-steps/s and pair interactions/s.
# Usage: tools/bench.sh [--case FILE] [--end-time T] [--threads N]
# The machine's speed drifts over an hour: compare only runs made back to back.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --bench dam_break -- "$@"
