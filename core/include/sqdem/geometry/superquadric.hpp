#pragma once
// Super-quadric particle shape, paper eq. 4:
//   f(x,y,z) = (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 - 1 = 0
// Semi-axes a, b, c lie along body x, y, z; n1 is the z exponent, n2 the
// xy exponent (DESIGN.md conventions). Ellipsoid: n1 = n2 = 2; sphere: also
// a = b = c. Shapes with n1, n2 >= 2 are convex, which the contact
// detection assumes.
#include <sqdem/math/vec3.hpp>

namespace sqdem::geometry {

enum class ShapeKind : int { Sphere = 0, Ellipsoid = 1, SuperQuadric = 2 };

struct SuperQuadric {
  double a = 1.0, b = 1.0, c = 1.0;  // semi-axes [m]
  double n1 = 2.0, n2 = 2.0;          // blockiness exponents [-]

  // The fastest code path this shape may take.
  KOKKOS_INLINE_FUNCTION ShapeKind kind() const {
    if (n1 == 2.0 && n2 == 2.0) return (a == b && b == c) ? ShapeKind::Sphere : ShapeKind::Ellipsoid;
    return ShapeKind::SuperQuadric;
  }
};

}  // namespace sqdem::geometry
