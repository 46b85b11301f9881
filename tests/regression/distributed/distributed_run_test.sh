#!/usr/bin/env bash
# Usage: distributed_run_test.sh SQDEM MPIEXEC "MPIEXEC_FLAGS" DECK_DIR WORK_DIR
# `sqdem run` with the particles distributed over 2, 3 and 4 ranks (3 and 4
# oversubscribed) against 1 rank. A self-comparison (the same code on one
# rank is the reference), of three kinds:
#  1. small_hopper.yaml (pours, settling, an orifice opening, deletion): the
#     fill and settle phases run alike on every rank and agree bit for bit;
#     the main phase starts from the handover to the distributed solver, which
#     rebuilds the neighbour lists and sums contacts in another order, so from
#     then on the runs agree to round-off amplified by the flow (a discharge
#     is chaotic: the difference grows about 100-fold per 0.02 s here): 0.02 s
#     after the orifice opened, every particle by id within 1e-9 m (5e-7 of
#     its d_v = 2 mm; measured 0.4-1.4e-10 m on 2-4 ranks), and the monitor's
#     particle count, contacts and energies at every row to 1e-6 relative.
#     After 0.3 s of discharge the number of particles that left is a
#     statistic: within 10% of one rank's (measured: equal, 231).
#  2. A checkpoint written on 2 ranks restarts on 1 and on 3 ranks: 0.02 s
#     later every particle within 1e-9 m of the uninterrupted 2-rank run
#     (measured 5-9e-12 m; on 2 ranks a restart is bit for bit, see
#     restart_bit_exact_coupled.mpirun=2).
#  3. ../restart/coupled_bed.yaml (CFD-DEM, 400 spheres bubbling): 0.05 s into
#     the main phase every particle within 1e-10 m of one rank's (measured
#     3e-14 m; the gas on 2 ranks sums its pressure solve in another order).
set -euo pipefail
sqdem="$1"; mpiexec="$2"; read -r -a flags <<< "$3"; decks="$4"; work="$5"
rm -rf "$work"; mkdir -p "$work"
on() { local n="$1"; shift; "$mpiexec" "${flags[@]}" -n "$n" "$sqdem" run "$@" > /dev/null; }
hopper="$decks/small_hopper.yaml"
short=(--set dem.end_time=0.04 --set output.checkpoint_interval=0.02)
on 1 "$hopper" --out "$work/h1"
on 1 "$hopper" --out "$work/s1" "${short[@]}"
for n in 2 3 4; do on "$n" "$hopper" --out "$work/s$n" "${short[@]}"; done
on 2 "$hopper" --out "$work/h2"
# 2. restarts of the 2-rank checkpoint 0.02 s into the main phase.
for n in 1 3; do
  cp -r "$work/s2" "$work/r$n"
  rm -rf "$work/r$n"/.rank-*
  first=$(ls "$work/r$n/checkpoints"/checkpoint_*.h5 | sort | sed -n 2p)
  rm "$(ls "$work/r$n/checkpoints"/checkpoint_*.h5 | sort | tail -n 1)"
  on "$n" "$hopper" --out "$work/r$n" "${short[@]}" --restart-from "$first"
done
coupled="$decks/../restart/coupled_bed.yaml"
for n in 1 2; do on "$n" "$coupled" --out "$work/c$n" --set dem.end_time=0.05 --set output.snapshot_interval=0; done
/usr/bin/python3 - "$work" <<'PY'
import glob, json, sys
import h5py, numpy as np
work = sys.argv[1]
def final(run):
    return sorted(glob.glob(f"{work}/{run}/checkpoints/checkpoint_*.h5"))[-1]
def by_id(path, field):
    with h5py.File(path, "r") as f:
        order = np.argsort(f["particles/id"][()])
        return f["particles/id"][()][order], f["particles/" + field][()][order]
def agree(a, b, tol, what):
    ia, xa = by_id(final(a), "position")
    ib, xb = by_id(final(b), "position")
    assert np.array_equal(ia, ib), f"{what}: the particles differ ({len(ia)} against {len(ib)})"
    dx = np.abs(xa - xb).max()
    assert dx <= tol, f"{what}: |dx| = {dx:.3g} m > {tol:g} m"
    print(f"{what}: {len(ia)} particles, max |dx| = {dx:.3g} m (tolerance {tol:g} m)")
def monitor(run):
    rows = [l.split(",") for l in open(f"{work}/{run}/monitors/dem.csv") if l[0].isdigit()]
    return np.array([[float(r[2]), float(r[3]), float(r[4]), float(r[5])] for r in rows])
for n in (2, 3, 4):
    agree("s1", f"s{n}", 1e-9, f"hopper, {n} ranks against 1, 0.02 s after the orifice opened")
    m1, mn = monitor("s1"), monitor(f"s{n}")
    assert m1.shape == mn.shape
    rel = np.abs(m1 - mn).max(axis=0) / np.maximum(np.abs(m1).max(axis=0), 1e-300)
    assert (rel <= 1e-6).all(), f"monitor of {n} ranks: relative differences {rel}"
left = [json.load(open(f"{work}/{r}/summary.json"))["dem"]["particles_deleted"] for r in ("h1", "h2")]
assert left[0] > 100 and abs(left[1] - left[0]) <= 0.1 * left[0], f"discharged on 1 and 2 ranks: {left}"
print(f"discharged after 0.3 s: {left[0]} on 1 rank, {left[1]} on 2")
for n in (1, 3):
    agree("s2", f"r{n}", 1e-9, f"2-rank checkpoint restarted on {n} rank(s), 0.02 s later")
agree("c1", "c2", 1e-10, "CFD-DEM bed, 2 ranks against 1, 0.05 s into the main phase")
PY
