#pragma once
// Rows of the particle fields (for_each_particle_field in
// particle_state.hpp, the one list of them) as flat host vectors: what
// checkpoints, snapshots and the migration between MPI ranks read and write.
//
// Each field is a view of rows of `components` values of one element type
// (double, int32, int64); field_rows() and set_field_rows() move a whole
// view to and from a flat row-major host vector of that type, bit exact.
#include <Kokkos_Core.hpp>
#include <cstdint>
#include <vector>

#include "sqdem/dem/particle_state.hpp"

namespace sqdem::dem {

// How a field's view maps to rows of scalars.
template <class View>
struct ParticleFieldTraits;

template <class... P>
struct ParticleFieldTraits<Kokkos::View<Vec3*, P...>> {
  using Scalar = double;
  static constexpr int components = 3;
  template <class H>
  static Scalar get(const H& h, std::size_t i, int c) {
    return h(i)[c];
  }
  template <class H>
  static void set(const H& h, std::size_t i, int c, Scalar v) {
    h(i)[c] = v;
  }
};

template <class... P>
struct ParticleFieldTraits<Kokkos::View<Quat*, P...>> {
  using Scalar = double;
  static constexpr int components = 4;  // q0 q1 q2 q3, scalar first
  template <class H>
  static Scalar get(const H& h, std::size_t i, int c) {
    const Quat& q = h(i);
    return c == 0 ? q.w : c == 1 ? q.x : c == 2 ? q.y : q.z;
  }
  template <class H>
  static void set(const H& h, std::size_t i, int c, Scalar v) {
    Quat& q = h(i);
    (c == 0 ? q.w : c == 1 ? q.x : c == 2 ? q.y : q.z) = v;
  }
};

template <class... P>
struct ParticleFieldTraits<Kokkos::View<int* [3], P...>> {
  using Scalar = std::int32_t;
  static constexpr int components = 3;
  template <class H>
  static Scalar get(const H& h, std::size_t i, int c) {
    return h(i, c);
  }
  template <class H>
  static void set(const H& h, std::size_t i, int c, Scalar v) {
    h(i, c) = v;
  }
};

template <class T, class... P>
struct ParticleFieldTraits<Kokkos::View<T*, P...>> {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, int> || std::is_same_v<T, std::int64_t>,
                "a particle field of scalars is double, int or int64");
  using Scalar = std::conditional_t<std::is_same_v<T, int>, std::int32_t, T>;
  static constexpr int components = 1;
  template <class H>
  static Scalar get(const H& h, std::size_t i, int) {
    return h(i);
  }
  template <class H>
  static void set(const H& h, std::size_t i, int, Scalar v) {
    h(i) = v;
  }
};

template <class View>
using ParticleFieldScalar = typename ParticleFieldTraits<std::remove_const_t<View>>::Scalar;
template <class View>
constexpr int particle_field_components = ParticleFieldTraits<std::remove_const_t<View>>::components;

// The rows [first, first + count) of a field (all rows by default) as a
// flat row-major host vector.
template <class View>
std::vector<ParticleFieldScalar<View>> field_rows(const View& view, std::size_t first = 0,
                                                  std::size_t count = static_cast<std::size_t>(-1)) {
  using Traits = ParticleFieldTraits<std::remove_const_t<View>>;
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  const std::size_t n = count == static_cast<std::size_t>(-1) ? h.extent(0) - first : count;
  std::vector<ParticleFieldScalar<View>> out(n * Traits::components);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < Traits::components; ++c)
      out[i * Traits::components + static_cast<std::size_t>(c)] = Traits::get(h, first + i, c);
  return out;
}

// The selected rows of a field, in the order given (migration packs them).
template <class View>
std::vector<ParticleFieldScalar<View>> field_rows(const View& view, const std::vector<std::size_t>& rows) {
  using Traits = ParticleFieldTraits<std::remove_const_t<View>>;
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  std::vector<ParticleFieldScalar<View>> out(rows.size() * Traits::components);
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (int c = 0; c < Traits::components; ++c)
      out[k * Traits::components + static_cast<std::size_t>(c)] = Traits::get(h, rows[k], c);
  return out;
}

// Sets every row of `view` (already sized) from a flat row-major vector of
// view.extent(0) * components values.
template <class View>
void set_field_rows(const View& view, const std::vector<ParticleFieldScalar<View>>& values) {
  using Traits = ParticleFieldTraits<std::remove_const_t<View>>;
  auto h = Kokkos::create_mirror_view(view);
  for (std::size_t i = 0; i < h.extent(0); ++i)
    for (int c = 0; c < Traits::components; ++c)
      Traits::set(h, i, c, values[i * Traits::components + static_cast<std::size_t>(c)]);
  Kokkos::deep_copy(view, h);
}

}  // namespace sqdem::dem
