#!/usr/bin/env bash
# Usage: run.sh BUILD_DIR SOURCE_DIR WORK_DIR
# Installs sqdem into a temporary prefix, checks that only the plugin API
# headers are installed, builds the example plugins (tests/outoftree/*_plugin,
# the ones docs/plugins.md shows) against that prefix alone with
# find_package(sqdem), runs each in a deck and checks the results against
# closed forms; then builds two ABI probes with another libstdc++
# configuration and checks that they are refused with words. The core is
# not rebuilt.
set -euo pipefail
build="$1"; here="$2"; work="$3"
src_root="$(cd "$here/../.." && pwd)"
rm -rf "$work"; mkdir -p "$work"
prefix="$work/prefix"
core_before=$(stat -c %Y "$build/lib/libsqdem_core.so."*.*.* | head -1)

cmake --install "$build" --prefix "$prefix" >"$work/install.log"

# 1. The installed headers are the plugin API and nothing else.
installed=$(cd "$prefix/include" && find . -type f | sort)
expected=$( (cd "$src_root/core/include" && find ./sqdem/plugin -name '*.hpp'; echo ./sqdem/version.hpp) | sort)
if [[ "$installed" != "$expected" ]]; then
  echo "installed headers differ from sqdem/plugin/*.hpp + sqdem/version.hpp:"
  diff <(echo "$expected") <(echo "$installed") || true
  exit 1
fi

# The guide shows the examples as they are built here.
/usr/bin/python3 - "$src_root/docs/plugins.md" "$here" <<'PY'
import sys
guide = open(sys.argv[1]).read()
for example in ("stokes_plugin/stokes_example.cpp", "contact_plugin/spring_example.cpp",
                "observer_plugin/height_example.cpp"):
    code = open(f"{sys.argv[2]}/{example}").read().rstrip("\n")
    assert code in guide, f"docs/plugins.md does not show tests/outoftree/{example} as it is"
PY

