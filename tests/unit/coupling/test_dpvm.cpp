// DPVM (paper eqs. 18-20) against closed forms: the solid volume a particle
// puts on the grid is its volume exactly; the share that falls beyond a cell
// face converges to the spherical-cap volume as the sub-boxes shrink; the
// symmetric cases split exactly; periodic sides wrap and walls clamp; and the
// force mapping and the interpolation are adjoint (the identity the coupling's
// momentum conservation rests on).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sqdem/coupling/dpvm.hpp"

namespace {

using sqdem::Quat;
using sqdem::Vec3;
using sqdem::coupling::DpvmMap;
using sqdem::coupling::GridGeometry;
namespace dem = sqdem::dem;
namespace geometry = sqdem::geometry;

constexpr double kPi = 3.14159265358979323846;

GridGeometry grid(int nx, int ny, int nz, double h, bool periodic = false) {
  GridGeometry g;
  g.origin = {0.0, 0.0, 0.0};
  g.spacing = {h, h, h};
  g.cells[0] = nx, g.cells[1] = ny, g.cells[2] = nz;
  for (bool& p : g.periodic) p = periodic;
  return g;
}

dem::ParticleState particles(const std::vector<Vec3>& x, const std::vector<Quat>& q,
                             const std::vector<int>& shape) {
  dem::ParticleState s(x.size());
  auto hx = Kokkos::create_mirror_view(s.position);
  auto hq = Kokkos::create_mirror_view(s.orientation);
  auto hs = Kokkos::create_mirror_view(s.shape);
  for (std::size_t i = 0; i < x.size(); ++i) {
    hx(i) = x[i];
    hq(i) = q[i];
    hs(i) = shape[i];
  }
  Kokkos::deep_copy(s.position, hx);
  Kokkos::deep_copy(s.orientation, hq);
  Kokkos::deep_copy(s.shape, hs);
  return s;
}

std::vector<double> cell_volumes(const DpvmMap& map) {
  Kokkos::View<double*> v("v", static_cast<std::size_t>(map.grid().num_cells()));
  map.solid_volume(v);
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  return std::vector<double>(h.data(), h.data() + h.extent(0));
}

// Volume of the cap of height t of a sphere of radius R (Archimedes).
double cap_volume(double R, double t) { return kPi * t * t * (3.0 * R - t) / 3.0; }

TEST(Dpvm, SolidVolumeIsTheParticleVolumeExactly) {
  dem::ShapeTable shapes;
  shapes.add({1e-3, 1e-3, 1e-3, 2.0, 2.0});
  shapes.add({0.5e-3, 0.5e-3, 1e-3, 2.0, 2.0});  // AR 2 prolate
  shapes.add({1e-3, 0.6e-3, 0.4e-3, 4.0, 6.0});  // blocky super-quadric
  shapes.upload();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x;
  std::vector<Quat> q;
  std::vector<int> s;
  double total = 0.0;
  for (int i = 0; i < 300; ++i) {
    x.push_back({u(rng) * 6e-3, u(rng) * 6e-3, u(rng) * 6e-3});
    q.push_back(sqdem::normalized(Quat{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}));
    s.push_back(i % 3);
    total += shapes.properties[static_cast<std::size_t>(i % 3)].volume;
  }
  for (int n : {1, 3, 6}) {
    DpvmMap map(grid(4, 4, 4, 1.5e-3, true), shapes, {n, n, n});
    map.update(particles(x, q, s));
    double sum = 0.0;
    for (double v : cell_volumes(map)) sum += v;
    // Every kept point carries V_p / N_in: only round-off separates the sums.
    EXPECT_NEAR(sum, total, 1e-13 * total) << n << " sub-boxes";
    EXPECT_EQ(map.outside_points(), 0);  // periodic: nothing is outside
  }
}

TEST(Dpvm, ShareBeyondAFaceConvergesToTheSphericalCap) {
  // A sphere of radius R centred a distance R - t before the face x = h:
  // the cell beyond holds the cap of height t.
  const double R = 1e-3, h = 4e-3, t = 0.4e-3;
  dem::ShapeTable shapes;
  shapes.add({R, R, R, 2.0, 2.0});
  shapes.upload();
  const double exact = cap_volume(R, t) / (4.0 / 3.0 * kPi * R * R * R);
  double finest = 1.0;
  for (int n : {5, 10, 20, 40}) {
    DpvmMap map(grid(2, 1, 1, h), shapes, {n, n, n});
    map.update(particles({{h - (R - t), 0.5 * h, 0.5 * h}}, {Quat{}}, {0}));
    const auto v = cell_volumes(map);
    const double share = v[1] / (v[0] + v[1]);
    const double error = std::abs(share - exact);
    // The sub-box centres sample the cap with a staircase of width 2R/n:
    // its error is below one slab of the sphere, (2R/n) pi R^2 / V = 1.5/n
    // (it is not monotone in n: staircase errors partly cancel).
    EXPECT_LT(error, 1.5 / n) << n;
    finest = error;
  }
  EXPECT_LT(finest, 2e-3);  // 40^3 sub-boxes: measured 3e-4 of the particle volume
}

TEST(Dpvm, RotationCarriesTheSubBoxes) {
  // A prolate ellipsoid (c along body z) turned 90 degrees about y lies
  // along world x: its cap beyond the face x = h is the sphere-of-radius-c
  // cap scaled by a b / c^2 (the ellipsoid is an affine sphere).
  const double a = 0.5e-3, c = 1e-3, h = 4e-3, t = 0.5e-3;
  dem::ShapeTable shapes;
  shapes.add({a, a, c, 2.0, 2.0});
  shapes.upload();
  const Quat turn = Quat::from_axis_angle({0.0, 1.0, 0.0}, 0.5 * kPi);
  DpvmMap map(grid(2, 1, 1, h), shapes, {24, 24, 48});
  map.update(particles({{h - (c - t), 0.5 * h, 0.5 * h}}, {turn}, {0}));
  const auto v = cell_volumes(map);
  const double exact = cap_volume(c, t) / (4.0 / 3.0 * kPi * c * c * c);  // fraction is affine-invariant
  EXPECT_NEAR(v[1] / (v[0] + v[1]), exact, 0.01);
  // Unrotated, the same particle lies along z, wholly inside cell 0 (its x reach is a < c - t).
  map.update(particles({{h - (c - t), 0.5 * h, 0.5 * h}}, {Quat{}}, {0}));
  EXPECT_EQ(cell_volumes(map)[1], 0.0);
}

TEST(Dpvm, SymmetricSplitAtACellCornerIsExact) {
  // Centred on the corner shared by 8 cells, with an even sub-box count the
  // kept points are mirror-symmetric: each cell gets exactly V/8.
  const double R = 1e-3, h = 3e-3;
  dem::ShapeTable shapes;
  shapes.add({R, R, R, 2.0, 2.0});
  shapes.upload();
  DpvmMap map(grid(2, 2, 2, h), shapes, {8, 8, 8});
  map.update(particles({{h, h, h}}, {Quat{}}, {0}));
  const auto v = cell_volumes(map);
  const double V = shapes.properties[0].volume;
  for (double x : v) EXPECT_NEAR(x, V / 8.0, 1e-13 * V);
}

TEST(Dpvm, PeriodicSidesWrapAndWallsClamp) {
  const double R = 1e-3, h = 4e-3;
  dem::ShapeTable shapes;
  shapes.add({R, R, R, 2.0, 2.0});
  shapes.upload();
  // Centred on the periodic face x = 0: half in the first cell, half in the last.
  DpvmMap periodic(grid(3, 1, 1, h, true), shapes, {8, 8, 8});
  periodic.update(particles({{0.0, 0.5 * h, 0.5 * h}}, {Quat{}}, {0}));
  auto v = cell_volumes(periodic);
  const double V = shapes.properties[0].volume;
  EXPECT_NEAR(v[0], 0.5 * V, 1e-13 * V);  // sums of N_in equal parts: round-off
  EXPECT_NEAR(v[2], 0.5 * V, 1e-13 * V);
  EXPECT_EQ(v[1], 0.0);
  // The same particle against a wall: nothing is lost, the outside half is counted.
  DpvmMap walled(grid(3, 1, 1, h, false), shapes, {8, 8, 8});
  walled.update(particles({{0.0, 0.5 * h, 0.5 * h}}, {Quat{}}, {0}));
  v = cell_volumes(walled);
  EXPECT_NEAR(v[0], V, 1e-13 * V);
  EXPECT_EQ(walled.outside_points(), walled.points_of_shape(0) / 2);
}

TEST(Dpvm, ForceMappingAndInterpolationAreAdjoint) {
  // sum_j (spread K)_j u_j = sum_i K_i (gather u)_i and sum_j (spread f)_j = sum_i f_i:
  // the gas loses exactly the momentum the particles gain.
  dem::ShapeTable shapes;
  shapes.add({0.6e-3, 0.6e-3, 1.2e-3, 2.0, 2.0});
  shapes.upload();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 200;
  std::vector<Vec3> x;
  std::vector<Quat> q;
  for (int i = 0; i < n; ++i) {
    x.push_back({u(rng) * 9e-3, u(rng) * 9e-3, u(rng) * 9e-3});
    q.push_back(sqdem::normalized(Quat{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}));
  }
  DpvmMap map(grid(3, 3, 3, 3e-3, true), shapes, {5, 5, 5});
  map.update(particles(x, q, std::vector<int>(n, 0)));
  const std::size_t nc = 27;
  Kokkos::View<double*> K("K", n), beta("beta", nc);
  Kokkos::View<sqdem::Vec3*> f("f", n), F("F", nc), ucell("u", nc), up("up", n);
  auto hK = Kokkos::create_mirror_view(K);
  auto hf = Kokkos::create_mirror_view(f);
  auto hu = Kokkos::create_mirror_view(ucell);
  for (int i = 0; i < n; ++i) {
    hK(i) = u(rng);
    hf(i) = {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
  }
  for (std::size_t j = 0; j < nc; ++j) hu(j) = {u(rng), u(rng), u(rng)};
  Kokkos::deep_copy(K, hK);
  Kokkos::deep_copy(f, hf);
  Kokkos::deep_copy(ucell, hu);
  map.spread(Kokkos::View<const double*>(K), beta);
  map.spread(Kokkos::View<const Vec3*>(f), F);
  map.gather(Kokkos::View<const Vec3*>(ucell), up);
  auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), beta);
  auto hF = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), F);
  auto hup = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), up);
  Vec3 cells{0, 0, 0}, parts{0, 0, 0}, fc{0, 0, 0}, fp{0, 0, 0};
  for (std::size_t j = 0; j < nc; ++j) {
    cells += hb(j) * hu(j);
    fc += hF(j);
  }
  for (int i = 0; i < n; ++i) {
    parts += hK(i) * hup(i);
    fp += hf(i);
  }
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(cells[d], parts[d], 1e-12 * std::abs(parts[d]));
    EXPECT_NEAR(fc[d], fp[d], 1e-12 * (std::abs(fp[d]) + 1.0));
  }
}

}  // namespace
