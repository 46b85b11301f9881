// Hoelzer & Sommerfeld (2008), Powder Technol. 184:361, with the Di Felice
// (1994) voidage function: the paper's eqs. 13-16 (eq. 16's last term as
// corrected in DESIGN.md: 0.42 * 10^(0.4 (-log10 phi)^0.2) / phi_perp).
//   C_D0 = 8/(Re sqrt(phi_perp)) + 16/(Re sqrt(phi)) + 3/(sqrt(Re) phi^(3/4))
//          + 0.42 * 10^(0.4 (-log10 phi)^0.2) / phi_perp
// referred to pi d_v^2 / 4. Sphere (phi = phi_perp = 1): 24/Re + 3/sqrt(Re) + 0.42.
#include <cmath>

#include "sqdem/drag/di_felice_law.hpp"
#include "sqdem/drag/shape_factors.hpp"
#include "sqdem/registry.hpp"

namespace {

struct HolzerSommerfeldCd0 {
  KOKKOS_INLINE_FUNCTION double cd0_times_re(double re, double phi_in, double phi_perp) const {
    // (-log10 phi)^p has infinite slope at phi = 1: rounding noise in a
    // sphere's sphericity (1 - 5e-16) would move C_D by 0.06%, so phi within
    // a few ulps of 1 is taken as exactly 1.
    const double phi = sqdem::sphericity_without_rounding_noise(phi_in);
    const double newton = 0.42 * std::pow(10.0, 0.4 * std::pow(-std::log10(phi), 0.2)) / phi_perp;
    return 8.0 / std::sqrt(phi_perp) + 16.0 / std::sqrt(phi) + 3.0 * std::sqrt(re) / std::pow(phi, 0.75) +
           re * newton;
  }
};

class HolzerSommerfeldDrag : public sqdem::DiFeliceDragLaw<HolzerSommerfeldCd0> {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("holzer-sommerfeld",
                    "Hoelzer-Sommerfeld (2008) non-spherical drag with orientation through the crosswise "
                    "sphericity, times the Di Felice (1994) voidage function (paper eqs. 13-16)");
    sqdem::add_voidage_function_keys(s);
    return s;
  }
  explicit HolzerSommerfeldDrag(const sqdem::Params& p) : DiFeliceDragLaw(HolzerSommerfeldCd0{}, p) {}
};

}  // namespace

SQDEM_PLUGIN(drag, "holzer-sommerfeld", HolzerSommerfeldDrag)
