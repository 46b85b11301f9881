#include "sqdem/drag/drag_law.hpp"

#include <cmath>

namespace sqdem {

DragLaw::~DragLaw() = default;

std::optional<double> DragLaw::voidage_exponent(double) const { return std::nullopt; }

DragPoint DragLaw::evaluate(double reynolds, double sphericity, double crosswise_sphericity,
                            double voidage) const {
  // Unit gas properties and d_v: C_D is dimensionless, so any choice gives
  // the same answer; the speed follows from Re_p = eps rho d w / mu.
  auto run = [&](double eps) {
    const double rho = 1.0, mu = 1.0, d = 1.0;
    const double w = reynolds * mu / (eps * rho * d);
    Kokkos::View<double* [3]> rel("rel", 1);
    Kokkos::View<double*> e("eps", 1), dv("dv", 1), phi("phi", 1), phi_perp("phi_perp", 1), K("K", 1);
    auto h_rel = Kokkos::create_mirror_view(rel);
    h_rel(0, 0) = 0.0;
    h_rel(0, 1) = 0.0;
    h_rel(0, 2) = w;
    Kokkos::deep_copy(rel, h_rel);
    Kokkos::deep_copy(e, eps);
    Kokkos::deep_copy(dv, d);
    Kokkos::deep_copy(phi, sphericity);
    Kokkos::deep_copy(phi_perp, crosswise_sphericity);
    DragInput in{rel, e, dv, phi, phi_perp, rho, mu};
    compute(in, DragOutput{K, {}});
    auto h_K = Kokkos::create_mirror_view(K);
    Kokkos::deep_copy(h_K, K);
    const double area = 0.25 * M_PI * d * d;
    return 2.0 * h_K(0) / (rho * area * w);
  };
  DragPoint p;
  p.cd = run(voidage);
  p.cd0 = voidage == 1.0 ? p.cd : run(1.0);
  p.chi = voidage_exponent(reynolds);
  return p;
}

}  // namespace sqdem
