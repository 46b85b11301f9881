#pragma once
// Helpers shared by shape-dependent drag correlations.
#include <Kokkos_Core.hpp>

namespace sqdem {

// Sphericity is at most 1; values within 1e-14 of 1 are rounding noise of
// the shape's area and volume and are returned as exactly 1, because
// correlations with (-log10 phi)^p terms (Hoelzer-Sommerfeld p = 0.2,
// Ganser p = 0.5743) have an infinite slope there.
KOKKOS_INLINE_FUNCTION double sphericity_without_rounding_noise(double phi) {
  return phi > 1.0 - 1e-14 ? 1.0 : phi;
}

}  // namespace sqdem
