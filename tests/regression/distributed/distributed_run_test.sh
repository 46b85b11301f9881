#!/usr/bin/env bash
# Usage: distributed_run_test.sh SQDEM MPIEXEC "MPIEXEC_FLAGS" DECK_DIR WORK_DIR
# `sqdem run` with the particles distributed over 2, 3 and 4 ranks (3 and 4
# oversubscribed) against 1 rank: a self-comparison (the same code on one
# rank is the reference). On N ranks the contacts of a particle are summed in
# another order (each rank's list), so the runs agree to round-off, which a
# granular flow amplifies (here about 100-fold per 0.02 s once particles
# collide): the comparisons of single particles are over short windows from
# a common state, the long runs are compared by their statistics.
#  1. small_hopper.yaml (pours, settling, an orifice opening, deletion) from
#     its settled bed (dem.initial_state of the 1-rank run): 0.02 s after the
#     orifice opened every particle by id within 1e-9 m (5e-7 of its
#     d_v = 2 mm; measured 4.4-6.9e-12 m on 2-4 ranks). That bed is settled
#     on 1 rank renumbering its rows along a Morton curve (the default waits
#     for 1024 particles), so some of its pairs are listed with the higher id
#     first: their springs change sign on the way to the ranks (without it,
#     1.3e-4 m on 2 ranks).
#  2. The whole hopper run (fill, settle, 0.3 s of discharge) on 2 ranks: the
#     fill's monitor rows agree with one rank's to 1e-6 relative while
#     particles fall and first collide (t <= 0.15 s; measured 2.1e-10) with
#     the same contact counts; the particles that left in 0.3 s are within
#     10% of one rank's (a statistic of the discharge; measured 231 and 234).
#  2b. The same with the orifice off the centre (x = 13 mm): the rank over it
#     empties, the sub-domains are redrawn (the log says so, imbalance
#     before and after) and every particle is kept or counted as discharged;
#     the discharge within 10% of one rank's (measured 227 and 229, two
#     repartitions 1.26 -> 1.00).
#  3. A checkpoint written on 2 ranks restarts on 1 and on 3 ranks: 0.02 s
#     later every particle within 1e-9 m of the uninterrupted 2-rank run
#     (measured 1.8-2.5e-12 m; on 2 ranks a restart is bit for bit:
#     restart_bit_exact_coupled.mpirun=2).
#  4. ../restart/coupled_bed.yaml (CFD-DEM, 400 spheres bubbling) from a
#     settled bed: 0.05 s into the main phase every particle within 1e-10 m of
#     one rank's (measured 3e-14 m).
set -euo pipefail
sqdem="$1"; mpiexec="$2"; read -r -a flags <<< "$3"; decks="$4"; work="$5"
rm -rf "$work"; mkdir -p "$work"
on() { local n="$1"; shift; "$mpiexec" "${flags[@]}" -n "$n" "$sqdem" run "$@" > /dev/null; }
hopper="$decks/small_hopper.yaml"
on 1 "$hopper" --out "$work/h1"
on 2 "$hopper" --out "$work/h2"
aside=(--set "walls.4.orifice.centre=[0.013, 0]" --set "walls.4.orifice.half_extents=[0.006, 0.01]")
on 1 "$hopper" --out "$work/o1" "${aside[@]}"
on 2 "$hopper" --out "$work/o2" "${aside[@]}"
on 1 "$hopper" --out "$work/b1" --set dem.sort_min_particles=100 --set dem.end_time=0.001
from=(--set "dem.initial_state=$work/b1" --set output.checkpoint_interval=0.02)
for n in 1 2 3 4; do on "$n" "$hopper" --out "$work/s$n" "${from[@]}" --set dem.end_time=0.02; done
# 3. The 2-rank run to 0.04 s, restarted from its checkpoint at 0.02 s on 1 and 3 ranks.
on 2 "$hopper" --out "$work/t2" "${from[@]}" --set dem.end_time=0.04
for n in 1 3; do
  cp -r "$work/t2" "$work/r$n"
  mid=$(ls "$work/r$n/checkpoints"/checkpoint_*.h5 | sort | sed -n 2p)
  rm "$(ls "$work/r$n/checkpoints"/checkpoint_*.h5 | sort | tail -n 1)"
  on "$n" "$hopper" --out "$work/r$n" "${from[@]}" --set dem.end_time=0.04 --restart-from "$mid"
done
coupled="$decks/../restart/coupled_bed.yaml"
quiet=(--set output.snapshot_interval=0)
on 1 "$coupled" --out "$work/c0" --set dem.end_time=0.001 "${quiet[@]}"
for n in 1 2; do on "$n" "$coupled" --out "$work/c$n" --set "dem.initial_state=$work/c0" --set dem.end_time=0.05 "${quiet[@]}"; done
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
for n in (2, 3, 4):
    agree("s1", f"s{n}", 1e-9, f"hopper from its settled bed, {n} ranks against 1, 0.02 s after the orifice opened")
def monitor(run):  # time, particles, kinetic energies, contacts, wall contacts
    rows = [l.split(",") for l in open(f"{work}/{run}/monitors/dem.csv") if l[0].isdigit()]
    return np.array([[float(r[0]), float(r[2]), float(r[3]), float(r[4]), float(r[5]), float(r[6])] for r in rows])
m1, m2 = monitor("h1"), monitor("h2")
early = m1[:, 0] <= 0.15
assert early.sum() >= 10 and (m1[early, 4] > 0).any(), "the window holds no collisions"
assert np.array_equal(m1[early][:, [0, 1, 4, 5]], m2[early][:, [0, 1, 4, 5]]), "fill: counts differ"
rel = np.abs(m1[early, 2:4] - m2[early, 2:4]).max() / np.abs(m1[early, 2:4]).max()
assert rel <= 1e-6, f"fill: kinetic energies differ by {rel:.3g} relative"
print(f"fill on 2 ranks, t <= 0.15 s: counts equal, energies within {rel:.3g} relative")
left = [json.load(open(f"{work}/{r}/summary.json"))["dem"]["particles_deleted"] for r in ("h1", "h2")]
assert left[0] > 100 and abs(left[1] - left[0]) <= 0.1 * left[0], f"discharged on 1 and 2 ranks: {left}"
print(f"discharged after 0.3 s: {left[0]} on 1 rank, {left[1]} on 2")
aside = [json.load(open(f"{work}/{r}/summary.json"))["dem"] for r in ("o1", "o2")]
assert all(d["particles_final"] + d["particles_deleted"] == 600 for d in aside), "off-centre hopper lost particles"
assert abs(aside[1]["particles_deleted"] - aside[0]["particles_deleted"]) <= 0.1 * aside[0]["particles_deleted"]
logged = [l for l in open(f"{work}/o2/log.txt") if "repartition at t" in l]
assert logged, "the off-centre hopper on 2 ranks never repartitioned"
print(f"off-centre hopper: discharged {aside[0]['particles_deleted']} on 1 rank, {aside[1]['particles_deleted']} on 2 "
      f"with {len(logged)} repartition(s): {logged[0].split('s: ')[-1].split(' (')[0]}")
for n in (1, 3):
    agree("t2", f"r{n}", 1e-9, f"2-rank checkpoint restarted on {n} rank(s), 0.02 s later")
agree("c1", "c2", 1e-10, "CFD-DEM bed from a settled bed, 2 ranks against 1, 0.05 s into the main phase")
PY
