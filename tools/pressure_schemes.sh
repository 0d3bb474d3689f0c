#!/usr/bin/env bash
# The surface-pressure schemes on the slamming cases (issue 36): runs the refined 30° and 10°
# wedges at 5 m/s and the refined measured-velocity Zhao drop (the main job) with each scheme,
# compares each recording with its reference, prints one markdown table of what
# docs/pressure.md shows (force coefficient or peak force, force noise, Cp_max and z_max by both
# measures, the viscous share, particle-steps/s), and draws the 30° wedge's window-mean profiles
# of the three schemes to cases/figures/wedge30_refined_schemes.png.
#
# Schemes (the case's own settings otherwise):
#   classic     as shipped: Monaghan α (0.1), Fourtakas δ = 0.1 (and β = 2 on the Zhao case);
#   riemann     sph.riemann (limiter 3), α = β = 0, no density diffusion;
#   delta_plus  δ⁺-SPH: Antuono δ = 0.1, sph.shifting, α = 0.02, β = 0.
#
# Usage: tools/pressure_schemes.sh [OUT_DIR]   (recordings kept in OUT_DIR, default
# target/pressure_schemes); about 15 minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/pressure_schemes}
mkdir -p "$out"
cargo build --release --quiet
bin=target/release/splashdown
declare -A sets=(
  [classic]=""
  [riemann]='--set /sph/viscosity_alpha=0 --set /sph/viscosity_beta=0 --set /sph/density_diffusion={"model":"none"} --set /sph/riemann={}'
  [delta_plus]='--set /sph/viscosity_alpha=0.02 --set /sph/viscosity_beta=0 --set /sph/density_diffusion={"model":"antuono","delta":0.1} --set /sph/shifting={}'
)
cases=(
  "wedge30_constant_speed_refined_2d:wedge_constant_speed"
  "wedge10_constant_speed_refined_2d:wedge_constant_speed"
  "zhao1996_wedge30_measured_velocity_refined_2d:zhao1996_wedge30_drop"
)
for entry in "${cases[@]}"; do
  name=${entry%%:*}
  reference=${entry##*:}
  for scheme in classic riemann delta_plus; do
    rec="$out/${name}_$scheme.mcap"
    # shellcheck disable=SC2086 # the settings are words
    $bin run "cases/$name.json" ${sets[$scheme]} --out "$rec" 2>&1 | grep "steps to" > "$out/${name}_$scheme.run"
    $bin compare "$rec" --reference "$reference" --json > "$out/${name}_$scheme.json"
  done
done
python3 - "$out" "${cases[@]}" <<'PY'
import json, re, sys
out, cases = sys.argv[1], [c.split(":")[0] for c in sys.argv[2:]]
def metric(ms, name):
    for m in ms:
        if m["name"].startswith(name):
            return m
    return None
def pct(m):
    return "" if m is None or m["error_percent"] is None else f"{m['error_percent']:+.1f} %"
def val(m, unit=""):
    return "" if m is None else f"{m['value']:.1f}{unit}"
print("| case | scheme | C (wedges) or peak force (Zhao) vs reference | force noise (wedges) or largest surface pressure after 0.5 ms (Zhao) | Cp_max (per sample) | z_max (per sample) | Cp_max (mean profile) | z_max (mean profile) | viscous share | M particle-steps/s |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for case in cases:
    for scheme in ["classic", "riemann", "delta_plus"]:
        ms = json.load(open(f"{out}/{case}_{scheme}.json"))["metrics"]
        run = open(f"{out}/{case}_{scheme}.run").read()
        rate = re.search(r"\(([0-9.]+) M particle-steps/s", run)
        force = metric(ms, "force coefficient C vs similarity") or metric(ms, "peak section force vs nonlinear 2D")
        share = metric(ms, "viscous share")
        label = {"wedge30_constant_speed_refined_2d": "refined 30° wedge",
                 "wedge10_constant_speed_refined_2d": "refined 10° wedge",
                 "zhao1996_wedge30_measured_velocity_refined_2d": "main job (Zhao, measured velocity)"}.get(case, case)
        row = [label, scheme, pct(force), val(metric(ms, "force noise"), " %"),
               pct(metric(ms, "Cp_max along the surface (window mean)")),
               pct(metric(ms, "z_max/(Vt) of the surface peak (window mean)")),
               pct(metric(ms, "Cp_max of the window-mean profile")),
               pct(metric(ms, "z_max/(Vt) of the window-mean profile")),
               val(share, " %"), rate.group(1) if rate else ""]
        if "zhao" in case:
            p = metric(ms, "largest surface pressure after")
            row[3] = "" if p is None else f"surface max {p['value']:.0f} kPa"
        print("| " + " | ".join(row) + " |")
PY
name=wedge30_constant_speed_refined_2d
for s in classic riemann delta_plus; do cp "$out/${name}_$s.mcap" "$out/$s.mcap"; done
$bin plot "$out/classic.mcap" --also "$out/riemann.mcap" --also "$out/delta_plus.mcap" \
  --reference wedge_constant_speed --out cases/figures/wedge30_refined_schemes.png > /dev/null
echo "figure: cases/figures/wedge30_refined_schemes.png" >&2
