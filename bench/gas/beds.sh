#!/bin/bash
# Gas step on bed grids, before and after: writes bench/gas/RESULTS-beds.md.
# Usage: bench/gas/beds.sh BUILD [BEFORE_SRC BEFORE_BUILD] [windows] [steps]
#   BUILD         this tree's build (bin/bench_gas_beds, bin/sqdem)
#   BEFORE_SRC/BEFORE_BUILD  a source tree and build of the commit to compare with
#                 (its lib/libsqdem_core.so; bench_gas_beds.cpp is compiled against it)
# Part 1: frozen beds (bench_gas_beds, 1 and 2 ranks). Part 2: the coupled
# paper-bed slice (cases/paper-bed/bubbling.yaml + slice.set from a settled
# bed; SETTLED=run dir, default the slice umf run), gas ms per step from summary.json.
set -e
here=$(cd "$(dirname "$0")" && pwd); root=$(cd "$here/../.." && pwd)
B=$(cd "${1:?build dir}" && pwd); BS=${2:-}; BB=${3:-}; W=${4:-5}; S=${5:-20}
SETTLED=${SETTLED:-/work/runs/paper-bed/slice-umf-ar2.0-di-felice-1994}
out="$here/RESULTS-beds.md"; tmp=$(mktemp -d)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { mpirun --oversubscribe -np "$@"; }
if [[ -n "$BB" ]]; then
  c++ -O3 -DNDEBUG -std=c++17 -I"$BS/core/include" -I"$BB/include" -isystem /usr/include/trilinos \
    -isystem /usr/lib/x86_64-linux-gnu/openmpi/include -isystem /usr/lib/x86_64-linux-gnu/openmpi/include/openmpi \
    "$here/bench_gas_beds.cpp" -o "$tmp/bench_gas_beds_before" -Wl,-rpath,"$BB/lib" "$BB/lib/libsqdem_core.so" \
    -ltrilinos_kokkoscore -lyaml-cpp -L/usr/lib/x86_64-linux-gnu/openmpi/lib -lmpi_cxx -lmpi -ldl
fi
head='| bed | grid | cells | ranks | us/cell/step CPU, median [min, max] | wall | its/solve | momentum sweeps | max mass resid / rhs | max rms mass resid / (U/h_z) | predictor | solve 1 | solve 2 | assembly | corrector updates | explicit terms | ghosts | bookkeeping |
|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|'
{
  echo "# Gas step on bed grids: before and after"
  echo
  echo "Written by \`bench/gas/beds.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'); load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo "After: $(git -C "$root" rev-parse --short HEAD)$( [[ -n "$BS" ]] && echo "; before: $(git -C "$BS" rev-parse --short HEAD)")."
  echo
  echo "## Frozen beds (bench_gas_beds.cpp): $W windows of $S steps (the 10^5 grid: of $((S / 5 > 2 ? S / 5 : 2))) after 20 warm-up steps (5 on the 10^5 grid)"
  echo
  echo "us/cell/step: thread CPU time per PISO step (max over ranks) per cell, median over the windows [min, max];"
  echo "wall: the median wall time (inflated by the load). The split columns (after only) are us/cell/step of the"
  echo "solver's own wall-clock timers (GasStepTimes), medians over the windows; solve n = setup + iterate."
  echo
  for ranks in 1 2; do
    if [[ -n "$BB" ]]; then
      echo "### Before, $ranks rank(s)"; echo; echo "$head"
      mpi $ranks "$tmp/bench_gas_beds_before" "$W" "$S"; echo
    fi
    echo "### After, $ranks rank(s)"; echo; echo "$head"
    mpi $ranks "$B/bin/bench_gas_beds" "$W" "$S"; echo
  done
} > "$tmp/part1.md"
# Part 2: the coupled slice, 0.1 s of bubbling (480 gas steps), 3 runs per binary.
args=()
while IFS= read -r line; do [[ -z "$line" || "$line" == \#* ]] && continue; args+=(--set "$line"); done <"$root/cases/paper-bed/slice.set"
slice() {  # binary out
  "$1" run "$root/cases/paper-bed/bubbling.yaml" --out "$2" "${args[@]}" \
    --set 'observers.7.probes=[{name: bottom, point: [0.024, 0.012, 0.006]}, {name: top, point: [0.024, 0.012, 1.002]}]' \
    --set "dem.initial_state=$SETTLED" --set dem.end_time=0.1 --set output.snapshot_interval=0 \
    --set output.checkpoint_interval=0 >"$2.log" 2>&1
}
for r in 1 2 3; do
  [[ -n "$BB" ]] && slice "$BB/bin/sqdem" "$tmp/before$r"
  slice "$B/bin/sqdem" "$tmp/after$r"
done
/usr/bin/python3 - "$tmp" "$([[ -n "$BB" ]] && echo 1 || echo 0)" >"$tmp/part2.md" <<'PY'
import json, sys, statistics, glob, os
tmp, have_before = sys.argv[1], sys.argv[2] == "1"
print("## Coupled paper-bed slice (4 x 2 x 84, 2000 AR-2 ellipsoids, U = 1.95 m/s, 0.1 s = 480 gas steps from the settled bed), 3 runs each\n")
print("gas ms/step: the coupler's gas timer (coupling.timers.gas_s) per gas step, wall time; median [min, max].\n")
print("| build | gas ms/step | us/cell/step | pressure its/step (2 solves) | gas share of the run | mean bed pressure drop, t >= 0.05 s [Pa] |")
print("|---|---|---|---|---|---|")
for tag in (["before"] if have_before else []) + ["after"]:
    ms, its, share, dp = [], [], [], []
    for d in sorted(glob.glob(os.path.join(tmp, tag + "[0-9]"))):
        s = json.load(open(os.path.join(d, "summary.json")))
        dem = s.get("dem", s)
        c = dem["coupling"]
        t = c["timers"]
        ms.append(1e3 * t["gas_s"] / c["gas_steps"])
        its.append(c["mean_pressure_iterations"])
        share.append(t["gas_s"] / (t["gas_s"] + t["dem_s"] + t["coupling_s"]))
        rows = [l.split(",") for l in open(os.path.join(d, "monitors", "pressure.csv")).read().split("\n")[2:] if l]
        late = [float(r[3]) for r in rows if float(r[0]) >= 0.05]  # second half: after the start-up
        dp.append(sum(late) / len(late))
    m = statistics.median(ms)
    print(f"| {tag} | {m:.2f} [{min(ms):.2f}, {max(ms):.2f}] | {1e3 * m / 672:.2f} | {statistics.median(its):.1f} | "
          f"{100 * statistics.median(share):.0f}% | {statistics.median(dp):.1f} |")
print()
PY
cat "$tmp/part1.md" "$tmp/part2.md" > "$out"
grep -h "gas:" "$tmp"/after1.log | sed 's/^/    /' >> "$out" || true
echo >> "$out"
echo "wrote $out"
