#!/usr/bin/env bash
# Usage: analyze_test.sh SQDEM DECK WORK_DIR
set -euo pipefail
sqdem="$1"; deck="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
"$sqdem" run "$deck" --out "$work/run" >/dev/null
"$sqdem" analyze "$deck" --from "$work/run" --out "$work/post" >/dev/null
# 1. Post-hoc equals in-run, to the last digit written.
for csv in dispersion.csv lacey.csv; do
  cmp "$work/run/monitors/$csv" "$work/post/monitors/$csv"
done
/usr/bin/python3 - "$work" <<'PY'
import csv, json, sys
work = sys.argv[1]
run = json.load(open(f"{work}/run/summary.json"))["observers"]
post = json.load(open(f"{work}/post/summary.json"))["observers"]
assert run == post, (run, post)
# 2. Free fall from rest is exact under velocity Verlet: z = z0 - g t^2 / 2, so
# over a window [a, b] every particle moves dz = -g (b^2 - a^2) / 2 and
# D_z = dz^2 / (2 (b - a)); nothing moves sideways.
g = 9.81
rows = [r for r in csv.DictReader(l for l in open(f"{work}/run/monitors/dispersion.csv") if not l.startswith("#"))]
assert len(rows) >= 9, len(rows)
for r in rows:
    b, w = float(r["time"]), float(r["window"])
    a = b - w
    dz = g * (b * b - a * a) / 2
    expected = dz * dz / (2 * w)
    assert abs(float(r["D_z"]) - expected) <= 1e-6 * expected, (r, expected)
    assert abs(float(r["D_x"])) < 1e-20 and abs(float(r["D_y"])) < 1e-20, r
print(f"analyze: {len(rows)} windows match the free-fall D_z; post-hoc output identical")
PY
echo "1 passed, 0 failed"
