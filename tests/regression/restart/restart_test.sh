#!/usr/bin/env bash
# Usage: restart_test.sh SQDEM DECK WORK_DIR [interval-only|no-dense]
# A restarted run must continue exactly as the uninterrupted one: the final
# checkpoint (every particle array, the contact history, the gas state of a
# CFD-DEM run: every dataset, every bit) equals the reference's.
# `no-dense` skips the restarts from every checkpoint of a dense series (1b);
# `interval-only` skips the SIGINT part (2) too. A CFD-DEM run interrupted at
# an arbitrary step continues bit for bit: the checkpoint keeps how the
# pressure solver reuses its multigrid hierarchy (the coefficients it was
# built from), and the restart sets up the same one (issue 20; before, it
# started with a fresh hierarchy and drifted, 5.9 mm soon after in one case).
# Under mpirun the SIGINT part is left out (interval-only): the signal
# reaches the launcher, not sqdem's ranks.
# With SQDEM_LAUNCH (e.g. "mpirun -n 2") every run is started through it; a
# checkpoint is then one file written by every rank together (each its
# particles and gas slab), compared as a whole.
set -euo pipefail
sqdem="$1"; deck="$2"; work="$3"; mode="${4:-full}"
read -r -a launch <<< "${SQDEM_LAUNCH:-}"
run() { "${launch[@]}" "$sqdem" run "$@"; }
# The checkpoint folder of a run directory (one for all ranks).
checkpoint_dirs() { echo "$1/checkpoints"; }
rm -rf "$work"; mkdir -p "$work"
compare() {  # compare FINAL_A FINAL_B
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
names = []
a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
others = []
b.visititems(lambda n, o: others.append(n) if isinstance(o, h5py.Dataset) else None)
assert sorted(names) == sorted(others), (names, others)
for n in names:
    if n == "extra/main_schedule":
        continue  # the run's own checkpoint plan (the SIGINT run below uses another interval)
    x, y = a[n][()], b[n][()]
    assert np.shape(x) == np.shape(y) and np.asarray(x).tobytes() == np.asarray(y).tobytes(), f"{n} differs"
assert a.attrs["step"] == b.attrs["step"] and a.attrs["time"] == b.attrs["time"]
gas = sum(1 for n in names if n.startswith("extra/gas_"))
print(f"bit-identical: {len(names)} datasets ({gas} of the gas) of {a['particles']['id'].shape[0]} particles at step {a.attrs['step']}")
PY
}
# Reference: uninterrupted. Checkpoints at 0.1, 0.2 and the end.
run "$deck" --out "$work/ref" >/dev/null
mapfile -t cps < <(ls "$work/ref/checkpoints"/checkpoint_*.h5 | sort)
(( ${#cps[@]} >= 3 )) || { echo "expected 3 checkpoints, got ${#cps[@]}"; exit 1; }
final="${cps[-1]}"

# 1. Restart from the first checkpoint in a copy of the run directory.
cp -r "$work/ref" "$work/resumed"
for d in $(checkpoint_dirs "$work/resumed"); do rm "$d/$(basename "${cps[1]}")" "$d/$(basename "$final")"; done
run "$deck" --out "$work/resumed" --restart-from "$work/resumed/checkpoints/$(basename "${cps[0]}")" >/dev/null
for d in $(checkpoint_dirs "$work/ref"); do
  compare "$d/$(basename "$final")" "$work/resumed/${d#"$work/ref/"}/$(basename "$final")"
done
# The monitor kept its first rows and continued after them with the same
# numbers: running totals (the wall impulse) are part of the checkpoint.
cmp "$work/ref/monitors/dem.csv" "$work/resumed/monitors/dem.csv" ||
  { diff "$work/ref/monitors/dem.csv" "$work/resumed/monitors/dem.csv" | head -5; exit 1; }

# 1b. Restart from every checkpoint of a run that writes them every 0.05 s:
# hidden state (a cache a decision depends on, say) shows at some steps
# only, and a single restart point may miss it.
if [[ "$mode" == full ]]; then
  run "$deck" --out "$work/dense" --set output.checkpoint_interval=0.05 >/dev/null
  for cp in "$work/dense/checkpoints"/checkpoint_*.h5; do
    [[ "$(basename "$cp")" == "$(basename "$final")" ]] && continue
    rm -rf "$work/dense-resumed"
    cp -r "$work/dense" "$work/dense-resumed"
    rm -f "$work/dense-resumed/checkpoints/$(basename "$final")"
    run "$deck" --out "$work/dense-resumed" --restart-from "$work/dense-resumed/checkpoints/$(basename "$cp")" >/dev/null
    compare "$final" "$work/dense-resumed/checkpoints/$(basename "$final")"
  done
fi

# A checkpoint whose contact-history layout differs from this build's is
# refused with a message, not read as shifted fields.
cp -r "$work/ref" "$work/foreign"
for d in $(checkpoint_dirs "$work/foreign"); do
  /usr/bin/python3 - "$d/$(basename "${cps[0]}")" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    f["extra/dem_history_layout"][0] += 8  # as if PairState had grown by a double
PY
done
set +e
run "$deck" --out "$work/foreign" --restart-from "$work/foreign/checkpoints/$(basename "${cps[0]}")" >"$work/foreign.log" 2>&1
code=$?
set -e
[[ $code -ne 0 ]] || { echo "a checkpoint with another history layout was accepted"; exit 1; }
grep -q "another PairState/CandidatePair layout" "$work/foreign.log" || { cat "$work/foreign.log"; exit 1; }

if [[ "$mode" == interval-only ]]; then
  echo "1 passed, 0 failed"
  exit 0
fi

# 2. SIGINT in the main phase: a checkpoint, exit code 130, then --restart finishes the run.
# exec: $! is sqdem's (or the launcher's) pid, so the signal reaches it.
(exec "${launch[@]}" "$sqdem" run "$deck" --out "$work/interrupted" --set output.checkpoint_interval=0.05 >/dev/null 2>&1) &
pid=$!
for _ in $(seq 1 600); do
  ls "$work/interrupted/checkpoints"/checkpoint_*.h5 >/dev/null 2>&1 && break
  sleep 0.05
done
kill -INT "$pid"
set +e; wait "$pid"; code=$?; set -e
if [[ $code -eq 0 ]]; then
  echo "note: the run finished before the signal; the restart below continues from its last checkpoint"
elif [[ $code -ne 130 ]]; then
  echo "interrupted run exited $code, expected 130"; exit 1
fi
# Continue from the latest (the signal's) checkpoint, with the reference's
# checkpoint plan; a run that finished first continues from its last interval one.
rm -f "$work/interrupted/checkpoints/$(basename "$final")"
latest=$(ls "$work/interrupted/checkpoints"/checkpoint_*.h5 | sort | tail -1)
run "$deck" --out "$work/interrupted" --restart-from "$latest" >/dev/null
compare "$final" "$work/interrupted/checkpoints/$(basename "$final")"
echo "1 passed, 0 failed"
