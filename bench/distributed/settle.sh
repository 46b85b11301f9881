#!/usr/bin/env bash
# The settled beds bench/distributed/run.sh times: bench/dem/bed.yaml (5000
# particles of d_v = 4 mm poured onto a floor, periodic in x and y), run on
# one rank until settled; the checkpoint at the start of its main phase is
# the bed. Usage: bench/distributed/settle.sh SHAPE [N]   (shapes of bench/dem/shapes.sh)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
shape="$1"
n="${2:-5000}"
sqdem="${SQDEM_BUILD_DIR:-$root/build}/bin/sqdem"
source "$root/bench/dem/shapes.sh"
bench_shape "$shape"
"$sqdem" run "$root/bench/dem/bed.yaml" --out "$root/runs/bench-distributed/bed-$shape-$n" --overwrite \
  --set "particles.0.count=$n" --set "particles.0.semi_axes=$axes" --set "particles.0.blockiness=$blk" \
  --set dem.end_time=0.0001 --set output.checkpoint_interval=1
