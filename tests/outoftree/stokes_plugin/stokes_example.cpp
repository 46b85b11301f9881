// Stokes' law (C_D0 = 24/Re) with the Di Felice voidage function: the
// smallest complete drag plugin, written only against installed headers.
#include <sqdem/plugin/di_felice_law.hpp>
#include <sqdem/plugin/registration.hpp>

namespace {

struct StokesCd0 {
  KOKKOS_INLINE_FUNCTION double cd0_times_re(double, double, double) const { return 24.0; }
};

class StokesDrag : public sqdem::DiFeliceDragLaw<StokesCd0> {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("stokes-example", "Stokes drag C_D0 = 24/Re with the Di Felice voidage function");
    s.boolean("voidage_function", true, "multiply by eps_g^(1-chi)");
    return s;
  }
  explicit StokesDrag(const sqdem::Params& p) : DiFeliceDragLaw(StokesCd0{}, p.boolean("voidage_function")) {}
};

}  // namespace

SQDEM_PLUGIN(drag, "stokes-example", StokesDrag)
