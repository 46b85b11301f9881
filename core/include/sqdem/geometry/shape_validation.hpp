#pragma once
// Host-side check of user-supplied shape parameters (kernels assume valid
// shapes and never check).
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

// Throws std::invalid_argument naming the bad quantity and its value unless
// a, b, c are finite and > 0 and kMinBlockiness <= n1, n2 <= kMaxBlockiness.
void validate_shape(const SuperQuadric& shape);

}  // namespace sqdem::geometry
