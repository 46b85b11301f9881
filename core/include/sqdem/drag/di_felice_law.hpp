#pragma once
// A drag law of the Di Felice (1994) form, paper eqs. 13-15:
//   C_D = C_D0(Re_p, phi, phi_perp) * eps_g^(1 - chi),
//   chi = 3.7 - 0.65 exp(-(1.5 - log10 Re_p)^2 / 2)      (eq. 15, squared per DESIGN.md errata)
// Only the single-particle correlation differs between laws; it is a small
// copyable struct with
//   KOKKOS_INLINE_FUNCTION double cd0_times_re(double re, double phi, double phi_perp) const;
// (C_D0 * Re_p stays finite as Re_p -> 0, so the Stokes limit needs no special case).
#include <cmath>

#include "sqdem/drag/drag_law.hpp"

namespace sqdem {

KOKKOS_INLINE_FUNCTION double di_felice_exponent(double re) {
  // Re_p -> 0 gives chi -> 3.7; the floor only keeps log10 finite.
  const double log_re = std::log10(re > 1e-300 ? re : 1e-300);
  const double d = 1.5 - log_re;
  return 3.7 - 0.65 * std::exp(-0.5 * d * d);
}

template <class Correlation>
class DiFeliceDragLaw : public DragLaw {
 public:
  // `use_voidage_function = false` drops eps_g^(1-chi) (isolated particles).
  DiFeliceDragLaw(Correlation correlation, bool use_voidage_function)
      : correlation_(correlation), voidage_function_(use_voidage_function) {}

  void compute(const DragInput& in, const DragOutput& out) const override {
    const Correlation corr = correlation_;
    const bool voidage_function = voidage_function_;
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
          const double correction = voidage_function ? std::pow(e, 1.0 - di_felice_exponent(re)) : 1.0;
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
};

}  // namespace sqdem
