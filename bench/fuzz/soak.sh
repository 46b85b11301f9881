#!/usr/bin/env bash
# Deck-fuzzer soak (issue 20): the CTest fuzzer (tests/fuzz/deck_fuzz.py)
# with more mutations and several seeds. Usage:
#   bench/fuzz/soak.sh [SEEDS] [CHECKS] [RUNS]     (defaults: "1 2 3" 1000 100)
# Writes runs/fuzz-soak/seed-<s>/ and prints each seed's summary line and
# failures; exits 1 if any seed had a failure.
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
sqdem="${SQDEM_BUILD_DIR:-$root/build}/bin/sqdem"
seeds="${1:-1 2 3}"; checks="${2:-1000}"; runs="${3:-100}"
status=0
for s in $seeds; do
  /usr/bin/python3 "$root/tests/fuzz/deck_fuzz.py" "$sqdem" "$root" "$root/runs/fuzz-soak/seed-$s" \
    --seed "$s" --checks "$checks" --runs "$runs" || status=1
done
exit $status
