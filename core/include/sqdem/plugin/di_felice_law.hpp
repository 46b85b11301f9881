#pragma once
// A drag law of the Di Felice (1994) form, paper eqs. 13-15:
//   C_D = C_D0(Re_p, phi, phi_perp) * eps_g^(m - chi),
// with m = 1 as the paper's eq. 14 prints it (the default) or m = 2 as
// Di Felice (1994) writes the force on the interstitial slip (a factor eps
// weaker: dense beds then come out ~0.8x Ergun instead of ~2.2x; see
// docs/coupling.md). Deck key `voidage_form: paper | di-felice-1994`.
//   chi = 3.7 - 0.65 exp(-(1.5 - log10 Re_p)^2 / 2)      (eq. 15, squared per DESIGN.md errata)
// Only the single-particle correlation differs between laws; it is a small
// copyable struct with
//   KOKKOS_INLINE_FUNCTION double cd0_times_re(double re, double phi, double phi_perp) const;
// (C_D0 * Re_p stays finite as Re_p -> 0, so the Stokes limit needs no special case).
#include <cmath>

#include "sqdem/plugin/drag_law.hpp"
#include "sqdem/plugin/params.hpp"
#include "sqdem/plugin/schema.hpp"

namespace sqdem {

KOKKOS_INLINE_FUNCTION double di_felice_exponent(double re) {
  // Re_p -> 0 gives chi -> 3.7; the floor only keeps log10 finite.
  const double log_re = std::log10(re > 1e-300 ? re : 1e-300);
  const double d = 1.5 - log_re;
  return 3.7 - 0.65 * std::exp(-0.5 * d * d);
}

// The voidage-function keys every Di Felice-form law offers.
inline void add_voidage_function_keys(Schema& s) {
  s.boolean("voidage_function", true,
            "multiply C_D0 by the Di Felice voidage function eps_g^(m-chi) (eq. 14-15)");
  s.choice("voidage_form", "paper", {"paper", "di-felice-1994"},
           "paper: m = 1 (eq. 14 as printed); di-felice-1994: m = 2 (the original, a factor eps weaker)");
}
inline double voidage_exponent_offset(const Params& p) {
  return p.string("voidage_form") == "paper" ? 1.0 : 2.0;
}

template <class Correlation>
class DiFeliceDragLaw : public DragLaw {
 public:
  // `use_voidage_function = false` drops eps_g^(m-chi) (isolated particles);
  // m = exponent_offset (1: the paper's eq. 14, 2: Di Felice 1994).
  DiFeliceDragLaw(Correlation correlation, bool use_voidage_function, double exponent_offset = 1.0)
      : correlation_(correlation), voidage_function_(use_voidage_function), offset_(exponent_offset) {}
  DiFeliceDragLaw(Correlation correlation, const Params& p)
      : DiFeliceDragLaw(correlation, p.boolean("voidage_function"), voidage_exponent_offset(p)) {}

  void compute(const DragInput& in, const DragOutput& out) const override {
    const Correlation corr = correlation_;
    const bool voidage_function = voidage_function_;
    const double offset = offset_;
    const double rho = in.gas_density, mu = in.gas_viscosity;
    const auto rel = in.relative_velocity;
    const auto eps = in.voidage;
    const auto dv = in.dv;
    const auto phi = in.sphericity;
    const auto phi_perp = in.crosswise_sphericity;
    const DragOutput result = out;
    const bool write_force = out.force.extent(0) == out.coefficient.extent(0);
    Kokkos::parallel_for(
        "sqdem::DiFeliceDragLaw", Kokkos::RangePolicy<>(0, out.coefficient.extent(0)),
        KOKKOS_LAMBDA(const int i) {
          const double w = relative_speed(rel, i);
          const double e = eps(i);
          const double d = dv(i);
          const double re = e * rho * d * w / mu;
          const double correction = voidage_function ? std::pow(e, offset - di_felice_exponent(re)) : 1.0;
          // K = 1/2 rho A_V C_D w with C_D w = (C_D0 Re) mu / (eps rho d) * correction.
          const double area = 0.25 * M_PI * d * d;
          const double k =
              0.5 * area * corr.cd0_times_re(re, phi(i), phi_perp(i)) * mu / (e * d) * correction;
          store_drag(result, write_force, rel, i, k);
        });
  }

  std::optional<double> voidage_exponent(double reynolds) const override {
    if (!voidage_function_) return std::nullopt;
    return di_felice_exponent(reynolds);
  }

 private:
  Correlation correlation_;
  bool voidage_function_;
  double offset_;
};

}  // namespace sqdem
