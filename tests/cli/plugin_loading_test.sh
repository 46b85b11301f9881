#!/usr/bin/env bash
# Usage: plugin_loading_test.sh SQDEM SOURCE_DIR WORK_DIR TEST_PLUGIN_DIR
# Plugin loading safety, `check` building the model, and `analyze` refusing
# a schedule the snapshots cannot give. Each check prints "ok - ..." or
# "not ok - ..."; the script fails if any failed.
set -u
sqdem="$1"; src="$2"; work="$3"; plugins="$4"
decks="$src/tests/cli/decks"
rm -rf "$work"; mkdir -p "$work"
pass=0; fail=0
ok() { echo "ok - $1"; pass=$((pass + 1)); }
bad() { echo "not ok - $1"; fail=$((fail + 1)); }
has() { grep -qF -- "$1" <<<"$2"; }
unset SQDEM_PLUGIN_PATH

# 1. A model named by a path is refused at its deck key; nothing is loaded.
out="$("$sqdem" check "$decks/path_model.yaml" 2>&1)"; code=$?
[[ $code -eq 1 ]] && ok "path as model name exits 1" || bad "path model exit code $code"
has "path_model.yaml:4:48: error: drag_study.models.1.model: drag model name '../../tmp/evil' is not a plain name" "$out" \
  && ok "path as model name located at the deck key" || bad "path model message: $out"
out="$("$sqdem" describe drag/sub/dir 2>&1)"; code=$?
[[ $code -ne 0 ]] && has "drag model name 'sub/dir' is not a plain name" "$out" && ok "describe refuses a name with /" \
  || bad "describe drag/sub/dir: $out"

# 2. Not found: the message names the file looked for and SQDEM_PLUGIN_PATH.
out="$("$sqdem" describe drag/no-such-law 2>&1)"; code=$?
[[ $code -ne 0 ]] && has "no file sqdem-drag-no-such-law.so in the plugin search path" "$out" \
  && has "SQDEM_PLUGIN_PATH is not set" "$out" && ok "not-found names the file and the variable" \
  || bad "not-found message: $out"

# 3. SQDEM_PLUGIN_PATH entries that are missing or not folders are warnings.
touch "$work/a-file"
out="$(SQDEM_PLUGIN_PATH="$work/missing:$work/a-file" "$sqdem" plugins 2>&1)"; code=$?
[[ $code -eq 0 ]] && ok "plugins runs with bad path entries" || bad "plugins exit $code with bad path entries"
has "sqdem: warning: SQDEM_PLUGIN_PATH entry '$work/missing' does not exist" "$out" \
  && ok "missing path entry warned" || bad "missing entry: $out"
has "sqdem: warning: SQDEM_PLUGIN_PATH entry '$work/a-file' is not a folder" "$out" \
  && ok "file path entry warned" || bad "file entry: $out"
out="$(SQDEM_PLUGIN_PATH="$work/missing" "$sqdem" describe drag/no-such-law 2>&1)"
has "SQDEM_PLUGIN_PATH='$work/missing'" "$out" && ok "not-found shows the variable's value" || bad "value: $out"

# 4. Broken plugins are refused with a message, never a crash.
export SQDEM_PLUGIN_PATH="$plugins"
out="$("$sqdem" describe observer/null-record 2>&1)"; code=$?
[[ $code -eq 1 ]] && has "sqdem_plugin_record() returned no record (NULL)" "$out" \
  && ok "NULL record reported (exit 1)" || bad "NULL record (exit $code): $out"
out="$("$sqdem" describe observer/data-record 2>&1)"; code=$?
[[ $code -eq 1 ]] && has "its sqdem_plugin_record is not a function" "$out" \
  && ok "data-object record reported (exit 1)" || bad "data record (exit $code): $out"
out="$("$sqdem" describe drag/not-a-library 2>&1)"; code=$?
[[ $code -eq 1 ]] && has "the file is not a shared library (no ELF header)" "$out" \
  && ok "non-library file reported (exit 1)" || bad "not a library (exit $code): $out"

# 5. plugins -v reports each bad file and keeps listing the rest.
out="$("$sqdem" plugins -v 2>&1)"; code=$?
[[ $code -eq 1 ]] && ok "plugins -v exits 1 with bad plugins" || bad "plugins -v exit $code"
for name in null-record data-record not-a-library; do
  grep -q "^  $name - FAILED TO LOAD: " <<<"$out" && ok "plugins -v reports $name" || bad "plugins -v on $name: $out"
