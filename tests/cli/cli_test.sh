#!/usr/bin/env bash
# Usage: cli_test.sh SQDEM SOURCE_DIR WORK_DIR
# Each check prints "ok - ..." or "not ok - ..."; the script fails if any failed.
set -u
sqdem="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
pass=0; fail=0
ok() { echo "ok - $1"; pass=$((pass + 1)); }
bad() { echo "not ok - $1"; fail=$((fail + 1)); }
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open('$1')); print(eval(sys.argv[1], {}, {'d': d}))" "$2"; }
near() { /usr/bin/python3 -c "import sys; a,b,t=map(float,sys.argv[1:]); sys.exit(0 if abs(a-b)<=t*abs(b) else 1)" "$@"; }

# 1. A misspelt key fails with file:line:col, the key path and a suggestion; nothing runs.
out="$("$sqdem" run "$src/tests/cli/decks/misspelt.yaml" --out "$work/misspelt" 2>&1)"; code=$?
[[ $code -ne 0 ]] && ok "misspelt deck exits non-zero ($code)" || bad "misspelt deck exit code"
grep -q "misspelt.yaml:4:3: error: drag_study.re_mxa: unknown key 're_mxa'; did you mean 're_max'?" <<<"$out" \
  && ok "misspelt key located with suggestion" || bad "misspelt key message: $out"
[[ ! -e "$work/misspelt" ]] && ok "bad deck creates no output directory" || bad "output directory created for a bad deck"

# 2. Every bad value is reported, each at its own line, including a model's own parameters.
out="$("$sqdem" check "$src/tests/cli/decks/bad_values.yaml" 2>&1)"; code=$?
[[ $code -ne 0 ]] && ok "bad values exit non-zero" || bad "bad values exit code"
grep -q "bad_values.yaml:3:46: error: drag_study.models.0.switch_voidage: value 1.2 is out of range" <<<"$out" \
  && ok "model parameter range error located" || bad "model parameter message: $out"
grep -q "bad_values.yaml:5:42: error: drag_study.shapes.0.semi_axes.1: value -0.001 is out of range > 0 m" <<<"$out" \
  && ok "vector element range error located" || bad "semi-axis message: $out"
grep -q "bad_values.yaml:6:11: error: drag_study.points: value 1 is out of range" <<<"$out" \
  && ok "integer range error located" || bad "points message: $out"

# 3. check prints the resolved deck with defaults.
out="$("$sqdem" check "$src/cases/drag-study/deck.yaml")" && ok "drag-study deck is valid" || bad "drag-study check"
grep -q "voidage_function: true" <<<"$out" && ok "resolved deck shows model defaults" || bad "resolved deck: $out"
# The default case (a CFD-DEM bubbling bed, minutes to run) is only validated here.
"$sqdem" check "$src/cases/quickstart/deck.yaml" >/dev/null && ok "quickstart bubbling-bed deck is valid" \
  || bad "quickstart check"

# 4. run writes the run directory; --set overrides; an existing directory is protected.
"$sqdem" run "$src/cases/drag-study/deck.yaml" --out "$work/qs" --set drag_study.points=5 >/dev/null \
  && ok "drag-study runs" || bad "drag-study run failed"
for f in deck.resolved.yaml log.txt summary.json monitors/drag_study.csv; do
  [[ -s "$work/qs/$f" ]] && ok "run wrote $f" || bad "run did not write $f"
done
rows=$(json "$work/qs/summary.json" "d['studies']['drag_study']['rows']")
# 4 models x 4 shapes x 2 directions x 5 points
[[ "$rows" == 160 ]] && ok "summary counts 160 rows" || bad "summary rows = $rows"
grep -q "points: 5" "$work/qs/deck.resolved.yaml" && ok "override recorded in resolved deck" || bad "override not in resolved deck"
"$sqdem" run "$src/cases/drag-study/deck.yaml" --out "$work/qs" >/dev/null 2>&1 \
  && bad "run overwrote an existing directory" || ok "existing run directory is not overwritten"
