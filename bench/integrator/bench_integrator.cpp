// Integrator benchmark: ns per particle-step of first_half_kick_and_drift +
// second_half_kick for spheres, axisymmetric bodies and asymmetric bodies,
// with the splitting forced on for comparison, and the relative energy and
// angular-momentum error reached after the run (torque-free, gravity on).
// ns are per particle-step (wall and this process's CPU time; M p-st/s is
// from CPU time). Prints a table; never fails on time.
#include <sqdem/dem/integrator.hpp>

#include <Kokkos_Core.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace {

using sqdem::Quat;
using sqdem::Vec3;
namespace dem = sqdem::dem;

// Energy and |L| summed over the population (host mirror).
void totals(const dem::ParticleState& s, double& energy, double& momentum) {
  auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.angular_velocity);
  auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.orientation);
  auto I = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.inertia);
  energy = momentum = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 L = dem::body_angular_momentum(sqdem::rotation_matrix(q(i)), I(i), w(i));
    energy += dem::rotational_energy(I(i), L);
    momentum += sqdem::norm(L);
  }
}

void run(const char* name, const Vec3& inertia, bool shortcuts, int n, int steps) {
  dem::ParticleState s(n);
  auto w = Kokkos::create_mirror_view(s.angular_velocity);
  auto q = Kokkos::create_mirror_view(s.orientation);
  auto m = Kokkos::create_mirror_view(s.mass);
  auto I = Kokkos::create_mirror_view(s.inertia);
  for (int i = 0; i < n; ++i) {  // deterministic spread of orientations and spins, |omega| ~ 1 rad/s
    const double a = 0.37 * i, b = 0.11 * i;
    q(i) = Quat::from_axis_angle({std::cos(a), std::sin(a), std::cos(b)}, 0.5 + std::fmod(0.7 * i, 2.5));
    w(i) = {std::sin(b), std::cos(1.3 * a), 0.5 * std::sin(0.9 * a + 1.0)};
    m(i) = 1e-4, I(i) = inertia;
  }
  Kokkos::deep_copy(s.angular_velocity, w), Kokkos::deep_copy(s.orientation, q);
  Kokkos::deep_copy(s.mass, m), Kokkos::deep_copy(s.inertia, I);
  dem::IntegratorOptions options;
  options.symmetric_shortcuts = shortcuts;
  const double dt = 0.02;  // |omega| dt ~ 0.02 rad
  const Vec3 g{0.0, 0.0, -9.81};
  double e0, l0, e1, l1;
  totals(s, e0, l0);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (int k = 0; k < steps; ++k) {
    dem::first_half_kick_and_drift(s, dt, g, options);
    dem::second_half_kick(s, dt, g, options);
  }
  Kokkos::fence();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // CPU time of this process: the machine is shared, wall time includes waiting.
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  totals(s, e1, l1);
  const double ns = 1e9 * seconds / (static_cast<double>(n) * steps);
  const double cpu_ns = 1e9 * cpu_seconds / (static_cast<double>(n) * steps);
  std::printf("| %-34s | %7d | %6d | %8.1f | %8.1f | %9.2f | %9.1e | %9.1e |\n", name, n, steps, ns, cpu_ns,
              1e3 / cpu_ns, std::fabs(e1 - e0) / e0, std::fabs(l1 - l0) / l0);
}

}  // namespace

int main(int argc, char** argv) {
  Kokkos::initialize(argc, argv);
  {
    const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
    const int steps = argc > 2 ? std::atoi(argv[2]) : 200;
    std::printf("| %-34s | %7s | %6s | %8s | %8s | %9s | %9s | %9s |\n", "rotation path", "n", "steps",
                "wall ns", "CPU ns", "M p-st/s", "|dE|/E", "|d|L||/|L|");
    std::printf("|%s|---------|--------|----------|----------|-----------|-----------|-----------|\n",
                "------------------------------------");
    run("sphere (exact)", {1.0, 1.0, 1.0}, true, n, steps);
    run("axisymmetric 1:1:2 (exact)", {1.0, 1.0, 2.0}, true, n, steps);
    run("asymmetric 1:2:3 (splitting)", {1.0, 2.0, 3.0}, true, n, steps);
    run("sphere, splitting forced", {1.0, 1.0, 1.0}, false, n, steps);
    run("axisymmetric, splitting forced", {1.0, 1.0, 2.0}, false, n, steps);
  }
  Kokkos::finalize();
}
