#!/usr/bin/env bash
# Usage: cfd_dem_restart_test.sh SQDEM MPIEXEC "MPIEXEC_FLAGS" DECK WORK_DIR
# A CFD-DEM checkpoint is one file written by every rank together, and it
# restarts on another rank count. A self-comparison (the uninterrupted run
# of the same code is the reference), not a physics reference:
#  - DECK (../restart/coupled_bed.yaml: 400 spheres bubbling, gas 4 x 2 x 14)
#    runs on 2 ranks from a settled bed for 0.02 s with checkpoints every
#    0.01 s; restarted from its checkpoint at 0.01 s on 1 rank (--restart-from)
#    and on 3 ranks (--restart, with the newest checkpoint truncated: it is
#    passed over with a warning, as on one rank), and on 4 ranks
#    (oversubscribed, --restart-from); all end at 0.02 s with every
#    particle, by id, within 1e-10 m and 1e-8 m/s of the uninterrupted
#    run, and every gas field (face velocities, pressure, voidage, over the
#    whole padded grid) within 1e-9 of its largest magnitude. Why round-off
#    and not bits: on another rank count the contacts of a particle and the
#    cell sums are added in another order, and the pressure solver's
#    multigrid hierarchy (each rank's own) is set up afresh (the restart's log
#    says so), which moves each pressure iterate within its stopping
#    tolerance; over 0.01 s (about 40 gas steps, before the bed's chaos
#    amplifies round-off much) that stays at round-off (measured: positions
#    7e-17 m, velocities 8e-14 m/s, gas 1.5e-12 of the largest value); the
#    tolerances leave 3-6 orders of room and are still far below any
#    physical change. The same rank count restarts bit for bit:
#    restart_bit_exact_coupled.mpirun=2.
#  - the files written on 1, 2, 3 and 4 ranks hold every particle once (ids
#    unique and the same 400), not in id order on several ranks.
#  - the particle and gas-field snapshots (one file each, every rank its
#    own rows and planes) hold what the checkpoint of the same step holds:
#    the same particles by id, bit for bit, and the cell voidage and
#    pressure of the gas slabs in global cell order (1-4 ranks).
#  - rank 0 writes the log and the summary, with every rank's share of the
#    particles, and a warning of one other rank alone reaches it
#    (SQDEM_TEST_WARNING_ON_RANK); no rank leaves a .rank-r folder, and a
#    restart removes one an older version left.
set -euo pipefail
sqdem="$1"; mpiexec="$2"; read -r -a flags <<< "$3"; deck="$4"; work="$5"
rm -rf "$work"; mkdir -p "$work"
on() { local n="$1"; shift; "$mpiexec" "${flags[@]}" -n "$n" "$sqdem" run "$@" > /dev/null; }
quiet=(--set output.snapshot_interval=0)
on 1 "$deck" --out "$work/c0" --set dem.end_time=0.001 "${quiet[@]}"
from=(--set "dem.initial_state=$work/c0" --set output.checkpoint_interval=0.01 --set dem.end_time=0.02
      --set output.snapshot_interval=0.01)
