#pragma once
// Oriented-bounding-box separating-axis test (Gottschalk et al. 1996), the
// cheap reject between the bounding-sphere broad phase and Newton. Boxes are
// the shape's OBB in its body frame: centre x, axes = columns of the rotation
// matrix R (body -> world), half extents e.
#include <sqdem/math/vec3.hpp>

namespace sqdem::contact {

struct Obb {
  Vec3 centre;
  Mat3 R;     // body -> world; column k is body axis k
  Vec3 half;  // half extents along the body axes
};

namespace detail {

// Is axis k (0..14) separating? Axes 0-2: A's faces, 3-5: B's faces,
// 6-14: cross(A_i, B_j) with i = (k-6)/3, j = (k-6)%3. C = R_A^T R_B and
// absC = |C| + eps (eps guards near-parallel edges, whose cross product
// vanishes), t = R_A^T (x_B - x_A).
KOKKOS_INLINE_FUNCTION bool obb_axis_separates(int k, const Vec3& ea, const Vec3& eb, const Mat3& C,
                                               const Mat3& absC, const Vec3& t) {
  if (k < 3) {
    const double rb = eb.x * absC(k, 0) + eb.y * absC(k, 1) + eb.z * absC(k, 2);
    return std::fabs(t[k]) > ea[k] + rb;
  }
  if (k < 6) {
    const int j = k - 3;
    const double ra = ea.x * absC(0, j) + ea.y * absC(1, j) + ea.z * absC(2, j);
    const double tj = t.x * C(0, j) + t.y * C(1, j) + t.z * C(2, j);
    return std::fabs(tj) > ra + eb[j];
  }
  const int i = (k - 6) / 3, j = (k - 6) % 3;
  const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
  const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
  const double ra = ea[i1] * absC(i2, j) + ea[i2] * absC(i1, j);
  const double rb = eb[j1] * absC(i, j2) + eb[j2] * absC(i, j1);
  const double tl = t[i2] * C(i1, j) - t[i1] * C(i2, j);
  return std::fabs(tl) > ra + rb;
}

// A lower bound of the gap between the boxes along separating axis k, per
// unit length of the axis: (|t . L| - r_A - r_B) / |L| with |L| = 1 for the
// face axes and |A_i x B_j| = sqrt(1 - C_ij^2) for the edge axes, rounded
// down (absC's eps already widens r_A, r_B; 1e-12 of the terms covers the
// round-off of t and C; |L| rounded up). 0 for edge axes within 1e-3 rad of
// parallel, whose length is mostly round-off.
KOKKOS_INLINE_FUNCTION double obb_axis_gap(int k, const Vec3& ea, const Vec3& eb, const Mat3& C,
                                           const Mat3& absC, const Vec3& t) {
  double proj = 0.0, reach = 0.0, length = 1.0;
  if (k < 3) {
    proj = std::fabs(t[k]);
    reach = ea[k] + eb.x * absC(k, 0) + eb.y * absC(k, 1) + eb.z * absC(k, 2);
  } else if (k < 6) {
    const int j = k - 3;
    proj = std::fabs(t.x * C(0, j) + t.y * C(1, j) + t.z * C(2, j));
    reach = ea.x * absC(0, j) + ea.y * absC(1, j) + ea.z * absC(2, j) + eb[j];
  } else {
    const int i = (k - 6) / 3, j = (k - 6) % 3;
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    proj = std::fabs(t[i2] * C(i1, j) - t[i1] * C(i2, j));
    reach = ea[i1] * absC(i2, j) + ea[i2] * absC(i1, j) + eb[j1] * absC(i, j2) + eb[j2] * absC(i, j1);
    const double length2 = 1.0 - C(i, j) * C(i, j);
    if (!(length2 > 1e-6)) return 0.0;
    length = std::sqrt(length2) * (1.0 + 1e-12) + 1e-15;
  }
  const double gap = proj - reach - 1e-12 * (proj + reach + std::fabs(t.x) + std::fabs(t.y) + std::fabs(t.z));
  return gap > 0.0 ? gap / length * (1.0 - 1e-12) : 0.0;
}

}  // namespace detail

// Returns the index (0..14) of an axis that separates the boxes, or -1 if they
// overlap. The search starts at `first_axis` (the axis that separated the pair
// last time, -1 if none): pairs that stay apart are rejected after one axis.
// `gap`, if given and an axis is found: detail::obb_axis_gap() of that axis
// (a lower bound of the gap between the boxes, hence the bodies, along it).
KOKKOS_INLINE_FUNCTION int obb_separating_axis(const Obb& A, const Obb& B, int first_axis = -1,
                                               double* gap = nullptr) {
  constexpr double kParallelEps = 1e-9;
  Mat3 C, absC;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      C(i, j) = A.R(0, i) * B.R(0, j) + A.R(1, i) * B.R(1, j) + A.R(2, i) * B.R(2, j);
      absC(i, j) = std::fabs(C(i, j)) + kParallelEps;
    }
  const Vec3 t = transpose_times(A.R, B.centre - A.centre);
  int found = -1;
  if (first_axis >= 0 && first_axis < 15 &&
      detail::obb_axis_separates(first_axis, A.half, B.half, C, absC, t)) {
    found = first_axis;
  } else {
    for (int k = 0; k < 15; ++k) {
      if (k == first_axis) continue;
      if (detail::obb_axis_separates(k, A.half, B.half, C, absC, t)) {
        found = k;
        break;
      }
    }
  }
  if (gap && found >= 0) *gap = detail::obb_axis_gap(found, A.half, B.half, C, absC, t);
  return found;
}

}  // namespace sqdem::contact
