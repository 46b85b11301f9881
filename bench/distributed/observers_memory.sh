#!/usr/bin/env bash
# Peak memory per rank with and without the particle observers (issue 16:
# observers reduce over the ranks instead of gathering every particle to
# every rank). observers_memory.yaml (10,000 spheres falling onto a floor for
# 0.02 s, lacey, dispersion, bed-height and hopper-discharge every 2 ms; and
# 100,000 smaller spheres) on 1 and 2 ranks, with its observers and with
# none; summary.json dem.peak_memory_mb_per_rank (getrusage of every rank).
# With BASELINE (an sqdem binary of an earlier commit) the same runs of it
# side by side (BASELINE_LABEL says what it is). Writes
# bench/distributed/OBSERVERS_MEMORY.md.
# Usage: bench/distributed/observers_memory.sh [BASELINE]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
sqdem="${SQDEM_BIN:-${SQDEM_BUILD_DIR:-$root/build}/bin/sqdem}"
baseline="${1:-}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work="${SQDEM_RUNS:-$root/runs}/bench-observers-memory"
rm -rf "$work"; mkdir -p "$work"
load_before="$(uptime | sed 's/.*load average: //')"
big=(--set particles.0.count=100000 --set "particles.0.semi_axes=[0.001, 0.001, 0.001]")
for binary in this ${baseline:+baseline}; do
  exe="$sqdem"; [[ "$binary" == baseline ]] && exe="$baseline"
  for size in 1e4 1e5; do
    extra=(); [[ "$size" == 1e5 ]] && extra=("${big[@]}")
    for ranks in 1 2; do
      for obs in with none; do
        none=(); [[ "$obs" == none ]] && none=(--set "observers=[]")
        mpirun --oversubscribe -n "$ranks" "$exe" run "$here/observers_memory.yaml" \
          --out "$work/$binary-$size-$ranks-$obs" "${extra[@]}" "${none[@]}" > "$work/$binary-$size-$ranks-$obs.out" 2>&1
      done
    done
  done
done
load_after="$(uptime | sed 's/.*load average: //')"
commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
base_version="${BASELINE_LABEL:-an earlier build}"
/usr/bin/python3 - "$work" "$here/OBSERVERS_MEMORY.md" "$commit" "$load_before" "$load_after" "$baseline" \
  "$base_version" <<'PY'
import json, os, sys
work, out, commit, load0, load1, baseline, base_version = sys.argv[1:]
binaries = ["this"] + (["baseline"] if baseline else [])
def peak(b, size, ranks, obs):
    s = json.load(open(f"{work}/{b}-{size}-{ranks}-{obs}/summary.json"))
    return s["dem"]["peak_memory_mb_per_rank"], s.get("observers", {})
with open(out, "w") as f:
    f.write("# Peak memory per rank of the particle observers\n\n")
    f.write(f"Written by `bench/distributed/observers_memory.sh` at commit {commit}"
            + (f" against the baseline binary `{baseline}` ({base_version})" if baseline else "")
            + f". Load average before {load0}, after {load1}.\n\n")
    f.write("`observers_memory.yaml`: spheres filled into a box periodic in x and y and falling onto its floor "
            "for 0.02 s (572 DEM steps) while lacey, dispersion, bed-height and hopper-discharge sample every "
            "2 ms; 10^4 spheres of 4 mm and 10^5 of 2 mm. `dem.peak_memory_mb_per_rank` of each rank (MB), "
            "with the deck's observers and with none; the observers' share is the difference.\n\n")
    f.write("| binary | particles | ranks | peak per rank, with observers | without | observers' share (largest rank) |\n")
    f.write("|---|---|---|---|---|---|\n")
    for b in binaries:
        for size in ("1e4", "1e5"):
            for ranks in (1, 2):
                w, obs = peak(b, size, ranks, "with")
                n, _ = peak(b, size, ranks, "none")
                f.write(f"| {b} | {size} | {ranks} | {' / '.join(f'{x:.1f}' for x in w)} | "
                        f"{' / '.join(f'{x:.1f}' for x in n)} | {max(w) - max(n):+.1f} |\n")
    # The check of the result: the observers' summaries on 1 and 2 ranks.
    f.write("\nThe same observers' results on 1 and 2 ranks (this binary, 10^5 particles): ")
    one, two = peak("this", "1e5", 1, "with")[1], peak("this", "1e5", 2, "with")[1]
    f.write(f"Lacey MI {one['lacey']['mean_mixing_index']:.12g} and {two['lacey']['mean_mixing_index']:.12g}, "
            f"bed height {one['bed']['mean_m']:.12g} and {two['bed']['mean_m']:.12g} m, "
            f"D_z {one['dispersion']['dispersion_m2_s']['z']:.12g} and {two['dispersion']['dispersion_m2_s']['z']:.12g} m^2/s.\n")
print(f"observers_memory: wrote {out}")
PY
