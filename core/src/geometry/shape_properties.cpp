#include <sqdem/geometry/shape_properties.hpp>
#include <sqdem/geometry/shape_validation.hpp>

#include <algorithm>
#include <cmath>
#include <sqdem/geometry/elliptic_integrals.hpp>
#include <sstream>
#include <stdexcept>

#include "tanh_sinh.hpp"

namespace sqdem::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

double beta(double x, double y) { return std::exp(std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y)); }

// Area of the spheroid with equatorial radius r and polar semi-axis p.
double spheroid_area(double r, double p) {
  if (r == p) return 4.0 * kPi * r * r;
  if (p > r) {  // prolate: 2 pi r^2 (1 + p/(r e) asin e), e^2 = 1 - r^2/p^2
    const double e = std::sqrt(1.0 - (r / p) * (r / p));
    return 2.0 * kPi * r * r * (1.0 + p / (r * e) * std::asin(e));
  }
  // oblate: 2 pi r^2 (1 + (1 - e^2)/e atanh e), e^2 = 1 - p^2/r^2
  const double e = std::sqrt(1.0 - (p / r) * (p / r));
  return 2.0 * kPi * r * r * (1.0 + (1.0 - e * e) / e * std::atanh(e));
}

// |r_eta x r_omega| of the signed-power parametrisation in the first octant,
// written with C = cos eta, S = sin eta, cw = cos omega, sw = sin omega:
//   e1 e2 C^e1 hypot( c S^(e1-1) C hypot(b sw^(e2-1) cw, a cw^(e2-1) sw),
//                     a b C^(e1-1) S (cw sw)^(e2-1) )
// Unsquared factors keep the endpoint singularities S^(e1-1) etc. finite.
double area_element(const SuperQuadric& q, double e1, double e2, double C, double S, double cw, double sw) {
  const double t1 = q.c * std::pow(S, e1 - 1.0) * C *
                    std::hypot(q.b * std::pow(sw, e2 - 1.0) * cw, q.a * std::pow(cw, e2 - 1.0) * sw);
  const double t2 = q.a * q.b * std::pow(C, e1 - 1.0) * S * std::pow(cw * sw, e2 - 1.0);
  return e1 * e2 * std::pow(C, e1) * std::hypot(t1, t2);
}

void check_density(double density) {
  if (std::isfinite(density) && density > 0.0) return;
  std::ostringstream msg;
  msg << "density = " << density << " kg/m^3: must be finite and > 0";
  throw std::invalid_argument(msg.str());
}

}  // namespace

double superquadric_volume(const SuperQuadric& q) {
  const double e1 = 2.0 / q.n1, e2 = 2.0 / q.n2;
  return 2.0 * q.a * q.b * q.c * e1 * e2 * beta(0.5 * e1 + 1.0, e1) * beta(0.5 * e2, 0.5 * e2);
}

Vec3 superquadric_second_moments(const SuperQuadric& q) {
  const double e1 = 2.0 / q.n1, e2 = 2.0 / q.n2;
  const double abc = q.a * q.b * q.c;
  const double xy = 0.5 * abc * e1 * e2 * beta(1.5 * e2, 0.5 * e2) * beta(0.5 * e1, 2.0 * e1 + 1.0);
  const double zz =
      2.0 * abc * e1 * e2 * q.c * q.c * beta(0.5 * e2, 0.5 * e2 + 1.0) * beta(1.5 * e1, e1 + 1.0);
  return {xy * q.a * q.a, xy * q.b * q.b, zz};
}

double ellipsoid_surface_area(double a, double b, double c) {
  if (a == b) return spheroid_area(a, c);
  if (b == c) return spheroid_area(b, a);
  if (a == c) return spheroid_area(a, b);
  return 4.0 * kPi * a * b * c * carlson_rg(1.0 / (a * a), 1.0 / (b * b), 1.0 / (c * c));
}

double superquadric_surface_area(const SuperQuadric& q, double rel_tol) {
  if (q.n1 == 2.0 && q.n2 == 2.0) return ellipsoid_surface_area(q.a, q.b, q.c);
  const double e1 = 2.0 / q.n1, e2 = 2.0 / q.n2;
  constexpr double kHalfPi = 0.5 * kPi;
  // Outer integral over eta in [0, pi/2], inner over omega in [0, pi/2];
  // the inner tolerance is tighter so that its noise does not stall the outer.
  auto outer = [&](double eta_l, double eta_r) {
    const double S = std::sin(eta_l), C = std::sin(eta_r);
    auto inner = [&](double om_l, double om_r) {
      return area_element(q, e1, e2, C, S, std::sin(om_r), std::sin(om_l));
    };
    return detail::tanh_sinh(inner, kHalfPi, 0.1 * rel_tol).value;
  };
  return 8.0 * detail::tanh_sinh(outer, kHalfPi, rel_tol).value;
}

double volume_equivalent_diameter(double volume) { return std::cbrt(6.0 * volume / kPi); }

ShapeProperties compute_shape_properties(const SuperQuadric& shape, double density) {
  validate_shape(shape);
  check_density(density);
  ShapeProperties p;
  p.shape = shape;
  p.density = density;
  p.volume = superquadric_volume(shape);
  p.mass = density * p.volume;
  const Vec3 m2 = superquadric_second_moments(shape);
  p.inertia = {density * (m2.y + m2.z), density * (m2.x + m2.z), density * (m2.x + m2.y)};
  p.surface_area = superquadric_surface_area(shape);
  p.dv = volume_equivalent_diameter(p.volume);
  p.sphericity = kPi * p.dv * p.dv / p.surface_area;
  p.bounding_radius = bounding_radius(shape);
  p.obb_half_extents = obb_half_extents(shape);
  return p;
}

}  // namespace sqdem::geometry
