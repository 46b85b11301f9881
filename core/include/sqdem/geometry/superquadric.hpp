#pragma once
// Super-quadric particle shape, paper eq. 4:
//   f(x,y,z) = (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 - 1 = 0
// Semi-axes a, b, c lie along body x, y, z; n1 is the z exponent, n2 the
// xy exponent (DESIGN.md conventions). Ellipsoid: n1 = n2 = 2; sphere: also
// a = b = c. Shapes with n1, n2 >= 2 are convex, which the contact
// detection assumes.
//
// This header also pulls in the per-shape kernel functions (all body frame,
// KOKKOS_INLINE_FUNCTION, no allocation, never throw):
//   inside_outside.hpp  f, its gradient and Hessian; the gauge G = (f+1)^(1/n1)
//   support.hpp         support function h(n), support point, parametric surface
//   bounds.hpp          bounding radius, oriented-bounding-box half extents
// Host-side validation and integral properties: shape_properties.hpp.
// The struct itself is plugin API (plugin/superquadric_shape.hpp); it comes
// first, so that the function headers, which include this file, see it.
#include <sqdem/plugin/superquadric_shape.hpp>
#include <sqdem/plugin/vec3.hpp>

#include <sqdem/geometry/bounds.hpp>
#include <sqdem/geometry/inside_outside.hpp>
#include <sqdem/geometry/support.hpp>
