# Shape families of the moving-bed benchmarks (bench/moving/run.sh): sets
# `axes` and `blk` (deck values of semi_axes and blockiness) for a scene and
# a family. Bubbling bed: d_v = 4 mm (the AR-2 ellipsoid is the paper's
# Table 3 particle; the n = 4 super-quadric has AR 2 and d_v = 4 mm, from
# V = 2 abc e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2), e = 2/n). Hopper: the
# oblate candy of cases/hopper-liu (AR 0.53), the sphere of its volume
# (d_v = 10.975 mm, cases/hopper-liu/spheres.yaml) and the n = 4
# super-quadric of the same aspect ratio and volume.
moving_shape() {
  case "$1/$2" in
    bubbling/sphere) axes="[0.002, 0.002, 0.002]"; blk="[2, 2]" ;;
    bubbling/ellipsoid-ar2) axes="[0.00158, 0.00158, 0.00316]"; blk="[2, 2]" ;;
    bubbling/superquadric-n4) axes="[0.0013724, 0.0013724, 0.0027448]"; blk="[4, 4]" ;;
    hopper/sphere) axes="[0.0054876, 0.0054876, 0.0054876]"; blk="[2, 2]" ;;
    hopper/ellipsoid-ar0.53) axes="[0.00678, 0.00678, 0.003595]"; blk="[2, 2]" ;;
    hopper/superquadric-n4) axes="[0.0058617, 0.0058617, 0.0031081]"; blk="[4, 4]" ;;
    *) echo "unknown scene/shape '$1/$2'" >&2; return 1 ;;
  esac
}
bubbling_shapes=(ellipsoid-ar2 sphere superquadric-n4)
hopper_shapes=(ellipsoid-ar0.53 sphere superquadric-n4)
