#!/usr/bin/env bash
# DEM throughput on a settled dense bed: particle-steps per second of the
# main phase (after pouring and settling) for spheres, AR 2 ellipsoids and
# n = 4 super-quadrics of equal volume, with the time split between broad
# phase, narrow phase, forces and integration; and LAMMPS granular (Debian
# package) on the same sphere bed. Writes bench/dem/RESULTS.md.
# Usage: bench/dem/run.sh [N_PARTICLES]   (default 5000)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
n="${1:-5000}"
sqdem="${SQDEM_BUILD_DIR:-$root/build}/bin/sqdem"
work="$root/runs/bench-dem"
mkdir -p "$work"
source "$here/shapes.sh"
out="$here/RESULTS.md"
{
  echo "# DEM throughput, settled bed of $n particles (d_v = 4 mm, Hertz-Mindlin, dt = 3.5e-5 s)"
  echo
  echo "Measured $(date -u +%Y-%m-%d) on $(nproc) cores, 1 rank; $(uptime | sed 's/.*load/load/')."
  echo "Main phase only (2000 steps after settling). Shares are of the whole run's DEM time."
  echo
  echo "| shape | particle-steps/s | contacts/particle | mean Newton its | fallbacks | broad | narrow | forces | integration |"
  echo "|---|---|---|---|---|---|---|---|---|"
} > "$out"
for shape in "${bench_shapes[@]}"; do
  bench_shape "$shape"
  "$sqdem" run "$here/bed.yaml" --out "$work/$shape" --overwrite --set "particles.0.count=$n" \
    --set "particles.0.semi_axes=$axes" --set "particles.0.blockiness=$blk" >"$work/$shape.log"
  /usr/bin/python3 - "$work/$shape" "$shape" >>"$out" <<'PY'
import csv, json, sys
d = json.load(open(sys.argv[1] + "/summary.json"))["dem"]
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1] + "/monitors/dem.csv") if not l.startswith("#"))]
last = rows[-1]
c, t = d["contact"], d["timers"]
total = sum(t.values())
share = lambda k: f"{100 * t[k] / total:.0f}%"
print(f"| {sys.argv[2]} | {d['main_particle_steps_per_s']:.3g} | {int(last['contacts']) / int(last['particles']):.2f} | "
      f"{c['mean_newton_iterations']:.2f} | {c['fallbacks']} | {share('broad_phase_s')} | {share('narrow_phase_s')} | "
      f"{share('forces_s')} | {share('integration_s')} |")
PY
done
if command -v lmp >/dev/null; then
  (cd "$work" && lmp -in "$here/in.bed" -var SETTLE 15000 -log lammps.log >/dev/null)
  /usr/bin/python3 - "$work/lammps.log" "$n" >>"$out" <<'PY'
import re, sys
loops = re.findall(r"Loop time of ([0-9.e+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", open(sys.argv[1]).read())
t, steps, atoms = loops[-1]
print(f"| LAMMPS granular, {atoms} spheres | {int(steps) * int(atoms) / float(t):.3g} | | | | | | | |")
PY
fi
echo "bench/dem: wrote $out"
