// Writes a small run directory with two particle snapshots for the
// plot_snapshot.py test: a 6 x 4 array of ellipsoids and super-quadrics in
// random orientations, two colours, a shear velocity profile.
// Usage: io_write_sample_run RUN_DIR
#include <Kokkos_Core.hpp>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sqdem/io/particle_snapshots.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s RUN_DIR\n", argv[0]);
    return 2;
  }
  Kokkos::ScopeGuard kokkos(argc, argv);
  const std::filesystem::path run = argv[1];
  std::filesystem::remove_all(run);
  const std::vector<sqdem::geometry::SuperQuadric> shapes = {
      {2e-3, 1e-3, 1e-3, 2.0, 2.0}, {1.5e-3, 1.5e-3, 1.5e-3, 2.0, 2.0}, {1.6e-3, 1.2e-3, 1e-3, 4.0, 4.0}};
  const int nx = 6, nz = 4;
  sqdem::dem::ParticleState state(nx * nz);
  auto pos = Kokkos::create_mirror_view(state.position);
  auto vel = Kokkos::create_mirror_view(state.velocity);
  auto ori = Kokkos::create_mirror_view(state.orientation);
  auto shp = Kokkos::create_mirror_view(state.shape);
  auto col = Kokkos::create_mirror_view(state.colour);
  auto ids = Kokkos::create_mirror_view(state.id);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss;
  for (int k = 0; k < nx * nz; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double x = 5e-3 * (k % nx), z = 5e-3 * (k / nx);
    pos(i) = {x, 0.0, z};
    vel(i) = {0.1 * z / 0.015, 0.0, -0.05 + 0.1 * x / 0.025};
    ori(i) = sqdem::normalized(sqdem::Quat{gauss(rng), gauss(rng), gauss(rng), gauss(rng)});
    shp(i) = k % 3;
    col(i) = x < 0.0125 ? 0 : 1;
    ids(i) = k;
  }
  Kokkos::deep_copy(state.position, pos);
  Kokkos::deep_copy(state.velocity, vel);
  Kokkos::deep_copy(state.orientation, ori);
  Kokkos::deep_copy(state.shape, shp);
  Kokkos::deep_copy(state.colour, col);
  Kokkos::deep_copy(state.id, ids);
  sqdem::io::SnapshotWriter writer(run, shapes);
  writer.write(state, 0.0, 0);
  for (std::size_t i = 0; i < pos.extent(0); ++i) pos(i).z -= 1e-3;
  Kokkos::deep_copy(state.position, pos);
  writer.write(state, 1e-3, 100);
  std::printf("%s\n", run.c_str());
  return 0;
}