SQDEM_TEST_WARNING_ON_RANK=1 on 2 "$deck" --out "$work/t2" "${from[@]}"
mapfile -t cps < <(ls "$work/t2/checkpoints"/checkpoint_*.h5 | sort)
(( ${#cps[@]} == 3 )) || { echo "expected 3 checkpoints (0, 0.01, 0.02 s), got ${#cps[@]}"; exit 1; }
mid=$(basename "${cps[1]}"); last=$(basename "${cps[2]}")
for n in 1 4; do
  cp -r "$work/t2" "$work/r$n"
  rm "$work/r$n/checkpoints/$last"
  on "$n" "$deck" --out "$work/r$n" "${from[@]}" --restart-from "$work/r$n/checkpoints/$mid"
done
cp -r "$work/t2" "$work/r3"
truncate -s 4000 "$work/r3/checkpoints/$last"
mkdir -p "$work/r3/.rank-1/checkpoints"  # as an older version left it
SQDEM_TEST_WARNING_ON_RANK=2 on 3 "$deck" --out "$work/r3" "${from[@]}" --restart
grep -q "passes over a damaged checkpoint: cannot read checkpoint .*$last" "$work/r3/log.txt" ||
  { echo "the truncated checkpoint was not reported as passed over"; cat "$work/r3/log.txt"; exit 1; }
for n in 1 3 4; do
  grep -q "restart on $n rank(s) from a checkpoint of 2: .*multigrid reuse .* dropped" "$work/r$n/log.txt" ||
    { echo "the $n-rank restart does not say what it dropped"; exit 1; }
done
for run in t2 r1 r3 r4; do
  ! ls -d "$work/$run"/.rank-* 2>/dev/null || { echo "$run: a .rank-r folder is left"; exit 1; }
done
grep -q "rank 1: WARNING: a test warning of rank 1 only" "$work/t2/log.txt" ||
  { echo "rank 1's warning is not in rank 0's log"; cat "$work/t2/log.txt"; exit 1; }
grep -q "rank 2: WARNING: a test warning of rank 2 only" "$work/r3/log.txt" ||
  { echo "rank 2's warning is not in rank 0's log after the restart"; exit 1; }
for r in 1 2; do grep -q "rank $r: particles on 3 ranks: this rank owns" "$work/r3/log.txt" ||
  { echo "rank $r's share is not in rank 0's log"; exit 1; }; done
echo "logs: rank 0's log holds the other ranks' shares and their warnings; no .rank-r folder"
/usr/bin/python3 - "$work" "$last" <<'PY'
import sys, h5py, numpy as np
work, last = sys.argv[1], sys.argv[2]
def load(run):
    return h5py.File(f"{work}/{run}/checkpoints/{last}", "r")
ref = load("t2")
ids = ref["particles/id"][()]
for run, ranks in (("t2", 2), ("r1", 1), ("r3", 3), ("r4", 4)):
    f = load(run)
    raw = f["particles/id"][()]
    assert f.attrs["ranks"] == ranks, (run, f.attrs["ranks"])
    assert len(np.unique(raw)) == len(raw) == 400 and np.array_equal(np.sort(raw), np.sort(ids)), \
        f"{run}: the file written on {ranks} rank(s) does not hold each of the 400 particles once"
    print(f"{run}: written on {ranks} rank(s), 400 particles, each once ({'' if ranks == 1 or np.all(np.diff(raw) > 0) else 'not '}in id order)")
for run in ("t2", "r1", "r3", "r4"):
    f = load(run)
    step = f.attrs["step"]
    snap = h5py.File(f"{work}/{run}/particles/snapshot_{step:010d}.h5", "r")
    order_c, order_s = np.argsort(f["particles/id"][()]), np.argsort(snap["id"][()])
    assert np.array_equal(f["particles/id"][()][order_c], snap["id"][()][order_s]), f"{run}: snapshot ids"
    for name, cname in (("position", "position"), ("velocity", "velocity"), ("quaternion", "orientation")):
        assert np.array_equal(snap[name][()][order_s], f["particles/" + cname][()][order_c]), f"{run}: snapshot {name}"
    fields = h5py.File(f"{work}/{run}/fields/fields_{step}.h5", "r")
    G = 2  # the checkpoint's padded planes: ghosts and a face plane around the cells
    for name, cname in (("eps_g", "gas_eps"), ("p", "gas_p")):
        cells = f["extra/" + cname][()][G:-G - 1, G:-G - 1, G:-G - 1]
        assert np.array_equal(fields[name][()], cells), f"{run}: fields {name} differ from the checkpoint's"
    print(f"{run}: snapshot and gas fields of step {step} equal its checkpoint's ({snap['id'].shape[0]} particles, "
          f"{fields['p'].shape} cells)")
def by_id(f, field):
    order = np.argsort(f["particles/id"][()])
    return f["particles/" + field][()][order]
for run in ("r1", "r3", "r4"):
    f = load(run)
    assert f.attrs["step"] == ref.attrs["step"] and f.attrs["time"] == ref.attrs["time"]
    dx = np.abs(by_id(f, "position") - by_id(ref, "position")).max()
    dv = np.abs(by_id(f, "velocity") - by_id(ref, "velocity")).max()
    assert dx <= 1e-10 and dv <= 1e-8, f"{run}: |dx| = {dx:.3g} m, |dv| = {dv:.3g} m/s"
    worst = 0.0
    for g in ("gas_u0", "gas_u1", "gas_u2", "gas_p", "gas_eps", "gas_eps_old"):
        x, y = ref["extra/" + g][()], f["extra/" + g][()]
        assert x.shape == y.shape, (g, x.shape, y.shape)
        rel = np.abs(x - y).max() / max(np.abs(x).max(), 1e-300)
        assert rel <= 1e-9, f"{run}: {g} differs by {rel:.3g} of its largest magnitude"
        worst = max(worst, rel)
    ranks = f.attrs["ranks"]
    print(f"2-rank checkpoint restarted on {ranks} rank(s), 0.01 s later: max |dx| = {dx:.3g} m, |dv| = {dv:.3g} m/s, "
          f"gas fields within {worst:.3g} of their largest magnitude (tolerances 1e-10 m, 1e-8 m/s, 1e-9)")
PY
