# Shape families of the DEM benchmarks, all of d_v = 4 mm: sets `axes` and
# `blk` (deck values of semi_axes and blockiness) for a family name.
bench_shape() {
  case "$1" in
    sphere) axes="[0.002, 0.002, 0.002]"; blk="[2, 2]" ;;
    ellipsoid-ar2) axes="[0.0015874, 0.0015874, 0.0031748]"; blk="[2, 2]" ;;
    superquadric-n4) axes="[0.0014050, 0.0014050, 0.0028100]"; blk="[4, 4]" ;;
    *) echo "unknown shape family '$1'" >&2; return 1 ;;
  esac
}
bench_shapes=(sphere ellipsoid-ar2 superquadric-n4)
