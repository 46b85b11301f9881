// Di Felice (1994), Int. J. Multiphase Flow 20:153, for spheres: the
// Dallavalle single-particle coefficient C_D0 = (0.63 + 4.8/sqrt(Re))^2
// times eps_g^(1-chi) (paper eqs. 13-15). Shape factors are ignored.
#include <cmath>

#include "sqdem/drag/di_felice_law.hpp"
#include "sqdem/registry.hpp"

namespace {

struct DallavalleCd0 {
  KOKKOS_INLINE_FUNCTION double cd0_times_re(double re, double, double) const {
    const double s = 0.63 * std::sqrt(re) + 4.8;  // (0.63 + 4.8/sqrt(Re))^2 Re
    return s * s;
  }
};

class DiFeliceDrag : public sqdem::DiFeliceDragLaw<DallavalleCd0> {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("di-felice",
                    "Di Felice (1994) drag for spheres: Dallavalle C_D0 times the voidage function "
                    "eps_g^(1-chi); particle shape is ignored");
    sqdem::add_voidage_function_keys(s);
    return s;
  }
  explicit DiFeliceDrag(const sqdem::Params& p) : DiFeliceDragLaw(DallavalleCd0{}, p) {}
};

}  // namespace

SQDEM_PLUGIN(drag, "di-felice", DiFeliceDrag)
