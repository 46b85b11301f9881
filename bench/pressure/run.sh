#!/usr/bin/env bash
# Runs the pressure-solver benchmark on 1 and 2 MPI ranks and writes
# bench/pressure/RESULTS.md (tables plus date and machine). Timings on a shared
# 2-core machine are noisy; compare rows of one run, not runs of one day.
#
# Usage: bench/pressure/run.sh [build-dir] [extra bench_pressure arguments...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:-${here}/../../build}"
shift || true
exe="${build}/bin/bench_pressure"
[[ -x "${exe}" ]] || { echo "no ${exe}; build the target bench_pressure first" >&2; exit 1; }
out="${here}/RESULTS.md"
mpirun_cmd=(mpirun --allow-run-as-root --oversubscribe)

{
  echo "# Pressure solver benchmark"
  echo
  echo "Date: $(date -u '+%Y-%m-%d %H:%M UTC'); host: $(uname -n), $(nproc) cores" \
       "($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'))."
  echo "Command: \`bench/pressure/run.sh $*\`; source: bench/pressure/bench_pressure.cpp."
  echo
  echo "Problem: -div(k grad p) = f on a cube of n^3 cells, inflow flux at z-, fixed pressure at z+,"
  echo "closed walls; k = 0.7 + 0.3 sin(2 pi (x - t)) cos(pi (z + t)) cos(2 pi y) drifts by t = 0.01 per"
  echo "solve (slowly changing voidage). Each solve is warm-started from the previous solution."
  echo "'setup s' is the MueLu work per solve (full rebuilds, or the RP refresh), 'solve s' the CG time;"
  echo "us/cell/solve = (setup + solve) / cells, averaged over solves 2..S (the first setup is reported"
  echo "separately because a long run amortises it). Hierarchy policies: rebuild-on-change (full setup"
  echo "every solve), reuse-adaptive (keep everything, rebuild when iterations grow 1.5x), refresh-adaptive"
  echo "(keep aggregates and P/R, recompute coarse matrices and smoothers every solve). 'cpu' columns use"
  echo "rank 0's process CPU time, which a loaded machine distorts less than wall time. 'k update s' is"
  echo "set_cell_coefficients (import of neighbour k, harmonic means, in-place matrix refresh), not in us/cell."
  for np in 1 2; do
    echo
    echo "## ${np} rank(s)"
    echo
    echo "Load average before this section: $(cut -d' ' -f1-3 /proc/loadavg) (2 cores shared with other jobs)."
    echo
    "${mpirun_cmd[@]}" -np "${np}" "${exe}" "$@"
  done
  echo
  echo "## 1 rank, Chebyshev smoother (why it is not the default: it degrades with a reused hierarchy)"
  echo
  echo "Load average before this section: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo
  "${mpirun_cmd[@]}" -np 1 "${exe}" --smoother chebyshev --cells 100000,1000000 "$@"
} | tee "${out}"
echo "wrote ${out}"