# The sphere row at Re = 1e4 for Hoelzer-Sommerfeld: 24/Re + 3/sqrt(Re) + 0.42 (eq. 16, phi = phi_perp = 1).
cd_hs=$(grep '^holzer-sommerfeld,sphere,flow along' "$work/qs/monitors/drag_study.csv" | tail -1 | cut -d, -f9)
near "$cd_hs" 0.4524 1e-6 && ok "run's C_D matches eq. 16 for a sphere" || bad "sphere C_D at Re 1e4 = $cd_hs"
# Prolate AR 2 with the flow along its axis: phi_perp = (d_v / 2a)^2 = (abc)^(2/3) / a^2 (eq. 17).
pp=$(grep '^holzer-sommerfeld,prolate AR 2,flow along' "$work/qs/monitors/drag_study.csv" | head -1 | cut -d, -f5)
near "$pp" "$(/usr/bin/python3 -c 'print((1.58*1.58*3.16)**(2/3)/1.58**2)')" 1e-9 \
  && ok "crosswise sphericity from eq. 17" || bad "phi_perp = $pp"

# 5. drag: one point as JSON, against the formulas.
"$sqdem" drag --model holzer-sommerfeld --re 1 --sphericity 1 --crosswise 1 --json >"$work/hs.json" \
  && ok "drag --json runs" || bad "drag --json"
near "$(json "$work/hs.json" "d['cd0']")" 27.42 1e-12 && ok "sphere C_D0 at Re 1 is 27.42" || bad "cd0"
"$sqdem" drag --model gidaspow --re 10 --voidage 0.5 --json >"$work/g.json"
[[ "$(json "$work/g.json" "d['chi']")" == None ]] && ok "gidaspow has no Di Felice exponent (null)" || bad "chi not null"
near "$(json "$work/g.json" "d['cd']")" 12.333333333333 1e-10 && ok "gidaspow Ergun branch C_D" || bad "gidaspow cd"
"$sqdem" drag --model ganser --table --re-min 0.1 --re-max 100 --points 4 -o "$work/t.csv" \
  && [[ $(wc -l <"$work/t.csv") == 5 ]] && ok "drag --table writes CSV" || bad "drag --table"
out="$("$sqdem" drag --model holzer-somerfeld 2>&1)"; code=$?
[[ $code -ne 0 ]] && grep -q "did you mean 'holzer-sommerfeld'" <<<"$out" && ok "unknown drag model suggests nearest" \
  || bad "unknown model: $out"
out="$("$sqdem" drag --model gidaspow --param switching=smooth 2>&1)"; code=$?
[[ $code -ne 0 ]] && grep -q "param switching: 'smooth' is not one of: step, huilin" <<<"$out" \
  && ok "bad model parameter named" || bad "bad --param: $out"

# 6. plugins and describe.
"$sqdem" plugins -v | grep -q "holzer-sommerfeld - Hoelzer" && ok "plugins lists drag laws" || bad "plugins"
"$sqdem" describe drag/gidaspow | grep -q "switch_voidage (real, -) default 0.8" && ok "describe prints schema" \
  || bad "describe"
"$sqdem" describe --all --format md >"$work/models.md" && ok "describe --all --format md" || bad "describe --all"
diff -q "$work/models.md" "$src/docs/models.md" >/dev/null && ok "docs/models.md is current" \
  || bad "docs/models.md is stale: regenerate with 'sqdem describe --all --format md > docs/models.md'"

# 7. --help is sqdem's own (Kokkos prints its option list on --help unless hidden from it).
out="$("$sqdem" --help 2>&1)"
[[ "$(head -1 <<<"$out")" == "sqdem "*": CFD-DEM of super-quadric particles in gas-solid flows" ]] \
  && ! grep -q "Kokkos" <<<"$out" && ok "--help starts with sqdem's usage, no Kokkos banner" || bad "--help: $out"
out="$("$sqdem" run --help 2>&1)"
grep -q "^Usage: .* run " <<<"$out" && ! grep -q "Kokkos" <<<"$out" && ok "run --help is the run command's help" \
  || bad "run --help: $out"

echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
