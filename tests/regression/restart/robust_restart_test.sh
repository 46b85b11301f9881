#!/usr/bin/env bash
# Usage: robust_restart_test.sh SQDEM SOURCE_DIR WORK_DIR
# Stops and restarts of a small DEM run (pour_box.yaml) in every phase, and
# the restart's safety checks (issue 20). Every comparison is with the same
# deck run uninterrupted: a self-comparison, bit for bit (final checkpoint,
# every dataset) and byte for byte (monitors/dem.csv).
#  1. SIGINT while filling, while settling and in the main phase: exit 130,
#     a checkpoint, no *.tmp monitor; --restart continues bit for bit, and
#     the observer's rows up to the checkpoint are kept.
#  2. SIGKILL at an arbitrary moment: the monitors keep their rows; --restart
#     continues from the newest checkpoint and dem.csv ends equal to the
#     reference's (the rows after the checkpoint are dropped and rewritten).
#  3. The newest checkpoints truncated: --restart passes over them (logged)
#     and continues from the newest readable one.
#  4. --restart of a finished run changes nothing (summary.json kept).
#  5. A deck that changes the physics is refused, naming the key; a
#     directory that is not a run directory is refused.
set -u
sqdem="$1"; src="$2"; work="$3"
deck="$src/tests/regression/restart/pour_box.yaml"
compare="/usr/bin/python3 $src/tests/regression/restart/compare_checkpoints.py"
rm -rf "$work"; mkdir -p "$work"
pass=0; fail=0
ok() { echo "ok - $1"; pass=$((pass + 1)); }
bad() { echo "not ok - $1"; fail=$((fail + 1)); }
final() { ls "$1"/checkpoints/checkpoint_*.h5 | sort | tail -1; }

"$sqdem" run "$deck" --out "$work/ref" >/dev/null 2>&1 || bad "reference run failed"
ref_final=$(final "$work/ref")
settled=$(grep -o "settled at t = [0-9.]*" "$work/ref/log.txt" | grep -o "[0-9.]*$")

# 1. SIGINT in each phase (SQDEM_TEST_SIGNAL_AT_STEP raises it at that step):
# step 100 is while the pour falls, 3000 while settling (settled at ~3500),
# 5000 in the main phase.
for n in 100 3000 5000; do
  d="$work/sigint-$n"
  SQDEM_TEST_SIGNAL_AT_STEP=$n "$sqdem" run "$deck" --out "$d" >"$d.log" 2>&1; code=$?
  [[ $code -eq 130 ]] && ok "SIGINT at step $n: exit 130" || bad "SIGINT at step $n: exit $code"
  ls "$d"/checkpoints/checkpoint_*.h5 >/dev/null 2>&1 && ok "SIGINT at step $n wrote a checkpoint" \
    || bad "SIGINT at step $n: no checkpoint"
  [[ -z "$(find "$d" -name '*.tmp')" && -s "$d/monitors/dem.csv" ]] \
    && ok "monitors under their final names at step $n" || bad "monitors at step $n: $(ls "$d/monitors")"
  "$sqdem" run "$deck" --out "$d" --restart >"$d.restart.log" 2>&1 || bad "restart after step $n failed"
  out=$($compare "$ref_final" "$(final "$d")" 2>&1) && ok "restart from step $n: $out" \
    || bad "restart from step $n differs: $out"
  cmp -s "$work/ref/monitors/dem.csv" "$d/monitors/dem.csv" && ok "dem.csv after the step-$n restart" \
    || bad "dem.csv after the step-$n restart differs"
done
# The main-phase restart keeps the observer's earlier rows beside the new
# ones: bed.before-step-5001.csv is the start of the reference's bed.csv.
kept="$work/sigint-5000/monitors/bed.before-step-5001.csv"
if [[ -s "$kept" ]] && cmp -s "$kept" <(head -n "$(wc -l <"$kept")" "$work/ref/monitors/bed.csv"); then
  ok "observer rows up to the checkpoint kept ($(($(wc -l <"$kept") - 2)) rows)"
else
  bad "observer rows before the restart: $(ls "$work/sigint-5000/monitors")"
fi

