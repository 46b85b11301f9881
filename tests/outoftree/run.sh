#!/usr/bin/env bash
# Usage: run.sh BUILD_DIR PLUGIN_SOURCE WORK_DIR
set -euo pipefail
build="$1"; plugin_src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
prefix="$work/prefix"
core_before=$(stat -c %Y "$build/lib/libsqdem_core.so."*.*.* | head -1)

cmake --install "$build" --prefix "$prefix" >"$work/install.log"
cmake -S "$plugin_src" -B "$work/plugin-build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  >"$work/configure.log"
cmake --build "$work/plugin-build" -j2 >"$work/build.log"
ls "$work/plugin-build/sqdem-drag-stokes-example.so" >/dev/null

export SQDEM_PLUGIN_PATH="$work/plugin-build"
app="$prefix/bin/sqdem"
"$app" plugins | grep -q "stokes-example"
"$app" plugins | grep -q "holzer-sommerfeld"   # installed plugins found next to the installed core
# Stokes' law: C_D0 = 24/Re exactly; with the Di Felice function C_D/C_D0 = eps^(1-chi).
"$app" drag --model stokes-example --re 2 --voidage 0.6 --json >"$work/point.json"
/usr/bin/python3 - "$work/point.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
assert abs(d["cd0"] - 12.0) < 1e-12, d
chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(2.0)) ** 2 / 2)
assert abs(d["chi"] - chi) < 1e-12, d
assert abs(d["cd"] / d["cd0"] - 0.6 ** (1 - chi)) < 1e-12, d
print("out-of-tree plugin: cd0 =", d["cd0"], "chi =", d["chi"])
PY
# The plugin's schema is validated like any other.
if "$app" drag --model stokes-example --param voidage_functon=false 2>"$work/err.txt"; then exit 1; fi
grep -q "did you mean 'voidage_function'" "$work/err.txt"
core_after=$(stat -c %Y "$build/lib/libsqdem_core.so."*.*.* | head -1)
[[ "$core_before" == "$core_after" ]]   # the core was not rebuilt
echo "1 passed, 0 failed"
