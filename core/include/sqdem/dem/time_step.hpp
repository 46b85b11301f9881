#pragma once
// The Rayleigh time of paper eq. 22:
//   dt_Ray = pi d_p / (2 (0.1631 nu + 0.8766)) * sqrt(2 rho (1 + nu) / Y)
// (note sqrt(2 rho (1 + nu) / Y) = sqrt(rho / G)). For a non-spherical
// particle d_p is taken as its smallest principal diameter 2 min(a, b, c):
// the Rayleigh wave crosses the thinnest dimension first, so this is the
// conservative choice (it equals d for spheres).
#include <algorithm>
#include <cmath>

#include "sqdem/geometry/superquadric.hpp"

namespace sqdem::dem {

inline double rayleigh_time(double diameter, double density, double young, double poisson) {
  return M_PI * diameter / (2.0 * (0.1631 * poisson + 0.8766)) *
         std::sqrt(2.0 * density * (1.0 + poisson) / young);
}

inline double rayleigh_diameter(const geometry::SuperQuadric& q) { return 2.0 * std::min({q.a, q.b, q.c}); }

}  // namespace sqdem::dem