# 2. SIGKILL during a longer main phase with checkpoints every 0.05 s.
long=(--set dem.end_time=3 --set output.checkpoint_interval=0.05)
"$sqdem" run "$deck" --out "$work/long-ref" "${long[@]}" >/dev/null 2>&1 || bad "long reference failed"
("$sqdem" run "$deck" --out "$work/killed" "${long[@]}" >/dev/null 2>&1) &
pid=$!
for _ in $(seq 1 400); do
  (( $(ls "$work/killed/checkpoints" 2>/dev/null | wc -l) >= 6 )) && break
  sleep 0.02
done
kill -KILL "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
rows=$(grep -c '' "$work/killed/monitors/dem.csv")
(( rows > 2 )) && ok "SIGKILL left dem.csv with $rows lines" || bad "SIGKILL: dem.csv has $rows lines"
"$sqdem" run "$deck" --out "$work/killed" "${long[@]}" --restart >"$work/killed.log" 2>&1 || bad "restart after SIGKILL"
out=$($compare "$(final "$work/long-ref")" "$(final "$work/killed")" 2>&1) && ok "restart after SIGKILL: $out" \
  || bad "restart after SIGKILL differs: $out"
cmp -s "$work/long-ref/monitors/dem.csv" "$work/killed/monitors/dem.csv" && ok "dem.csv complete after SIGKILL" \
  || bad "dem.csv after SIGKILL and restart differs from the reference"

# 3. The two newest checkpoints damaged (truncated): the third newest is used.
cp -r "$work/long-ref" "$work/damaged"
rm "$work/damaged/summary.json"
mapfile -t cps < <(ls "$work/damaged/checkpoints"/checkpoint_*.h5 | sort -r)
for f in "${cps[0]}" "${cps[1]}"; do truncate -s 2000 "$f"; done
"$sqdem" run "$deck" --out "$work/damaged" "${long[@]}" --restart >"$work/damaged.log" 2>&1; code=$?
[[ $code -eq 0 ]] && ok "restart past damaged checkpoints exits 0" || bad "restart past damaged checkpoints: exit $code"
[[ $(grep -c "passes over a damaged checkpoint" "$work/damaged/log.txt") -eq 2 ]] \
  && ok "both damaged checkpoints logged" || bad "damaged checkpoints not logged: $(tail -3 "$work/damaged.log")"
grep -q "restarted from the checkpoint at .* step $((10#$(basename "${cps[2]}" .h5 | cut -d_ -f2)))" "$work/damaged/log.txt" \
  && ok "continued from the newest readable checkpoint" || bad "not continued from ${cps[2]}"
out=$($compare "$(final "$work/long-ref")" "$(final "$work/damaged")" 2>&1) && ok "past damaged checkpoints: $out" \
  || bad "past damaged checkpoints differs: $out"

# 4. --restart of a finished run: nothing to do, nothing changed.
cp "$work/ref/summary.json" "$work/summary.before"
out=$("$sqdem" run "$deck" --out "$work/ref" --restart 2>&1); code=$?
[[ $code -eq 0 ]] && grep -q "nothing to continue" <<<"$out" && ok "restart of a finished run: nothing to continue" \
  || bad "restart of a finished run: exit $code: $out"
cmp -s "$work/summary.before" "$work/ref/summary.json" && ok "summary.json (observers' results) kept" \
  || bad "summary.json changed by a restart of a finished run"

# 5. Decks that change the physics are refused, naming the key.
for change in "particles.0.count=41:particles.0.count is 40" "materials.0.density=1600:materials.0.density is 1500" \
  "dem.dt=1e-5:dem.dt is 0"; do
  set_arg="${change%%:*}"; expect="${change#*:}"
  out=$("$sqdem" run "$deck" --out "$work/sigint-5000" --restart --set "$set_arg" 2>&1); code=$?
  [[ $code -ne 0 ]] && grep -q "$expect in the checkpoint's deck" <<<"$out" && ok "restart refuses --set $set_arg" \
    || bad "restart with --set $set_arg: exit $code: $out"
done
mkdir -p "$work/stranger"; echo mine >"$work/stranger/notes.txt"
out=$("$sqdem" run "$deck" --out "$work/stranger" --restart-from "$ref_final" 2>&1); code=$?
[[ $code -ne 0 ]] && grep -q "not an sqdem run directory" <<<"$out" && ok "restart into a stranger's folder refused" \
  || bad "restart into a non-run directory: exit $code: $out"
[[ -z "$settled" ]] && bad "reference log has no settle time"

echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
