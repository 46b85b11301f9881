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

}  // namespace

void validate_shape(const SuperQuadric& shape) {
  check_semi_axis("a", shape.a);
  check_semi_axis("b", shape.b);
  check_semi_axis("c", shape.c);
  check_blockiness("n1", shape.n1);
  check_blockiness("n2", shape.n2);
}

}  // namespace sqdem::geometry
