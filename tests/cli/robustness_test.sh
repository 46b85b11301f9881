#!/usr/bin/env bash
# Usage: robustness_test.sh SQDEM SOURCE_DIR WORK_DIR
# Issue 20's findings as an adversarial user met them, each now a located
# error or a run that stops itself with a report (the exact documented
# behaviour is asserted): blow-ups, hangs, writes outside the run directory,
# unreadable messages, huge decks. Each check prints "ok - ..." or "not ok - ...".
set -u
sqdem="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
pass=0; fail=0
ok() { echo "ok - $1"; pass=$((pass + 1)); }
bad() { echo "not ok - $1"; fail=$((fail + 1)); }
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open('$1')); print(eval(sys.argv[1], {}, {'d': d}))" "$2"; }
box="$src/tests/regression/restart/pour_box.yaml"
hopper="$src/tests/cli/decks/hopper_small.yaml"
# run_expect NAME CODE PATTERN ARGS...: exit code CODE (within 120 s) and PATTERN on stderr/stdout.
run_expect() {
  local name="$1" want="$2" pattern="$3"; shift 3
  out=$(timeout 120 "$sqdem" "$@" 2>&1); code=$?
  if [[ $code -eq $want ]] && grep -qE -- "$pattern" <<<"$out"; then ok "$name"; else bad "$name (exit $code): ${out:0:600}"; fi
}

# 1. A time step far too large stops with the step, the particle and the cause (was: exit 0 with 1e11 m).
for dt in 1 0.1 0.01; do
  run_expect "dt = $dt s is a blow-up naming the time step" 1 \
    "blow-up in the fill phase at step [0-9]+: .*id [0-9]+.*Likely cause: the time step: dt = $dt s" \
    run "$box" --out "$work/dt-$dt" --set dem.dt=$dt
  ls "$work/dt-$dt"/checkpoints/blown_up_*.h5 >/dev/null 2>&1 && [[ -s "$work/dt-$dt/monitors/dem.csv" ]] \
    && ok "dt = $dt: last state saved, monitors kept" || bad "dt = $dt: no blown_up checkpoint or monitor"
  ls "$work/dt-$dt"/checkpoints/checkpoint_*.h5 >/dev/null 2>&1 && bad "dt = $dt: a restartable checkpoint of garbage" \
    || ok "dt = $dt: --restart has nothing to pick up"
done
# 2. A hopper that discharges everything below delete_below_z is a success; particles lost through the
#    floor (a step so large they tunnel through it) are a blow-up naming the wall.
run_expect "hopper discharging every particle succeeds" 0 "done in" run "$hopper" --out "$work/hopper"
[[ "$(json "$work/hopper/summary.json" "d['dem']['particles_deleted']")" == 30 ]] \
  && ok "all 30 particles left through the orifice" || bad "hopper deleted $(json "$work/hopper/summary.json" "d['dem']['particles_deleted']")"
run_expect "particles through the hopper floor are a blow-up" 1 "centre went through wall 4 in one step" \
  run "$hopper" --out "$work/hopper-floor" --set dem.dt=1e-3 --set "particles.0.velocity=[0, 0, -6]" \
  --set dem.settle.enabled=false --set walls.4.orifice.open_at=100
# 3. No hang: 1e20 m/s in a periodic box, and a particle region far outside a periodic domain (both
#    reached the endless wrap loop); with the guard off the step's coordinate check still stops it.
periodic=(--set "domain.periodic=[x]" --set "walls.0.open_faces=[x-, x+, z+]")
run_expect "1e20 m/s in a periodic box stops" 1 "blow-up in the fill phase at step 1: .*more than 1e\+06 box lengths" \
  run "$box" --out "$work/fast" "${periodic[@]}" --set "particles.0.velocity=[1e20, 0, 0]"
# 1000 m/s: several periods per step (one floor() wrap each). An initial speed is one the scene
# supplies (the derived bound is 10 x 1000 m/s), so the guard is given max_speed: it stops the run
# at its first check (every 10 steps).
run_expect "1000 m/s in a periodic box: the speed guard" 1 \
  "blow-up in the fill phase at step 10: particle [0-9]+ moves at 1000 m/s .*beyond the 100 m/s the scene can supply" \
  run "$box" --out "$work/fast-1000" "${periodic[@]}" --set "particles.0.velocity=[1000, 0, 0]" \
  --set dem.guard.max_speed=100
run_expect "1e20 m/s with the guard off stops (absurd coordinate)" 1 "more than 1e\+06 box lengths" \
  run "$box" --out "$work/fast-off" "${periodic[@]}" --set "particles.0.velocity=[1e20, 0, 0]" \
  --set dem.guard.enabled=false
run_expect "a region 1e17 m outside a periodic domain stops" 1 "blow-up|error" \
  run "$box" --out "$work/far" "${periodic[@]}" --set "particles.0.region.lower=[1e17, 0, 0.03]" \
  --set "particles.0.region.upper=[1.00000001e17, 0.03, 0.06]"