done
grep -q "^  direction-probe - test observer" <<<"$out" && grep -q "^  holzer-sommerfeld - " <<<"$out" \
  && grep -q "^  time-average - " <<<"$out" && ok "plugins -v lists the good plugins after the bad ones" \
  || bad "plugins -v listing: $out"

# 6. check builds the model: a constructor's refusal is located, as in run.
out="$("$sqdem" check "$decks/zero_direction_observer.yaml" 2>&1)"; code=$?
want="zero_direction_observer.yaml:12:5: observers.0: observer model 'direction-probe': direction must not be the zero vector"
[[ $code -eq 1 ]] && has "$want" "$out" && ok "check refuses a plugin constructor's error, located" \
  || bad "check zero direction (exit $code): $out"
out="$("$sqdem" run "$decks/zero_direction_observer.yaml" --out "$work/zero" 2>&1)"; code=$?
[[ $code -eq 1 ]] && has "$want" "$out" && [[ ! -e "$work/zero" ]] && ok "run refuses it the same way, writing nothing" \
  || bad "run zero direction (exit $code): $out"
out="$("$sqdem" check "$decks/zero_flow_direction.yaml" 2>&1)"; code=$?
[[ $code -eq 1 ]] && has "zero_flow_direction.yaml:5:38: drag_study.directions.0.vector: the flow direction must not be zero" "$out" \
  && ok "check refuses a zero drag-study direction, located" || bad "check zero flow direction (exit $code): $out"
out="$("$sqdem" run "$decks/zero_flow_direction.yaml" --out "$work/flow" 2>&1)"; code=$?
[[ $code -eq 1 && ! -e "$work/flow" ]] && ok "run refuses the zero direction before writing" || bad "run zero flow: $out"
unset SQDEM_PLUGIN_PATH

# 7. analyze: an observer interval that is not a multiple of the snapshot
# interval (0.01 s) is refused, located; --resample accepts it with a warning.
# Due at 0, 0.015, 0.03, 0.045, ... the lacey observer would take the first
# snapshot at or after each: 0, 0.02, 0.03, 0.05, 0.06, 0.08 (snapshot times
# carry the step's round-off, 0.0200...).
deck="$src/tests/regression/analyze/free_fall.yaml"
"$sqdem" run "$deck" --out "$work/ff" >/dev/null 2>&1 && ok "free-fall run for analyze" || bad "free-fall run"
taken='7 samples at t = 0, 0\.0200[0-9]*, 0\.0300[0-9]*, 0\.0500[0-9]*, 0\.0600[0-9]*, 0\.0800[0-9]*, \.\.\. s'
out="$("$sqdem" analyze "$deck" --from "$work/ff" --out "$work/post1" --set observers.1.every=0.015 2>&1)"; code=$?
[[ $code -eq 1 ]] && has "observers.1.every: observer 'lacey' samples every 0.015 s, which is not a multiple of the snapshot interval 0.01 s" "$out" \
  && has "due 7 times (t = 0, 0.015, 0.03, 0.045, 0.06, 0.075, ... s)" "$out" && grep -qE "$taken" <<<"$out" \
  && has "pass --resample to accept these sample times" "$out" && [[ ! -e "$work/post1" ]] \
  && ok "analyze refuses the schedule, located, naming the times" || bad "analyze refusal (exit $code): $out"
out="$("$sqdem" analyze "$deck" --from "$work/ff" --out "$work/post2" --set observers.1.every=0.015 --resample 2>&1)"; code=$?
[[ $code -eq 0 ]] && has "sqdem: warning: --set observers.1.every" "$out" && grep -qE "$taken" <<<"$out" \
  && grep -qE "$taken" "$work/post2/log.txt" && ok "--resample warns on stderr and in the log" \
  || bad "analyze --resample (exit $code): $out"
samples=$(grep -vc '^#\|^time' "$work/post2/monitors/lacey.csv")
[[ "$samples" -eq 7 ]] && ok "--resample analysis writes its 7 samples" || bad "lacey rows: $samples"
out="$("$sqdem" analyze "$deck" --from "$work/ff" --out "$work/post3" --set observers.1.every=0.03 2>&1)"; code=$?
[[ $code -eq 0 ]] && ! has "warning" "$out" && ok "a multiple of the snapshot interval runs silently" \
  || bad "analyze every=0.03 (exit $code): $out"

echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
