#include <sqdem/geometry/shape_validation.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sqdem::geometry {
namespace {

void check_semi_axis(const char* name, double v) {
  if (std::isfinite(v) && v > 0.0) return;
  std::ostringstream msg;
  msg << "super-quadric semi-axis " << name << " = " << v << " m: must be finite and > 0";
  throw std::invalid_argument(msg.str());
}

void check_blockiness(const char* name, double v) {
  if (std::isfinite(v) && v >= kMinBlockiness && v <= kMaxBlockiness) return;
  std::ostringstream msg;
  msg << "super-quadric blockiness " << name << " = " << v << ": must lie in [" << kMinBlockiness << ", "
      << kMaxBlockiness << "] (convex, smooth enough for Newton contact)";
  throw std::invalid_argument(msg.str());
}

// Largest over smallest semi-axis. A needle or a disc thinner than this is
// more likely a unit error than a particle, and its thin axis would set the
// DEM step (the Rayleigh time): a semi-axis of 1.5e-9 m beside 3e-3 m asked
// for 1.6e10 steps and ran for ever (deck_fuzz).
constexpr double kMaxAspectRatio = 100.0;

void check_aspect_ratio(const SuperQuadric& shape) {
  const double largest = std::fmax(shape.a, std::fmax(shape.b, shape.c));
  const double smallest = std::fmin(shape.a, std::fmin(shape.b, shape.c));
  if (largest <= kMaxAspectRatio * smallest) return;
  std::ostringstream msg;
  msg << "super-quadric semi-axes " << shape.a << ", " << shape.b << ", " << shape.c
      << " m: the largest is " << largest / smallest << " times the smallest, more than " << kMaxAspectRatio
      << " (check the units)";
  throw std::invalid_argument(msg.str());
}

}  // namespace

void validate_shape(const SuperQuadric& shape) {
  check_semi_axis("a", shape.a);
  check_semi_axis("b", shape.b);
  check_semi_axis("c", shape.c);
  check_aspect_ratio(shape);
  check_blockiness("n1", shape.n1);
  check_blockiness("n2", shape.n2);
}

}  // namespace sqdem::geometry
