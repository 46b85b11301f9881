#!/usr/bin/env bash
# `sqdem run` on 1 and 2 ranks (issue 16) on the paper's bed: 35,000 AR-2
# ellipsoids (Table 3) settled by the full-size U_mf ramp, then a coupled
# main phase of cases/paper-bed/bubbling.yaml at U = 2 x its measured U_mf
# for SECONDS simulated, REPEATS times per rank count, alternating. Writes
# bench/distributed/PAPER_BED_RESULTS.md: main-phase wall time and
# particle-steps/s (medians with min-max), the speed-up, the DEM / coupling /
# gas split and the distributed costs (rank 0), and as the check of the
# result the bed's mean height at the end on each rank count.
# Usage: bench/distributed/paper_bed.sh [SECONDS] [REPEATS] [SETTLED_RUN]
#   (default 0.02 3 $SQDEM_RUNS/paper-bed/umf-ar2.0-di-felice-1994, which
#    `scripts/run-cases paper --ar 2.0 --umf-only` makes)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
seconds="${1:-0.02}"
repeats="${2:-3}"
settled="${3:-${SQDEM_RUNS:-$root/runs}/paper-bed/umf-ar2.0-di-felice-1994}"
sqdem="${SQDEM_BIN:-${SQDEM_BUILD_DIR:-$root/build}/bin/sqdem}"
[[ -f "$settled/summary.json" ]] || { echo "paper_bed.sh: no finished ramp in $settled" >&2; exit 2; }
umf="$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["observers"]["umf"]["umf_m_s"])' "$settled/summary.json")"
u="$(/usr/bin/python3 -c "print(round(2 * $umf, 4))")"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work="${SQDEM_RUNS:-$root/runs}/bench-paper-bed"
mkdir -p "$work"
load_before="$(uptime | sed 's/.*load average: //')"
for k in $(seq "$repeats"); do
  for ranks in 1 2; do
    mpirun -n "$ranks" "$sqdem" run "$root/cases/paper-bed/bubbling.yaml" --out "$work/r$ranks-$k" --overwrite \
      --set "dem.initial_state=$settled" --set "dem.end_time=$seconds" \
      --set "gas.boundaries.z_min.velocity=[0, 0, $u]" --set output.snapshot_interval=0 \
      --set output.checkpoint_interval=0 --set output.progress_interval=1000 >"$work/r$ranks-$k.out" 2>&1
  done
done
load_after="$(uptime | sed 's/.*load average: //')"
/usr/bin/python3 - "$work" "$repeats" "$here/PAPER_BED_RESULTS.md" "$(nproc)" "$load_before" "$load_after" \
  "$seconds" "$u" "$umf" "$settled" <<'PY'
import json, statistics, sys
work, repeats, out, cores, load0, load1, seconds, u, umf, settled = sys.argv[1:]
repeats = int(repeats)
def med(xs):
    return f"{statistics.median(xs):.4g} ({min(xs):.4g}-{max(xs):.4g})"
rows, wall = [], {}
for ranks in (1, 2):
    runs = [json.load(open(f"{work}/r{ranks}-{k}/summary.json")) for k in range(1, repeats + 1)]
    dem = [r["dem"] for r in runs]
    w = [d["main_wall_time_s"] for d in dem]
    wall[ranks] = statistics.median(w)
    rate = [d["main_particle_steps_per_s"] for d in dem]
    t = [d["coupling"]["timers"] for d in dem]
    split = lambda key: statistics.median(x[key] for x in t)
    total = split("dem_s") + split("coupling_s") + split("gas_s")
    dist = [d.get("distributed", {}) for d in dem]
    def last_height(k):  # the bed-height monitor's last row, second column
        rows_ = [l.split(",") for l in open(f"{work}/r{ranks}-{k}/monitors/bed_height.csv") if l[0].isdigit()]
        return float(rows_[-1][1])
    height = [last_height(k) for k in range(1, repeats + 1)]
    peak = [max(d.get("peak_memory_mb_per_rank", [float("nan")])) for d in dem]
    rows.append((ranks, len(runs), med(w), med(rate), med(peak),
                 f"{100 * split('dem_s') / total:.0f} / {100 * split('coupling_s') / total:.0f} / {100 * split('gas_s') / total:.0f}",
                 med([x.get("migrations", 0) for x in dist]) if dist[0] else "-",
                 med([x.get("migration_s", 0.0) for x in dist]) if dist[0] else "-",
                 med([x.get("ghost_refresh_s", 0.0) for x in dist]) if dist[0] else "-",
                 med([x.get("bytes_sent", 0.0) / 1e6 for x in dist]) if dist[0] else "-",
                 f"{dem[0]['particles_final']}", ", ".join(f"{h:.6g}" for h in height)))
with open(out, "w") as f:
    f.write("# sqdem run on 1 and 2 ranks: the paper's bed (35,000 AR-2 ellipsoids), coupled\n\n")
    f.write(f"Written by bench/distributed/paper_bed.sh. {cores} cores; load average before {load0}, after {load1}.\n")
    f.write(f"cases/paper-bed/bubbling.yaml from the settled bed of {settled} (U_mf {float(umf):.4g} m/s), "
            f"inlet U = {u} m/s, {seconds} s of main phase per run, {repeats} runs per rank count, alternating; "
            "medians with (min-max). Main phase only (no settling: the bed is the ramp's).\n\n")
    f.write("| ranks | runs | main wall s | particle-steps/s | peak memory of the largest rank [MB] | DEM / coupling / gas [%] | migrations | migration s | ghost refresh s | MB sent (rank 0) | particles | bed height at end [m] |\n")
    f.write("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        f.write("| " + " | ".join(str(x) for x in r) + " |\n")
    f.write(f"\nSpeed-up of 2 ranks over 1 (median main wall time): {wall[1] / wall[2]:.2f}x. "
            "Issue 16's target on this bed is 1.8x.\n")
print(f"paper_bed.sh: wrote {out}")
PY
