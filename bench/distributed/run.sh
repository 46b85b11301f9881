#!/usr/bin/env bash
# Distributed DEM, 1 vs 2 ranks (issue 16): the settled 5000-particle beds of
# bench/dem (spheres, AR-2 ellipsoids; bench/distributed/settle.sh makes them
# once) advanced for STEPS steps by parallel::DistributedDem, REPEATS times
# per rank count. Writes bench/distributed/RESULTS.md: medians with min-max,
# the split of the slowest rank's time (DEM step, ghost refresh, migration),
# bytes sent per step and rank, and the mean height of the bed at the end (the
# same to round-off on any rank count: a check, not a speed).
# Usage: bench/distributed/run.sh [STEPS] [REPEATS]   (default 400 3)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
steps="${1:-400}"
repeats="${2:-3}"
build="${SQDEM_BUILD_DIR:-$root/build}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
source "$root/bench/dem/shapes.sh"
work="$root/runs/bench-distributed"
mkdir -p "$work"
raw="$work/raw.jsonl"
: >"$raw"
load_before="$(uptime | sed 's/.*load average: //')"
for shape in sphere ellipsoid-ar2; do
  bed="$work/bed-$shape-5000"
  [ -d "$bed/checkpoints" ] || "$here/settle.sh" "$shape" 5000 >"$work/settle-$shape.log"
  checkpoint="$(ls "$bed"/checkpoints/checkpoint_*.h5 | head -1)"
  bench_shape "$shape"
  read -r a b c < <(echo "$axes" | tr -d '[],')
  read -r n1 n2 < <(echo "$blk" | tr -d '[],')
  for k in $(seq "$repeats"); do
    for ranks in 1 2; do
      mpirun --oversubscribe -n "$ranks" "$build/bin/bench_distributed_dem" "$checkpoint" "$steps" "$a" "$b" "$c" \
        "$n1" "$n2" | sed "s/^{/{\"shape\": \"$shape\", /" >>"$raw"
    done
  done
done
load_after="$(uptime | sed 's/.*load average: //')"
/usr/bin/python3 - "$raw" "$here/RESULTS.md" "$(nproc)" "$load_before" "$load_after" "$steps" <<'PY'
import json, statistics, sys
raw, out, cores, load0, load1, steps = sys.argv[1:]
runs = [json.loads(l) for l in open(raw)]
def med(v):
    return f"{statistics.median(v):.3g} ({min(v):.3g}-{max(v):.3g})"
lines = [
    "# Distributed DEM: 1 vs 2 ranks on the settled 5000-particle beds of bench/dem",
    "",
    f"Written by bench/distributed/run.sh. {cores} cores; load average before {load0}, after {load1}.",
    f"{steps} steps per run (DistributedDem, Hertz-Mindlin, dt = 3.5e-5 s, margin = d_v / 4), repeats as listed;",
    "medians with (min-max). Times are of the slowest rank; cpu is process CPU time (Open MPI's busy polling",
    "in waits counts as CPU). DistributedDem keeps particles in id order (no Morton renumbering), so its",
    "1-rank figure is below bench/dem's.",
    "",
    "| shape | ranks | runs | wall s | cpu s | particle-steps/s (wall) | speed-up | DEM step s | ghost refresh s | migration s | kB sent/step/rank | migrations | owned | ghosts | mean z at end [m] |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
]
for shape in dict.fromkeys(r["shape"] for r in runs):
    base = None
    for ranks in (1, 2):
        rs = [r for r in runs if r["shape"] == shape and r["ranks"] == ranks]
        if not rs:
            continue
        wall = [r["wall_s"] for r in rs]
        rate = statistics.median(r["particles"] * r["steps"] / r["wall_s"] for r in rs)
        if ranks == 1:
            base = statistics.median(wall)
        speed = f"{base / statistics.median(wall):.2f}" if base else ""
        last = rs[-1]
        zs = sorted({f"{r['mean_z']:.15g}" for r in rs})
        lines.append(
            f"| {shape} | {ranks} | {len(rs)} | {med(wall)} | {med([r['cpu_s_max'] for r in rs])} | {rate:.3g} | {speed} | "
            f"{med([r['dem_s_max'] for r in rs])} | {med([r['ghost_refresh_s_max'] for r in rs])} | "
            f"{med([r['migration_s_max'] for r in rs])} | {statistics.median(r['bytes_sent_per_step_max'] for r in rs) / 1e3:.3g} | "
            f"{last['migrations']} | {last['owned']} | {last['ghosts']} | {' / '.join(zs)} |")
lines += [
    "",
    "Notes (from the figures above, not edited by hand beyond this script):",
    "- The ghost refresh is one point-to-point exchange per step with each neighbour rank (the fields a",
    "  step writes), plus one MPI_Allreduce (the displacement check). A migration hands each rank's solver",
    "  its new particles, forces and history (DemSolver::replace_particles: a list rebuild, no forces",
    "  computed); pairs of two ghosts are not computed (DemSolver::set_passive).",
]
for shape in dict.fromkeys(r["shape"] for r in runs):
    one = [r for r in runs if r["shape"] == shape and r["ranks"] == 1]
    two = [r for r in runs if r["shape"] == shape and r["ranks"] == 2]
    if not one or not two:
        continue
    m = lambda rs, k: statistics.median(r[k] for r in rs)
    parts = {"DEM step": m(two, "dem_s_max"), "ghost refresh": m(two, "ghost_refresh_s_max"),
             "migration": m(two, "migration_s_max")}
    wall2 = m(two, "wall_s")
    lines.append(f"- {shape}: 2 ranks {m(one, 'wall_s') / wall2:.2f}x of 1 rank; their DEM step alone "
                 f"{m(one, 'dem_s_max') / parts['DEM step']:.2f}x; of the 2-rank wall time "
                 + ", ".join(f"{k} {100 * v / wall2:.0f}%" for k, v in parts.items()) + ".")
    per_migration = statistics.median(r["migration_s_max"] / r["migrations"] for r in two if r["migrations"])
    per_step = statistics.median(r["dem_s_max"] / r["steps"] for r in two)
    lines.append(f"  A migration took {1e3 * per_migration:.3g} ms (median of migration s / migrations), "
                 f"{per_migration / per_step:.3g} 2-rank DEM steps' worth.")
lines.append("- Issue 16's targets (2 ranks >= 1.6x on the settled AR-2 bed, spheres no slower) are met only "
             "where the rows above say so.")
open(out, "w").write("\n".join(lines) + "\n")
print("bench/distributed: wrote " + out)
PY
