#!/usr/bin/env bash
# Stability against the time step, per shape family (issue 4): for each
# fraction alpha of the Rayleigh time (eq. 22), (a) the restitution of a
# central wall impact (Hertz-Mindlin, e = 0.5, 0.5 m/s) and (b) whether a
# poured and settled bed of 400 particles stays at rest (rms speed after a
# further 0.05 s). Writes bench/dem/STABILITY.md.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
sqdem="${SQDEM_BUILD_DIR:-$root/build}/bin/sqdem"
work="$root/runs/bench-stability"
mkdir -p "$work"
source "$here/shapes.sh"
out="$here/STABILITY.md"
{
  echo "# DEM stability against the time step"
  echo
  echo "Measured $(date -u +%Y-%m-%d); script bench/dem/stability.sh. alpha = dt / t_Rayleigh (eq. 22, d_p = 2 min(a,b,c))."
  echo "e: restitution of a central wall impact (input 0.5; error in % of it). bed: rms speed of a settled bed of 400"
  echo "after 0.05 s more (stable if < 1e-2 m/s; 'blown up' if particles were lost or the speed exceeds 1 m/s)."
  echo
  echo "| shape | alpha | e measured | e error % | bed rms speed [m/s] | bed |"
  echo "|---|---|---|---|---|---|"
} > "$out"
for shape in "${bench_shapes[@]}"; do
  bench_shape "$shape"
  for alpha in 0.1 0.2 0.3 0.5 0.7 1.0; do
    set +e
    "$sqdem" run "$here/impact.yaml" --out "$work/$shape-$alpha-impact" --overwrite \
      --set "particles.0.semi_axes=$axes" --set "particles.0.blockiness=$blk" \
      --set "dem.rayleigh_fraction=$alpha" >/dev/null 2>&1
    "$sqdem" run "$here/bed.yaml" --out "$work/$shape-$alpha-bed" --overwrite --set particles.0.count=400 \
      --set "particles.0.semi_axes=$axes" --set "particles.0.blockiness=$blk" --set dem.dt=0 \
      --set "dem.rayleigh_fraction=$alpha" --set dem.end_time=0.05 >/dev/null 2>&1
    set -e
    /usr/bin/python3 - "$work/$shape-$alpha" "$shape" "$alpha" >>"$out" <<'PY'
import csv, json, math, os, sys
base, shape, alpha = sys.argv[1:4]
def rows(d):
    p = d + "/monitors/dem.csv"
    if not os.path.exists(p):
        return []
    return [r for r in csv.DictReader(l for l in open(p) if not l.startswith("#"))]
imp = rows(base + "-impact")
if imp:
    k0 = float(imp[0]["kinetic_translational"]) + float(imp[0]["kinetic_rotational"])
    k1 = float(imp[-1]["kinetic_translational"]) + float(imp[-1]["kinetic_rotational"])
    e = math.sqrt(k1 / k0)
    e_s, err = f"{e:.4f}", f"{100 * abs(e - 0.5) / 0.5:.2f}"
else:
    e_s, err = "failed", "-"
bed = rows(base + "-bed")
if bed:
    v = float(bed[-1]["rms_speed"])
    lost = int(bed[-1]["particles"]) < 400
    verdict = "blown up" if (lost or v > 1 or v != v) else ("stable" if v < 1e-2 else "moving")
    v_s = f"{v:.2e}"
else:
    v_s, verdict = "-", "failed"
print(f"| {shape} | {alpha} | {e_s} | {err} | {v_s} | {verdict} |")
PY
  done
done
echo "bench/dem: wrote $out"
