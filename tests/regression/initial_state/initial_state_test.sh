#!/usr/bin/env bash
# Usage: initial_state_test.sh SQDEM DECK WORK_DIR
# dem.initial_state: a run started from another run's settled bed (the
# checkpoint at the start of its main phase) continues as that run's own
# main phase did, to the bit (a self-comparison: both are this code); a bed
# of other particles or a path that is no run is refused at the deck key.
set -euo pipefail
sqdem="$1"; deck="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
"$sqdem" run "$deck" --out "$work/settled" >/dev/null
"$sqdem" run "$deck" --out "$work/from_bed" --set "dem.initial_state=$work/settled" >/dev/null
grep -q "settled bed from $work/settled: 80 particles" "$work/from_bed/log.txt" || {
  echo "FAIL: the run did not start from the settled bed"; cat "$work/from_bed/log.txt"; exit 1; }
if grep -q "fill/settle\|settled at t" "$work/from_bed/log.txt"; then
  echo "FAIL: the run poured or settled again"; exit 1
fi
/usr/bin/python3 - "$work/settled/checkpoints" "$work/from_bed/checkpoints" <<'PY'
import sys, glob, h5py, numpy as np
a = sorted(glob.glob(sys.argv[1] + "/checkpoint_*.h5"))
b = sorted(glob.glob(sys.argv[2] + "/checkpoint_*.h5"))
assert len(a) == len(b) == 2, (a, b)
for fa, fb in zip(a, b):
    x, y = h5py.File(fa, "r"), h5py.File(fb, "r")
    names = []
    x.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
    for n in names:
        if n in ("extra/main_schedule", "rng_state", "deck"):  # the decks differ in dem.initial_state
            continue
        assert np.asarray(x[n][()]).tobytes() == np.asarray(y[n][()]).tobytes(), f"{fb}: {n} differs"
    assert x.attrs["step"] == y.attrs["step"], (x.attrs["step"], y.attrs["step"])
print(f"start and end checkpoints bit-identical ({len(names)} datasets)")
PY
expect_error() {  # expect_error MESSAGE ARGS...: a non-zero exit whose message names dem.initial_state
  local want="$1"; shift
  if "$sqdem" run "$deck" --out "$work/bad" --overwrite "$@" >"$work/bad.out" 2>&1; then
    echo "FAIL: accepted: $*"; exit 1
  fi
  grep -q "dem.initial_state.*$want" "$work/bad.out" || { echo "FAIL: message for $*:"; cat "$work/bad.out"; exit 1; }
}
expect_error "semi_axes or density changed" --set "dem.initial_state=$work/settled" \
  --set 'particles.0.semi_axes=[0.0015, 0.0015, 0.003]'
expect_error "semi_axes or density changed" --set "dem.initial_state=$work/settled" --set 'materials.0.density=1600'
expect_error "neither a checkpoint file nor a run directory" --set "dem.initial_state=$work/nowhere"
expect_error "no checkpoint in" --set "dem.initial_state=$work"
echo "initial_state: ok"
