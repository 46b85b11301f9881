#!/usr/bin/env bash
# Usage: distributed_observers_test.sh SQDEM MPIEXEC "MPIEXEC_FLAGS" DECK_DIR WORK_DIR
# The observers on 1, 2 and 3 ranks (3 oversubscribed) give the same
# summary: a self-comparison against the 1-rank run of the same code. On N
# ranks each rank's frame holds the particles it owns and every observer
# reduces over the ranks (ObserverComm): bed height (an exact order
# statistic over ranks, by particles and by voidage), Lacey (labels kept by
# id on a home rank, per-cell sums added over ranks; by height and by side,
# number and volume fractions, two cell sizes), dispersion (positions routed
# by id to a home rank; with and without the mean drift), time-average
# (per-cell solid sums), hopper-discharge (mass above a level) and the
# gas-only pressure-probes.
# Deck: ../restart/coupled_bed.yaml (CFD-DEM, 400 spheres bubbling, periodic
# in y) for 0.05 s from its settled bed, observers every 5 ms.
# Tolerance: relative 1e-8 (absolute 1e-12 for values near 0). On N ranks
# the particles agree with one rank's to round-off (distributed_run
# measures 3e-14 m on this bed after 0.05 s) and the observers add their
# sums over the ranks in another order (round-off, ~1e-16 relative per
# sum); counts (cells used, particles, samples) must be equal. Only rank 0
# writes the observers' CSVs.
set -euo pipefail
sqdem="$1"; mpiexec="$2"; read -r -a flags <<< "$3"; decks="$4"; work="$5"
rm -rf "$work"; mkdir -p "$work"
on() { local n="$1"; shift; "$mpiexec" "${flags[@]}" -n "$n" "$sqdem" run "$@" > /dev/null; }
coupled="$decks/../restart/coupled_bed.yaml"
quiet=(--set output.snapshot_interval=0 --set output.checkpoint_interval=0)
on 1 "$coupled" --out "$work/settled" --set dem.end_time=0.001 --set output.snapshot_interval=0
observers='[
 {model: bed-height, name: bed, every: 0.005, fraction: 0.9},
 {model: bed-height, name: bed_voidage, every: 0.005, method: voidage, voidage_threshold: 0.8},
 {model: lacey, name: lacey, every: 0.005, min_particles: 5,
  cell_sizes: [{size: [0.003, 0.006, 0.005]}, {size: [0.006, 0.006, 0.01]}]},
 {model: lacey, name: lacey_side, every: 0.005, by: side, concentration: volume, min_particles: 3,
  cell_sizes: [{size: [0.003, 0.003, 0.004]}]},
 {model: dispersion, name: dispersion, every: 0.005, window: 0.01},
 {model: dispersion, name: dispersion_drift, every: 0.005, window: 0.005, subtract_mean_drift: true},
 {model: time-average, name: average, every: 0.005, profile_heights: [0.005, 0.015]},
 {model: hopper-discharge, name: above, every: 0.005, outlet_z: 0.008},
 {model: pressure-probes, name: probes, every: 0.005, probes: [{name: low, point: [0.006, 0.003, 0.002]}]}]'
for n in 1 2 3; do
  on "$n" "$coupled" --out "$work/o$n" --set "dem.initial_state=$work/settled" --set dem.end_time=0.05 \
    "${quiet[@]}" --set "observers=$observers"
done
/usr/bin/python3 - "$work" <<'PY'
import json, math, os, sys
work = sys.argv[1]
RTOL, ATOL = 1e-8, 1e-12
def summary(run):
    return json.load(open(f"{work}/{run}/summary.json"))["observers"]
worst = [0.0, ""]
def same(a, b, where):
    if isinstance(a, dict):
        assert isinstance(b, dict) and sorted(a) == sorted(b), f"{where}: keys {sorted(a)} against {sorted(b)}"
        for k in a: same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{where}: lists differ in length"
        for i, (x, y) in enumerate(zip(a, b)): same(x, y, f"{where}[{i}]")
    elif isinstance(a, bool) or isinstance(a, str) or a is None:
        assert a == b, f"{where}: {a!r} against {b!r}"
    elif isinstance(a, int) and isinstance(b, int):
        assert a == b, f"{where}: {a} against {b}"
    else:
        a, b = float(a), float(b)
        if math.isnan(a) and math.isnan(b): return
        d = abs(a - b)
        assert d <= RTOL * max(abs(a), abs(b)) + ATOL, f"{where}: {a!r} against {b!r} (|d| = {d:.3g})"
        rel = d / max(abs(a), abs(b), 1e-300)
        if rel > worst[0]: worst[:] = [rel, where]
one = summary("o1")
expected = {"bed", "bed_voidage", "lacey", "lacey_side", "dispersion", "dispersion_drift", "average", "above", "probes"}
assert set(one) == expected, f"observers in the summary: {sorted(one)}"
assert one["lacey"]["samples"] == 11 and one["dispersion"]["samples_averaged"] == 9, one
assert one["lacey"]["labelled_particles"] == 400 and 0 < one["lacey"]["tracked_particles"] < 400, one["lacey"]
assert one["dispersion"]["dispersion_m2_s"]["z"] > 0, one["dispersion"]
assert 0 < one["bed"]["mean_m"] < 0.04 and one["average"]["samples"] == 11, one
for n in (2, 3):
    same(one, summary(f"o{n}"), f"{n} ranks: observers")
    # Only rank 0 writes into the run directory (the other ranks' files go to
    # a private folder removed at the end): no .rank-r folders.
    ranks_dirs = [f for f in os.listdir(f"{work}/o{n}") if f.startswith(".rank-")]
    assert not ranks_dirs, f"{n} ranks left {ranks_dirs} in the run directory"
    for name in ("lacey", "dispersion", "above", "bed"):
        rows = [open(f"{work}/o{k}/monitors/{name}.csv").read().splitlines() for k in (1, n)]
        assert len(rows[0]) == len(rows[1]) > 2, f"{name}.csv: {len(rows[0])} and {len(rows[1])} rows"
        for a, b in zip(rows[0][2:], rows[1][2:]):
            same([float(x) for x in a.split(",")], [float(x) for x in b.split(",")], f"{n} ranks: {name}.csv")
print(f"observers on 2 and 3 ranks agree with 1 rank: largest relative difference {worst[0]:.3g} ({worst[1]}; "
      f"tolerance {RTOL:g} relative + {ATOL:g})")
print(f"1 rank: MI {one['lacey']['mean_mixing_index']:.6g}, D_z {one['dispersion']['dispersion_m2_s']['z']:.6g} m^2/s, "
      f"bed {one['bed']['mean_m']:.6g} m")
PY
