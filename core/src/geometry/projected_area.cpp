#include <sqdem/geometry/projected_area.hpp>
#include <sqdem/geometry/shape_properties.hpp>
#include <sqdem/geometry/shape_validation.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sqdem::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

// min_t G(y + t n) for y in the plane normal to the unit n: the gauge of the
// shadow at y. g(t) is convex and smooth (y + t n never meets the origin),
// so g'(t) = grad G . n is increasing; Newton on g' = 0, kept inside a
// bracket that bisection shrinks whenever Newton would leave it.
double shadow_gauge(const SuperQuadric& q, const Vec3& y, const Vec3& n, double bracket, double& t_warm) {
  double lo = -bracket, hi = bracket;
  double t = std::clamp(t_warm, lo, hi);
  double value = 0.0;
  for (int it = 0; it < 100; ++it) {
    const auto F = scaled_inside_outside_full(q, y + t * n);
    value = F.value + 1.0;
    const double d1 = dot(F.gradient, n);
    const double d2 = dot(n, F.hessian * n);
    if (d1 > 0.0) hi = t;
    if (d1 < 0.0) lo = t;
    if (d1 == 0.0) break;
    double next = d2 > 0.0 ? t - d1 / d2 : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = std::fabs(next - t);
    t = next;
    if (step <= 1e-14 * bracket || hi - lo <= 1e-14 * bracket) {
      value = gauge(q, y + t * n);
      break;
    }
  }
  t_warm = t;
  return value;
}

void check_direction(const Vec3& n) {
  if (std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z) && norm(n) > 0.0) return;
  std::ostringstream msg;
  msg << "projected-area direction (" << n.x << ", " << n.y << ", " << n.z
      << "): must be finite and non-zero";
  throw std::invalid_argument(msg.str());
}

}  // namespace

double projected_area_numeric(const SuperQuadric& q, const Vec3& direction, double rel_tol) {
  validate_shape(q);
  check_direction(direction);
  const Vec3 n = normalized(direction);
  // Orthonormal in-plane basis (e1, e2): e1 from the axis least aligned with n.
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const Vec3 helper = (ax <= ay && ax <= az) ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  const Vec3 e1 = normalized(cross(n, helper));
  const Vec3 e2 = cross(n, e1);
  // |t*| <= R / min(a,b,c): G(y + t n) >= |y + t n| / R while G(y) <= 1/min(a,b,c), |y| = 1.
  const double bracket = 2.0 * bounding_radius(q) / std::min({q.a, q.b, q.c}) + 1.0;
  double t_warm = 0.0;
  auto r2 = [&](double phi) {
    const double g = shadow_gauge(q, std::cos(phi) * e1 + std::sin(phi) * e2, n, bracket, t_warm);
    return 1.0 / (g * g);
  };
  // Central symmetry: A = int_0^pi r(phi)^2 dphi. Periodic trapezoid, doubled.
  int count = 16;
  double sum = 0.0;
  for (int k = 0; k < count; ++k) sum += r2(kPi * k / count);
  double area = kPi / count * sum;
  for (; count < (1 << 16); count *= 2) {
    for (int k = 1; k < 2 * count; k += 2) sum += r2(kPi * k / (2 * count));
    const double next = kPi / (2 * count) * sum;
    const double change = std::fabs(next - area);
    area = next;
    if (change <= rel_tol * area && count >= 32) break;
  }
  return area;
}

double projected_area(const SuperQuadric& q, const Vec3& n) {
  if (q.n1 == 2.0 && q.n2 == 2.0) {
    validate_shape(q);
    check_direction(n);
    return ellipsoid_projected_area(q, n);
  }
  return projected_area_numeric(q, n);
}

double crosswise_sphericity(const SuperQuadric& q, const Vec3& n) {
  const double dv = volume_equivalent_diameter(superquadric_volume(q));
  return 0.25 * kPi * dv * dv / projected_area(q, n);
}

ProjectedAreaTable make_projected_area_table(const SuperQuadric& q, int n_theta, int n_phi) {
  validate_shape(q);
  ProjectedAreaTable table;
  table.shape = q;
  table.closed_form = q.n1 == 2.0 && q.n2 == 2.0;
  if (table.closed_form) return table;
  if (n_theta < 3 || n_phi < 3) {
    std::ostringstream msg;
    msg << "projected-area table size " << n_theta << " x " << n_phi << ": need at least 3 x 3 nodes";
    throw std::invalid_argument(msg.str());
  }
  table.n_theta = n_theta;
  table.n_phi = n_phi;
  table.d_theta = 1.0 / (n_theta - 1);
  table.d_phi = 1.0 / (n_phi - 1);
  table.values = Kokkos::View<double**, Kokkos::HostSpace>("projected_area_table", n_theta, n_phi);
  auto direction = [](double s_theta, double s_phi) {
    const double theta = ProjectedAreaTable::s_to_angle(s_theta), phi = ProjectedAreaTable::s_to_angle(s_phi);
    return Vec3{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
  };
  // The node values need only ~1e-9: far below the interpolation error.
  constexpr double kNodeTol = 1e-9;
  for (int i = 0; i < n_theta; ++i) {
    // theta = 0 is the pole: one value for every phi.
    const double pole = i == 0 ? projected_area_numeric(q, {0, 0, 1}, kNodeTol) : 0.0;
    for (int j = 0; j < n_phi; ++j)
      table.values(i, j) =
          i == 0 ? pole : projected_area_numeric(q, direction(i * table.d_theta, j * table.d_phi), kNodeTol);
  }
  // Interpolation error at the cell centres, where it peaks.
  for (int i = 0; i + 1 < n_theta; ++i) {
    for (int j = 0; j + 1 < n_phi; ++j) {
      const Vec3 n = direction((i + 0.5) * table.d_theta, (j + 0.5) * table.d_phi);
      const double exact = projected_area_numeric(q, n, kNodeTol);
      table.max_relative_error = std::max(table.max_relative_error, std::fabs(table(n) - exact) / exact);
    }
  }
  return table;
}

}  // namespace sqdem::geometry
