#pragma once
// Super-quadric particle shape, paper eq. 4:
//   f(x,y,z) = (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 - 1 = 0
// Semi-axes a, b, c lie along body x, y, z; n1 is the z exponent, n2 the
// xy exponent. Ellipsoid: n1 = n2 = 2; sphere: also a = b = c. The shape
// kernels (support function, inside-outside function) are core internals
// (geometry/superquadric.hpp).
#include <Kokkos_Core.hpp>

namespace sqdem::geometry {

enum class ShapeKind : int { Sphere = 0, Ellipsoid = 1, SuperQuadric = 2 };

// Supported blockiness range. Below 2 the shape is not smooth-convex (the
// Hessian of f blows up on the axes); above 20 the edges are so sharp that
// Newton contact solves and the quadratures lose accuracy. validate_shape()
// enforces it.
inline constexpr double kMinBlockiness = 2.0;
inline constexpr double kMaxBlockiness = 20.0;

struct SuperQuadric {
  double a = 1.0, b = 1.0, c = 1.0;  // semi-axes [m]
  double n1 = 2.0, n2 = 2.0;         // blockiness exponents [-]

  // The fastest code path this shape may take.
  KOKKOS_INLINE_FUNCTION ShapeKind kind() const {
    if (n1 == 2.0 && n2 == 2.0) return (a == b && b == c) ? ShapeKind::Sphere : ShapeKind::Ellipsoid;
    return ShapeKind::SuperQuadric;
  }
};

}  // namespace sqdem::geometry
