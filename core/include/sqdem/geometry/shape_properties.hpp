#pragma once
// Integral properties of a super-quadric, computed once per shape on the
// host (body frame, SI units). Exponents e1 = 2/n1, e2 = 2/n2 below.
//
// Volume and second moments: closed forms of Jaklic, Leonardis & Solina,
// "Segmentation and Recovery of Superquadrics" (Kluwer 2000), sec. 2.3,
// with B the Euler beta function:
//   V       = 2 abc e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2)
//   int x^2 = 1/2 abc e1 e2 a^2 B(3e2/2, e2/2) B(e1/2, 2e1 + 1)   (y: b^2)
//   int z^2 = 2 abc e1 e2 c^2 B(e2/2, e2/2 + 1) B(3e1/2, e1 + 1)
//   I_xx = rho (int y^2 + int z^2), and cyclically.
// Surface area: sphere 4 pi r^2; spheroids by their elementary closed forms;
// triaxial ellipsoids 4 pi abc R_G(a^-2, b^-2, c^-2) (DLMF 19.33.1) with
// Carlson's R_G; general super-quadrics by nested tanh-sinh quadrature of
// |r_eta x r_omega| over one octant of the parametric surface (relative
// error below 1e-9, see superquadric_surface_area()).
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

struct ShapeProperties {
  SuperQuadric shape;
  double density = 1.0;          // [kg/m^3]
  double volume = 0.0;           // [m^3]
  double mass = 0.0;             // [kg]
  Vec3 inertia;                  // principal moments about body x, y, z [kg m^2]
  double surface_area = 0.0;     // [m^2]
  double dv = 0.0;               // volume-equivalent diameter (6V/pi)^(1/3) [m]
  double sphericity = 0.0;       // pi dv^2 / surface_area [-]
  double bounding_radius = 0.0;  // max |x| over the surface [m]
  Vec3 obb_half_extents;         // body-aligned box (a, b, c) [m]
};

// Validates the shape (validate_shape) and the density (finite, > 0), then
// computes every property. Throws std::invalid_argument on bad input.
ShapeProperties compute_shape_properties(const SuperQuadric& shape, double density = 1.0);

double superquadric_volume(const SuperQuadric& shape);
// Second moments of the unit-density body: (int x^2 dV, int y^2 dV, int z^2 dV) [m^5].
Vec3 superquadric_second_moments(const SuperQuadric& shape);
// Exact ellipsoid area (any semi-axes > 0, any order).
double ellipsoid_surface_area(double a, double b, double c);
// Area by the exact forms for n1 = n2 = 2, quadrature otherwise; rel_tol is
// the convergence target of the quadrature.
double superquadric_surface_area(const SuperQuadric& shape, double rel_tol = 1e-10);

// d_v = (6V/pi)^(1/3).
double volume_equivalent_diameter(double volume);

}  // namespace sqdem::geometry
