#!/usr/bin/env bash
# Usage: observer_resume_test.sh SQDEM SOURCE_DIR WORK_DIR
# A main phase stopped twice by SIGINT and continued with --restart: the
# umf-ramp observer rebuilds its samples from the rows kept by each restart
# (Observer::resume), so its summary (every step's mean and spread, the
# fitted U_mf) equals the uninterrupted run's. A self-comparison: the
# restart is bit for bit (restart_test.sh), and the monitor rows carry 10
# significant digits, so each step's mean and spread agree to 1e-9 of its
# mean pressure drop, and U_mf to 1e-9 relative.
set -u
sqdem="$1"; src="$2"; work="$3"
deck="$src/tests/regression/restart/umf_ramp_bed.yaml"
py=/usr/bin/python3
rm -rf "$work"; mkdir -p "$work"
pass=0; fail=0
ok() { echo "ok - $1"; pass=$((pass + 1)); }
bad() { echo "not ok - $1"; fail=$((fail + 1)); }

"$sqdem" run "$deck" --out "$work/ref" >"$work/ref.out" 2>&1 || { echo "reference run failed"; cat "$work/ref.out"; exit 1; }
# The main phase's first step, from its start checkpoint's name.
start=$(grep -o "start of the main phase .*checkpoint_[0-9]*" "$work/ref/log.txt" | grep -o "[0-9]*$" | sed 's/^0*//')
[[ -n "$start" ]] || { echo "no main-phase start checkpoint in the log"; exit 1; }
d="$work/stopped"
# The main phase is ~3000 DEM steps of 6e-5 s: stops at t ~ 0.06 and 0.12 s,
# at the ends of ramp steps 2 and 4, inside a checkpoint interval each.
for at in $((start + 1000)) $((start + 2000)); do
  SQDEM_TEST_SIGNAL_AT_STEP=$at "$sqdem" run "$deck" --out "$d" $([[ -d $d ]] && echo --restart) \
    >"$work/stop-$at.out" 2>&1; code=$?
  [[ $code -eq 130 ]] && ok "SIGINT at step $at: exit 130" || bad "SIGINT at step $at: exit $code"
done
"$sqdem" run "$deck" --out "$d" --restart >"$work/final.out" 2>&1 && ok "the run finished after two restarts" \
  || bad "the final restart failed (see $work/final.out)"
n=$(ls "$d"/monitors/umf.before-step-*.csv 2>/dev/null | wc -l)
((n == 2)) && ok "two restarts kept two files of earlier rows" || bad "$n files of earlier umf rows"
grep -q "observers continuing from their earlier rows: umf" "$d/log.txt" && ok "the log names umf as continued" \
  || bad "the log does not say umf continued"
grep -q "observers starting again from the restart: bed" "$d/log.txt" && ok "the log names bed as started again" \
  || bad "the log does not say bed started again"
out=$($py - "$work/ref/summary.json" "$d/summary.json" <<'PY'
import json, sys
ref, got = (json.load(open(f))["observers"]["umf"] for f in sys.argv[1:3])
assert len(ref["steps"]) == 6, f"reference has {len(ref['steps'])} steps, the deck ramps 6"
assert len(got["steps"]) == len(ref["steps"]), f"{len(got['steps'])} steps after restarts, {len(ref['steps'])} uninterrupted"
worst = 0.0
for a, b in zip(ref["steps"], got["steps"]):
    assert a["samples"] == b["samples"], f"U = {a['u_m_s']}: {b['samples']} samples, {a['samples']} uninterrupted"
    # dp's rows carry 10 digits: its mean and spread are exact to ~1e-10 of |mean dp|.
    scale = {"u_m_s": abs(a["u_m_s"]), "mean_dp_pa": abs(a["mean_dp_pa"]), "std_dp_pa": abs(a["mean_dp_pa"])}
    for k in scale:
        worst = max(worst, abs(a[k] - b[k]) / scale[k])
for k in ("umf_m_s", "plateau_pa"):
    if (ref[k] is None) != (got[k] is None):
        raise AssertionError(f"{k}: {got[k]} after restarts, {ref[k]} uninterrupted")
    if ref[k] is not None:
        worst = max(worst, abs(ref[k] - got[k]) / abs(ref[k]))
assert worst < 1e-9, f"largest relative difference {worst:.2e}"
print(f"6 steps, {sum(s['samples'] for s in got['steps'])} samples, U_mf {got['umf_m_s']}, largest relative difference {worst:.1e}")
PY
) && ok "umf summary after two restarts equals the uninterrupted one: $out" || bad "umf summary differs: $out"
echo "$pass passed, $fail failed"
((fail == 0))