# A pour into a region that stays full (found by the fuzzing): a located error, not a fill phase for ever.
run_expect "a pour that can never finish is a located error" 1 \
  "particles.0.count: [0-9]+ of 2000 particles could not be poured: the region took none in 20 pours in a row" \
  run "$box" --out "$work/full-region" --set particles.0.count=2000
# 4. Names that become file names are plain names; --out '' is an error.
for name in "../../x" "/tmp/sqdem-escape" "a/b" ".."; do
  run_expect "observer name '$name' is a located error" 1 \
    "pour_box.yaml.*observers.0.name|--set.*observer name '$name' must be a plain name" \
    run "$box" --out "$work/name" --set "observers.0.name=$name"
done
[[ ! -e "$work/x.csv" && ! -e /tmp/sqdem-escape.csv && ! -e "$work/name" ]] \
  && ok "nothing written for a bad name" || bad "a bad observer name wrote something"
cat >"$work/twice.yaml" <<EOF
$(grep -v '^observers:\|model: bed-height' "$box")
observers:
  - {model: bed-height, name: bed, every: 0.01}
  - {model: hopper-discharge, name: bed, every: 0.01, outlet_z: 0}
EOF
run_expect "two observers with one name are an error" 1 "observers.1.name: two observers are called 'bed'" \
  run "$work/twice.yaml" --out "$work/twice"
run_expect "--out '' is an error" 1 "output directory must not be empty" run "$box" --out ""
# 5. Messages: a model without 'model:', duplicate keys, deep nesting, a huge deck.
printf 'name: a\nobservers: [{}]\n' >"$work/nomodel.yaml"
run_expect "observers: [{}] is a located error" 1 "nomodel.yaml:2:13: error: observers.0: missing required key 'model'" \
  check "$work/nomodel.yaml"
printf 'name: a\ncoupling: {drag: {}}\n' >"$work/nodrag.yaml"
run_expect "coupling: {drag: {}} is a located error" 1 "nodrag.yaml:2:18: error: coupling.drag: missing required key 'model'" \
  check "$work/nodrag.yaml"
printf 'name: a\nname: b\ndrag_study: {points: 3, points: 4}\n' >"$work/dup.yaml"
run_expect "a duplicate top-level key is located" 1 "dup.yaml:2:1: error: name: duplicate key 'name' \(first given at line 1\)" \
  check "$work/dup.yaml"
run_expect "a duplicate nested key is located" 1 "dup.yaml:3:25: error: drag_study.points: duplicate key 'points'" \
  check "$work/dup.yaml"
/usr/bin/python3 -c "print('name: a\nx: ' + '[' * 500 + ']' * 500)" >"$work/deep.yaml"
run_expect "500 levels of nesting are refused" 1 "deep.yaml:2:1: error: nested more than 64 levels deep" check "$work/deep.yaml"
/usr/bin/python3 -c "
import sys
with open(sys.argv[1], 'w') as f:
    f.write('name: a\nx:\n')
    line = '  - [' + ', '.join(['1'] * 50) + ']\n'
    for _ in range(17 * 2**20 // len(line)): f.write(line)
" "$work/huge.yaml"
start=$(date +%s)
run_expect "a 17 MB deck is refused" 1 "decks are limited to 16777216 bytes" check "$work/huge.yaml"
(( $(date +%s) - start < 10 )) && ok "the huge deck is refused before parsing" || bad "the huge deck took $(( $(date +%s) - start )) s"

# 6. Limits before allocation: a located error with the estimate (was: std::bad_alloc, no location).
SQDEM_MEMORY_LIMIT=8G run_expect "a billion particles: located, with the estimate" 1 \
  "particles.0.count: 1000000000 particles would need about 2.0 TB \(an estimate\); SQDEM_MEMORY_LIMIT allows 8.6 GB" \
  run "$box" --out "$work/many" --set particles.0.count=1000000000
[[ ! -e "$work/many" ]] && ok "nothing written for a billion particles" || bad "a run directory for a billion particles"
run_expect "1e5 gas cells per axis: located, with the estimate" 1 \
  "gas.cells: a gas grid of 1e\+15 cells would need about 500.0 PB" \
  run "$src/tests/regression/restart/coupled_bed.yaml" --out "$work/cells" --set "gas.cells=[100000, 100000, 100000]"
run_expect "a 1 nm Lacey cell: named, with the estimate" 1 \
  "lacey observer 'lacey', cell size coarse: a sampling grid of 1.2e\+25 cells would need about" \
  run "$src/tests/regression/analyze/free_fall.yaml" --out "$work/lacey" --set "observers.1.cell_sizes.0.size=[1e-9, 1e-9, 1e-9]"

echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