# Configures and builds one plugin project against the prefix; no include
# path may point into the sqdem source or build tree.
build_plugin() {
  local name="$1"
  cmake -S "$here/$name" -B "$work/$name" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
    >"$work/$name.configure.log"
  /usr/bin/python3 - "$prefix" "$src_root" "$build" "$work/$name"/CMakeFiles/*/flags.make <<'PY'
import os, re, sys
prefix, src, build = (os.path.realpath(p) for p in sys.argv[1:4])
for flags in sys.argv[4:]:
    for line in open(flags):
        if not line.startswith("CXX_INCLUDES"):
            continue
        for path in re.findall(r"-(?:I|isystem)\s*(\S+)", line):
            path = os.path.realpath(path)
            inside = lambda root: path == root or path.startswith(root + os.sep)
            assert inside(prefix) or not (inside(src) or inside(build)), f"{flags}: include path {path} is in the sqdem tree"
PY
  cmake --build "$work/$name" -j2 >"$work/$name.build.log"
}

export SQDEM_PLUGIN_PATH="$work/stokes_plugin:$work/contact_plugin:$work/observer_plugin"
app="$prefix/bin/sqdem"

# 2. Drag law: Stokes' law, C_D0 = 24/Re exactly; with the Di Felice function C_D/C_D0 = eps^(1-chi).
build_plugin stokes_plugin
"$app" plugins | grep -q "stokes-example"
"$app" plugins | grep -q "holzer-sommerfeld"   # installed plugins found next to the installed core
"$app" drag --model stokes-example --re 2 --voidage 0.6 --json >"$work/point.json"
/usr/bin/python3 - "$work/point.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
assert abs(d["cd0"] - 12.0) < 1e-12, d
chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(2.0)) ** 2 / 2)
assert abs(d["chi"] - chi) < 1e-12, d
assert abs(d["cd"] / d["cd0"] - 0.6 ** (1 - chi)) < 1e-12, d
print("out-of-tree drag law: cd0 =", d["cd0"], "chi =", d["chi"])
PY
# The plugin's schema is validated like any other.
if "$app" drag --model stokes-example --param voidage_functon=false 2>"$work/err.txt"; then exit 1; fi
grep -q "did you mean 'voidage_function'" "$work/err.txt"
# In a deck: a drag study of one sphere at Re_p = 0.1, 1, 10 (two flow directions).
"$app" run "$here/stokes_study.yaml" --out "$work/stokes-run" >/dev/null
/usr/bin/python3 - "$work/stokes-run" <<'PY'
import csv, json, sys
run = sys.argv[1]
assert json.load(open(f"{run}/summary.json"))["studies"]["drag_study"]["rows"] == 6
rows = [r for r in csv.DictReader(l for l in open(f"{run}/monitors/drag_study.csv") if not l.startswith("#"))]
for r in rows:
    re = float(r["re"])
    assert abs(float(r["cd"]) - 24 / re) <= 1e-12 * 24 / re, r
print("out-of-tree drag law in a deck:", len(rows), "rows with C_D = 24/Re")
PY

# 3. Contact law and observer in one DEM deck: four spheres at rest on a
# floor sink by delta = m g / k_n into it (linear spring of spring-example).
build_plugin contact_plugin
build_plugin observer_plugin
"$app" run "$here/resting_spheres.yaml" --out "$work/spheres-run" >/dev/null
/usr/bin/python3 - "$work/spheres-run" <<'PY'
import json, math, sys
obs = json.load(open(f"{sys.argv[1]}/summary.json"))["observers"]["heights"]
r, rho, k, g = 0.002, 7800.0, 1000.0, 9.81
delta = rho * 4 / 3 * math.pi * r**3 * g / k
# Vertical oscillations decay as exp(-zeta omega t) (zeta = 0.22 for e = 0.5,
# omega = sqrt(k / m) ~ 2000 1/s): after the settle and 0.05 s of main phase
# below exp(-20), so the sinking matches the static one to 1e-3 of delta.
assert obs["particles"] == 4 and obs["samples"] == 6, obs
for key in ("mean_height_m", "lowest_height_m"):
    sink = r - obs[key]
    assert abs(sink - delta) <= 1e-3 * delta, (key, sink, delta)
print(f"out-of-tree contact law and observer: sinking {r - obs['mean_height_m']:.6e} m, m g / k = {delta:.6e} m")
PY
grep -q "^time,count,mean_z,lowest_z" "$work/spheres-run/monitors/heights.csv"

# 4. Plugins built with another libstdc++ ABI or debug mode are refused from
# their ABI record: a message that says what differs, no mangled symbols, no crash.
build_plugin abi_plugins
export SQDEM_PLUGIN_PATH="$work/abi_plugins"
set +e
old=$("$app" describe observer/old-string-abi 2>&1); old_code=$?
debug=$("$app" describe observer/debug-containers 2>&1); debug_code=$?
set -e
echo "$old"; echo "$debug"
[[ $old_code -eq 1 && $debug_code -eq 1 ]]
grep -qF "libstdc++ dual ABI: the plugin was built with _GLIBCXX_USE_CXX11_ABI=0, the core with _GLIBCXX_USE_CXX11_ABI=1 (std::string has another layout); rebuild the plugin without -D_GLIBCXX_USE_CXX11_ABI=0" <<<"$old"
grep -qF "libstdc++ debug mode: the plugin was built with _GLIBCXX_DEBUG, the core without" <<<"$debug"
grep -qF "rebuild the plugin without -D_GLIBCXX_DEBUG" <<<"$debug"
! grep -qE "_Z[A-Z0-9]|undefined symbol|Segmentation" <<<"$old$debug"

core_after=$(stat -c %Y "$build/lib/libsqdem_core.so."*.*.* | head -1)
[[ "$core_before" == "$core_after" ]]   # the core was not rebuilt
echo "1 passed, 0 failed"
