#!/usr/bin/env bash
# Usage: paper_bed_refusals.sh SQDEM SOURCE_DIR
# The paper bed's observers with parameters that cannot work in its scene are
# refused by `sqdem check`, with the deck key: a Lacey sampling cell longer
# than the bed is wide, and a dispersion window shorter than the step after
# which observers are sampled.
set -uo pipefail
sqdem="$1"; deck="$2/cases/paper-bed/bubbling.yaml"
fail=0
expect() {  # expect PATTERN ARGS...: check exits non-zero and prints PATTERN
  local want="$1"; shift
  local out
  if out="$("$sqdem" check "$deck" "$@" 2>&1)"; then
    echo "not ok - accepted: $*"; fail=1; return
  fi
  if grep -q -- "$want" <<<"$out"; then echo "ok - refused: $*"; else
    echo "not ok - message for $*:"; echo "$out" | head -5; fail=1; fi
}
"$sqdem" check "$deck" >/dev/null 2>&1 && echo "ok - the deck itself passes" || { echo "not ok - the deck fails check"; fail=1; }
expect "observers.1.cell_sizes.0.size: sampling cell 0.300000 m along x is longer than the sampled region" \
  --set 'observers.1.cell_sizes=[{size: [0.3, 0.02, 0.02]}]'
expect "observers.2.window: window 1e-05 s is shorter than the step 0.0002082654025 s after which observers are sampled" \
  --set 'observers.2.every=1e-5' --set 'observers.2.window=1e-5'
expect "observers.3.window: window 0.000010 s is shorter than the sampling interval" --set 'observers.3.window=1e-5'
exit $fail
