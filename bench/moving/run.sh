#!/usr/bin/env bash
# Throughput of moving beds (issue 17): (a) the bubbling periodic slice of
# the paper's bed at U = 2 U_mf, (b) the hopper discharge of cases/hopper-liu,
# (c) the settled bed of bench/dem; spheres, ellipsoids and n = 4
# super-quadrics in each. Every timed run starts from a state prepared once
# (dem.initial_state) so the summary's DEM timers and counters cover only
# the timed phase. Then the run-time-against-error table of the bubbling
# AR-2 bed (DEM step, skin, DPVM sub-boxes). Writes bench/moving/RESULTS.md
# (report.py) from the run directories.
# Usage: bench/moving/run.sh [STAGE ...]   stages: prep time table report (default: all)
# Environment: TABLE_SETTINGS (how many of the table's settings, default all), REPEATS (default 5), REPEATS_N4 (default 3), SCENES (default "bubbling hopper settled"),
#   SQDEM_BUILD_DIR, SQDEM_BENCH_WORK (default <repo>/runs/bench-moving),
#   RESULTS (the file report writes, default bench/moving/RESULTS.md),
#   SQDEM_MOVING_AR2_START (a checkpoint of the bubbling AR-2 slice to start
#   from instead of preparing one), ONLY_SHAPES (a subset of shape names).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
sqdem="${SQDEM_BUILD_DIR:-$root/build}/bin/sqdem"
work="${SQDEM_BENCH_WORK:-$root/runs/bench-moving}"
repeats="${REPEATS:-5}"
repeats_n4="${REPEATS_N4:-3}"  # the n = 4 runs cost 3-4x the others
read -r -a scenes <<<"${SCENES:-bubbling hopper settled}"
stages=("$@")
[ ${#stages[@]} -eq 0 ] && stages=(prep time table report)
source "$here/shapes.sh"
source "$here/../dem/shapes.sh"
mkdir -p "$work/prep" "$work/time" "$work/table"
wanted() { [ -z "${ONLY_SHAPES:-}" ] || [[ " $ONLY_SHAPES " == *" $1 "* ]]; }
scene_wanted() { [[ " ${scenes[*]} " == *" $1 "* ]]; }

# One sqdem run with its process CPU time beside it (cpu_s in DIR/cpu.txt).
run() {
  local dir="$1"; shift
  mkdir -p "$dir"
  /usr/bin/time -f "%U %S" -o "$dir.cpu" nice "$sqdem" run "$@" --out "$dir" --overwrite >"$dir.log" 2>&1 || {
    echo "bench/moving: run failed, see $dir.log" >&2; return 1; }
  mv "$dir.cpu" "$dir/cpu.txt"
  uptime >"$dir/uptime.txt"
}
newest_checkpoint() { ls "$1"/checkpoints/checkpoint_*.h5 | sort | tail -1; }
# The shape overrides as an array (values hold spaces).
shape_sets() { ss=(--set "particles.0.semi_axes=$axes" --set "particles.0.blockiness=$blk"); }

prep() {
  # (a) 0.5 s of gas after a short settle (the bed is then bubbling).
  for shape in "${bubbling_shapes[@]}"; do
    scene_wanted bubbling && wanted "$shape" || continue
    local start="$work/prep/bubbling-$shape.h5"
    [ -f "$start" ] && continue
    if [ "$shape" = ellipsoid-ar2 ] && [ -n "${SQDEM_MOVING_AR2_START:-}" ]; then
      cp "$SQDEM_MOVING_AR2_START" "$start"; continue
    fi
    moving_shape bubbling "$shape"; shape_sets
    run "$work/prep/bubbling-$shape" "$here/bubbling.yaml" "${ss[@]}" --set dem.end_time=0.5 \
      --set output.checkpoint_interval=0.5 --set dem.settle.max_time=0.5
    cp "$(newest_checkpoint "$work/prep/bubbling-$shape")" "$start"
  done
  # (b) poured and settled; the orifice opens at the start of the timed phase.
  # (The discharge cannot be run far here: ellipsoids and super-quadrics
  # slide over the orifice's rim, which the wall model does not have, and
  # the wall-crossing guard stops the run; see NOTES.md.)
  for shape in "${hopper_shapes[@]}"; do
    scene_wanted hopper && wanted "$shape" || continue
    local start="$work/prep/hopper-$shape.h5"
    [ -f "$start" ] && continue
    moving_shape hopper "$shape"; shape_sets
    [ -d "$work/prep/hopper-$shape/checkpoints" ] ||
      run "$work/prep/hopper-$shape" "$here/hopper.yaml" "${ss[@]}" --set dem.end_time=0.0001 \
        --set output.checkpoint_interval=1.0
    ls "$work/prep/hopper-$shape"/checkpoints/checkpoint_*.h5 | sort | head -1 | xargs -I{} cp {} "$start"
  done
  # (c) bench/dem's bed poured and settled (its checkpoint at the start of the main phase).
  for shape in "${bench_shapes[@]}"; do
    scene_wanted settled && wanted "$shape" || continue
    local start="$work/prep/settled-$shape.h5"
    [ -f "$start" ] && continue
    bench_shape "$shape"; shape_sets
    # Without the speed and overlap guard, as bench/dem ran before it existed: pouring
    # the n = 4 bed at its dt (0.29 of the Rayleigh time) overlaps a pair by 0.22 d_v.
    run "$work/prep/settled-$shape" "$here/../dem/bed.yaml" "${ss[@]}" --set dem.end_time=0.0001 \
      --set output.checkpoint_interval=1.0 --set dem.guard.enabled=false
    ls "$work/prep/settled-$shape"/checkpoints/checkpoint_*.h5 | sort | head -1 | xargs -I{} cp {} "$start"
  done
}

# Timed main phases: bubbling 0.1 s (~4800 DEM steps), hopper the first 0.12 s of the
# discharge (hopper.yaml), settled 2000 steps.
deck_of() { case "$1" in bubbling) echo "$here/bubbling.yaml" ;; hopper) echo "$here/hopper.yaml" ;;
  settled) echo "$here/../dem/bed.yaml" ;; esac; }
