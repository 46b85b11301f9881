#!/bin/sh
# Runs the gas benchmark on 1 and 2 ranks; prints markdown for RESULTS.md.
# Usage: bench/gas/run.sh BUILD_DIR [max_cells] [steps]
B=${1:?build dir}; shift
echo "Date: $(date -u '+%Y-%m-%d %H:%M UTC'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
"$B/bin/bench_gas" "$@"
mpirun --allow-run-as-root --oversubscribe -np 2 "$B/bin/bench_gas" "$@"
