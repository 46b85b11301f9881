#pragma once
// Random pair configurations for the contact tests and the benchmark: shapes
// of a family scaled to volume-equivalent diameter d_v = 1, random
// orientations, and B placed so that its support point along -u sits at
// A's support point along u shifted by -width u. Then u is a common normal
// of the two surfaces with width exactly `width` along it: positive, a
// local minimum of the width (the penetration depth, for widths well below
// the radii of curvature); negative, u separates the bodies (an exact
// certificate of no contact).
#include <sqdem/contact/body.hpp>

#include <cmath>
#include <random>
#include <string>

namespace sqdem::contact::testing {

inline Quat random_rotation(std::mt19937_64& rng) {  // Shoemake 1992, uniform on SO(3)
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double u1 = U(rng), u2 = 2.0 * M_PI * U(rng), u3 = 2.0 * M_PI * U(rng);
  const double s1 = std::sqrt(1.0 - u1), s2 = std::sqrt(u1);
  return {s1 * std::sin(u2), s1 * std::cos(u2), s2 * std::sin(u3), s2 * std::cos(u3)};
}

inline Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  return normalized(Vec3{N(rng), N(rng), N(rng)});
}

// Semi-axes scaled so that the volume-equivalent diameter is 1 (volume of a
// super-quadric, Jaklic et al. 2000: V = 2abc e1 e2 B(e1/2+1, e1) B(e2/2, e2/2)).
inline geometry::SuperQuadric scaled_to_unit_dv(geometry::SuperQuadric q) {
  const double e1 = 2.0 / q.n1, e2 = 2.0 / q.n2;
  auto beta = [](double p, double r) {
    return std::exp(std::lgamma(p) + std::lgamma(r) - std::lgamma(p + r));
  };
  const double v = 2.0 * q.a * q.b * q.c * e1 * e2 * beta(0.5 * e1 + 1.0, e1) * beta(0.5 * e2, 0.5 * e2);
  const double s = std::cbrt((M_PI / 6.0) / v);
  q.a *= s;
  q.b *= s;
  q.c *= s;
  return q;
}

struct Family {
  std::string name;
  double aspect = 1.0;  // ellipsoids: c / a with a = b; <= 0: random super-quadric
  bool superquadric = false;
  double exponent = 2.0;  // not random: n1 = n2 = exponent (2: ellipsoid)
};

// The families the warm-start and separation-certificate tests sweep.
inline const std::vector<Family>& warm_path_families() {
  static const std::vector<Family> f = {{"ellipsoid AR 0.5", 0.5, false},
                                        {"ellipsoid AR 2", 2.0, false},
                                        {"ellipsoid AR 3", 3.0, false},
                                        {"super-quadric n=4 AR 2", 2.0, false, 4.0},
                                        {"super-quadric n=8 AR 1", 1.0, false, 8.0},
                                        {"super-quadric n=8 AR 2", 2.0, false, 8.0},
                                        {"super-quadric n<=8 AR<=4", 0.0, true}};
  return f;
}

inline geometry::SuperQuadric draw_shape(const Family& f, std::mt19937_64& rng) {
  geometry::SuperQuadric q;
  if (!f.superquadric) {
    q.a = q.b = 1.0;
    q.c = f.aspect;
    q.n1 = q.n2 = f.exponent;
  } else {  // n1, n2 in [2, 8], axes with aspect ratios up to 4
    std::uniform_real_distribution<double> N(2.0, 8.0), A(1.0, 4.0);
    q.n1 = N(rng);
    q.n2 = N(rng);
    q.a = 1.0;
    q.b = A(rng);
    q.c = A(rng);
  }
  return scaled_to_unit_dv(q);
}

inline void place_pair(PosedShape& A, PosedShape& B, const Vec3& u, double width) {
  const Vec3 b_rel = B.support_point(-u) - B.x;
  B.x = A.support_point(u) - width * u - b_rel;
}

inline void draw_pair(const Family& f, double width, std::mt19937_64& rng, PosedShape& A, PosedShape& B) {
  std::uniform_real_distribution<double> P(-1.0, 1.0);
  A = make_posed(draw_shape(f, rng), Vec3{P(rng), P(rng), P(rng)}, rotation_matrix(random_rotation(rng)));
  B = make_posed(draw_shape(f, rng), Vec3{}, rotation_matrix(random_rotation(rng)));
  place_pair(A, B, random_unit(rng), width);
}

inline double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> U(std::log(lo), std::log(hi));
  return std::exp(U(rng));
}

}  // namespace sqdem::contact::testing