shapes_of() { case "$1" in bubbling) echo "${bubbling_shapes[@]}" ;; hopper) echo "${hopper_shapes[@]}" ;;
  settled) echo "${bench_shapes[@]}" ;; esac; }
set_shape() { if [ "$1" = settled ]; then bench_shape "$2"; else moving_shape "$1" "$2"; fi; }

time_runs() {
  for k in $(seq 1 "$repeats"); do  # repeats outermost: drift of the machine spreads over all shapes
    for scene in "${scenes[@]}"; do
      for shape in $(shapes_of "$scene"); do
        wanted "$shape" || continue
        [ "$shape" = superquadric-n4 ] && [ "$k" -gt "$repeats_n4" ] && continue
        set_shape "$scene" "$shape"; shape_sets
        [ -f "$work/time/$scene-$shape/r$k/summary.json" ] && continue
        run "$work/time/$scene-$shape/r$k" "$(deck_of "$scene")" "${ss[@]}" \
          --set "dem.initial_state=$work/prep/$scene-$shape.h5" --set output.checkpoint_interval=0
      done
    done
  done
}

# Run time against error, bubbling AR-2 bed, 0.2 s from the same bubbling state.
table_settings=(
  "default|"
  "rayleigh 0.3|--set dem.rayleigh_fraction=0.3"
  "rayleigh 0.1|--set dem.rayleigh_fraction=0.1"
  "skin 0.5|--set dem.skin_fraction=0.5"
  "sub-boxes 3|--set coupling.sub_boxes=[3,3,3]"
  "skin 0.15|--set dem.skin_fraction=0.15"
  "sub-boxes 1|--set coupling.sub_boxes=[1,1,1]"
)
table_runs() {
  moving_shape bubbling ellipsoid-ar2; shape_sets
  local i=0
  for entry in "${table_settings[@]}"; do
    local name="${entry%%|*}" sets="${entry#*|}"
    local dir="$work/table/s$i"; i=$((i + 1))
    [ "$i" -le "${TABLE_SETTINGS:-99}" ] || continue
    [ -f "$dir/summary.json" ] && continue
    # shellcheck disable=SC2086
    run "$dir" "$here/bubbling.yaml" "${ss[@]}" --set "dem.initial_state=$work/prep/bubbling-ellipsoid-ar2.h5" \
      --set dem.end_time=0.2 $sets
    echo "$name" >"$dir/setting.txt"
  done
}

for stage in "${stages[@]}"; do
  case "$stage" in
    prep) prep ;;
    time) time_runs ;;
    table) table_runs ;;
    report) /usr/bin/python3 "$here/report.py" "$work" "${RESULTS:-$here/RESULTS.md}" ;;
    *) echo "unknown stage '$stage' (prep time table report)" >&2; exit 1 ;;
  esac
done
