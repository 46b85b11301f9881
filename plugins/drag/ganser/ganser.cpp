// Ganser (1993), Powder Technol. 77:143, isometric form, with the Di Felice
// (1994) voidage function:
//   C_D0 = 24/(Re K1) [1 + 0.1118 (Re K1 K2)^0.6567] + 0.4305 K2 / (1 + 3305/(Re K1 K2))
//   K1 = [d_n/(3 d_v) + 2/(3 sqrt(phi))]^-1   (Stokes shape factor, wall term omitted)
//   K2 = 10^(1.8148 (-log10 phi)^0.5743)       (Newton shape factor)
// d_n is the projected-area-equivalent diameter normal to the flow, so
// d_n/d_v = 1/sqrt(phi_perp) carries the orientation. Re and C_D refer to d_v.
#include <cmath>

#include "sqdem/drag/di_felice_law.hpp"
#include "sqdem/drag/shape_factors.hpp"
#include "sqdem/registry.hpp"

namespace {

struct GanserCd0 {
  KOKKOS_INLINE_FUNCTION double cd0_times_re(double re, double phi_in, double phi_perp) const {
    // (-log10 phi)^p has infinite slope at phi = 1: rounding noise in a
    // sphere's sphericity (1 - 5e-16) would move C_D by 0.06%, so phi within
    // a few ulps of 1 is taken as exactly 1.
    const double phi = sqdem::sphericity_without_rounding_noise(phi_in);
    const double k1 = 1.0 / (1.0 / (3.0 * std::sqrt(phi_perp)) + 2.0 / (3.0 * std::sqrt(phi)));
    const double k2 = std::pow(10.0, 1.8148 * std::pow(-std::log10(phi), 0.5743));
    const double x = re * k1 * k2;
    return 24.0 / k1 * (1.0 + 0.1118 * std::pow(x, 0.6567)) + 0.4305 * k2 * re * x / (x + 3305.0);
  }
};

class GanserDrag : public sqdem::DiFeliceDragLaw<GanserCd0> {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("ganser",
                    "Ganser (1993) drag of isometric non-spherical particles, orientation through the "
                    "crosswise sphericity, times the Di Felice (1994) voidage function");
    sqdem::add_voidage_function_keys(s);
    return s;
  }
  explicit GanserDrag(const sqdem::Params& p) : DiFeliceDragLaw(GanserCd0{}, p) {}
};

}  // namespace

SQDEM_PLUGIN(drag, "ganser", GanserDrag)
