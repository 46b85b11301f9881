#pragma once
// Shared by the I/O tests: a particle state full of awkward values, byte
// comparison of views, a scratch directory per test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <sqdem/dem/particle_state.hpp>
#include <string>
#include <vector>

namespace sqdem_io_test {

namespace fs = std::filesystem;

// Values a naive text or float32 path would corrupt: signed zero, the
// smallest subnormal, values near the range limits, infinities, a NaN with
// a payload, and then random bit patterns (any 64-bit pattern is a double).
inline double awkward_double(std::size_t k, std::mt19937_64& rng) {
  static const double special[] = {0.0,
                                   -0.0,
                                   1e-300,
                                   -1e-300,
                                   std::numeric_limits<double>::denorm_min(),
                                   DBL_MIN,
                                   1e300,
                                   -DBL_MAX,
                                   DBL_MAX,
                                   std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity(),
                                   3.141592653589793,
                                   -1.0 / 3.0};
  constexpr std::size_t n_special = sizeof(special) / sizeof(special[0]);
  if (k < n_special) return special[k];
  if (k == n_special) {
    const std::uint64_t payload_nan = 0x7ff4000000abcdefULL;  // signalling NaN, payload 0xabcdef
    double d;
    std::memcpy(&d, &payload_nan, sizeof d);
    return d;
  }
  const std::uint64_t bits = rng();
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

// A state of n particles where every double component and integer is
// distinct and awkward; images include negative values and the int range ends.
inline sqdem::dem::ParticleState awkward_state(std::size_t n, std::uint64_t seed, int shape_count) {
  sqdem::dem::ParticleState p(n);
  std::mt19937_64 rng(seed);
  std::size_t k = 0;
  const auto next = [&]() { return awkward_double(k++, rng); };
  auto pos = Kokkos::create_mirror_view(p.position);
  auto vel = Kokkos::create_mirror_view(p.velocity);
  auto omg = Kokkos::create_mirror_view(p.angular_velocity);
  auto ori = Kokkos::create_mirror_view(p.orientation);
  auto frc = Kokkos::create_mirror_view(p.force);
  auto trq = Kokkos::create_mirror_view(p.torque);
  auto img = Kokkos::create_mirror_view(p.image);
  auto mas = Kokkos::create_mirror_view(p.mass);
  auto ine = Kokkos::create_mirror_view(p.inertia);
  auto shp = Kokkos::create_mirror_view(p.shape);
  auto mat = Kokkos::create_mirror_view(p.material);
  auto col = Kokkos::create_mirror_view(p.colour);
  auto ids = Kokkos::create_mirror_view(p.id);
  std::uniform_int_distribution<int> image_dist(-1000, 1000);
  for (std::size_t i = 0; i < n; ++i) {
    for (auto* v : {&pos(i), &vel(i), &omg(i), &frc(i), &trq(i), &ine(i)})
      *v = sqdem::Vec3{next(), next(), next()};
    ori(i) = sqdem::Quat{next(), next(), next(), next()};
    mas(i) = next();
    for (int d = 0; d < 3; ++d) img(i, d) = image_dist(rng);
    shp(i) = static_cast<int>(i % static_cast<std::size_t>(shape_count));
    mat(i) = static_cast<int>(rng() % 7);
    col(i) = static_cast<int>(rng() % 3);
    ids(i) = static_cast<std::int64_t>(rng() >> 1) * ((i % 2) ? -1 : 1);
  }
  if (n > 1) {
    img(0, 0) = INT_MIN;
    img(0, 1) = INT_MAX;
    img(1, 2) = -1;
    ids(1) = std::numeric_limits<std::int64_t>::max();
  }
  Kokkos::deep_copy(p.position, pos);
  Kokkos::deep_copy(p.velocity, vel);
  Kokkos::deep_copy(p.angular_velocity, omg);
  Kokkos::deep_copy(p.orientation, ori);
  Kokkos::deep_copy(p.force, frc);
  Kokkos::deep_copy(p.torque, trq);
  Kokkos::deep_copy(p.image, img);
  Kokkos::deep_copy(p.mass, mas);
  Kokkos::deep_copy(p.inertia, ine);
  Kokkos::deep_copy(p.shape, shp);
  Kokkos::deep_copy(p.material, mat);
  Kokkos::deep_copy(p.colour, col);
  Kokkos::deep_copy(p.id, ids);
  return p;
}

// Byte equality of two views' host copies (doubles compared as bits, so
// NaN == NaN and 0.0 != -0.0).
template <class A, class B>
::testing::AssertionResult same_bytes(const A& a, const B& b, const char* what) {
  const auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), a);
  const auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
  if (ha.span() != hb.span())
    return ::testing::AssertionFailure() << what << ": " << ha.span() << " vs " << hb.span() << " elements";
  using T = typename decltype(ha)::value_type;
  if (ha.span() > 0 && std::memcmp(ha.data(), hb.data(), ha.span() * sizeof(T)) != 0)
    return ::testing::AssertionFailure() << what << ": bytes differ";
  return ::testing::AssertionSuccess();
}

// Fresh, empty directory under the system temporary directory.
inline fs::path scratch_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("sqdem_io_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline std::vector<fs::path> files_ending_with(const fs::path& dir, const std::string& suffix) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string s = e.path().string();
    if (s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(e.path());
  }
  return out;
}

}  // namespace sqdem_io_test
