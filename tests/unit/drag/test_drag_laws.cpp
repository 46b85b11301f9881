// Drag laws against their published formulas. Reference values were computed
// independently (Python, double precision) from the formulas as printed in:
//  Hoelzer & Sommerfeld, Powder Technol. 184 (2008) 361, eq. (paper eq. 16 with the DESIGN.md erratum);
//  Ganser, Powder Technol. 77 (1993) 143, eqs. 16-18 (isometric, no wall term);
//  Di Felice, Int. J. Multiphase Flow 20 (1994) 153 (Dallavalle C_D0 and chi, eq. 15 squared);
//  Gidaspow, Multiphase Flow and Fluidization (1994) (Ergun below eps 0.8, Wen-Yu above).
// Tolerance 1e-12 relative: the same double-precision formulas, only
// evaluation order differs.
#include <gtest/gtest.h>

#include <cmath>

#include "sqdem/deck.hpp"
#include "sqdem/drag/drag_law.hpp"
#include "sqdem/registry.hpp"

namespace {

std::unique_ptr<sqdem::DragLaw> make(const std::string& name, const std::string& extra = "") {
  sqdem::Schema wrapper("test", "test");
  wrapper.model("drag", "drag", std::nullopt, "law").is_required();
  const auto deck = sqdem::Deck::load_string("drag: {model: " + name + extra + "}", "test.yaml", wrapper,
                                             sqdem::Registry::global());
  return sqdem::Registry::global().create<sqdem::DragLaw>("drag", deck.root().section("drag"));
}

constexpr double kRel = 1e-12;

TEST(DragLaws, StokesLimitOfSphere) {
  // C_D Re -> 24 as Re -> 0 for a sphere (Stokes 1851); Dallavalle's
  // correlation tends to 4.8^2 = 23.04 instead, as published.
  const double re = 1e-8;
  for (const char* name : {"holzer-sommerfeld", "ganser", "gidaspow"})
    EXPECT_NEAR(make(name)->evaluate(re, 1.0, 1.0, 1.0).cd0 * re, 24.0, 24.0 * 1e-3) << name;
  EXPECT_NEAR(make("di-felice")->evaluate(re, 1.0, 1.0, 1.0).cd0 * re, 23.04, 23.04 * 1e-3);
}

TEST(DragLaws, HolzerSommerfeldHandValues) {
  auto law = make("holzer-sommerfeld");
  EXPECT_NEAR(law->evaluate(1.0, 1.0, 1.0, 1.0).cd0, 27.42, 27.42 * kRel);
  EXPECT_NEAR(law->evaluate(100.0, 0.8, 0.7, 1.0).cd0, 1.6981005125103081, 1.7 * kRel);
  EXPECT_NEAR(law->evaluate(1000.0, 0.6, 1.2, 1.0).cd0, 0.8590340692495051, kRel);
  EXPECT_NEAR(law->evaluate(0.5, 0.9, 0.85, 1.0).cd0, 56.48912888187333, 56.5 * kRel);
}

TEST(DragLaws, SphericityRoundingNoiseDoesNotMoveCd) {
  // A sphere's computed sphericity may be 1 - 5e-16; (-log10 phi)^0.2 would
  // turn that into a 0.06% change of C_D at Re 1e4. Noise below 1e-14 is ignored.
  for (const char* name : {"holzer-sommerfeld", "ganser"}) {
    auto law = make(name);
    EXPECT_DOUBLE_EQ(law->evaluate(1e4, 1.0 - 5e-16, 1.0, 1.0).cd0, law->evaluate(1e4, 1.0, 1.0, 1.0).cd0)
        << name;
  }
}

TEST(DragLaws, GanserHandValues) {
  auto law = make("ganser");
  EXPECT_NEAR(law->evaluate(100.0, 1.0, 1.0, 1.0).cd0, 0.8047880466224161, kRel);
  EXPECT_NEAR(law->evaluate(100.0, 0.8, 0.7, 1.0).cd0, 1.5543935657263075, 1.6 * kRel);
  EXPECT_NEAR(law->evaluate(1000.0, 0.6, 1.2, 1.0).cd0, 2.371302816558546, 2.4 * kRel);
  EXPECT_NEAR(law->evaluate(0.5, 0.9, 0.85, 1.0).cd0, 56.63198609847402, 56.7 * kRel);
}

TEST(DragLaws, DiFeliceDallavalleAndExponent) {
  auto law = make("di-felice");
  EXPECT_NEAR(law->evaluate(1.0, 1.0, 1.0, 1.0).cd0, 29.4849, 29.5 * kRel);
  EXPECT_NEAR(law->evaluate(100.0, 1.0, 1.0, 1.0).cd0, 1.2321, 1.3 * kRel);
  // chi's minimum 3.7 - 0.65 = 3.05 sits at log10 Re = 1.5; symmetric in log Re.
  EXPECT_NEAR(*law->evaluate(std::pow(10.0, 1.5), 1.0, 1.0, 1.0).chi, 3.05, 1e-12);
  EXPECT_NEAR(*law->evaluate(1.0, 1.0, 1.0, 1.0).chi, 3.488975896217073, 1e-12);
  EXPECT_NEAR(*law->evaluate(1000.0, 1.0, 1.0, 1.0).chi, 3.488975896217073, 1e-12);
}

TEST(DragLaws, VoidageFunctionIsEpsToOneMinusChi) {
  // Paper eq. 14: C_D = C_D0 eps^(1-chi) at the same Re_p.
  for (const char* name : {"holzer-sommerfeld", "ganser", "di-felice"}) {
    auto law = make(name);
    for (double re : {0.1, 10.0, 500.0})
      for (double eps : {0.4, 0.7, 0.95}) {
        const auto p = law->evaluate(re, 0.8, 0.9, eps);
        ASSERT_TRUE(p.chi.has_value());
        EXPECT_NEAR(p.cd / p.cd0, std::pow(eps, 1.0 - *p.chi), 1e-12 * p.cd / p.cd0) << name;
      }
  }
  // Di Felice (1994) as originally written: eps^(2-chi), the paper's form times eps.
  for (const char* name : {"holzer-sommerfeld", "ganser", "di-felice"}) {
    auto original = make(name, ", voidage_form: di-felice-1994");
    for (double eps : {0.4, 0.7}) {
      const auto p = original->evaluate(10.0, 0.8, 0.9, eps);
      EXPECT_NEAR(p.cd / p.cd0, std::pow(eps, 2.0 - *p.chi), 1e-12 * p.cd / p.cd0) << name;
    }
  }
  auto isolated = make("holzer-sommerfeld", ", voidage_function: false");
  const auto p = isolated->evaluate(10.0, 0.8, 0.9, 0.5);
  EXPECT_FALSE(p.chi.has_value());
  EXPECT_DOUBLE_EQ(p.cd, p.cd0);
}

TEST(DragLaws, GidaspowBranchesAndPublishedSwitch) {
  auto law = make("gidaspow");
  // Ergun branch, Wen-Yu branch and Newton regime (Re >= 1000, C_D = 0.44).
  EXPECT_NEAR(law->evaluate(10.0, 1.0, 1.0, 0.5).cd, 12.333333333333332, 12.4 * kRel);
  EXPECT_NEAR(law->evaluate(10.0, 1.0, 1.0, 0.9).cd, 4.939232749281975, 5.0 * kRel);
  EXPECT_NEAR(law->evaluate(2000.0, 1.0, 1.0, 0.95).cd, 0.47886018365998495, kRel);
  // As published the switch is a step: just below 0.8 Ergun (6.33353), at 0.8 Wen-Yu (5.99876).
  EXPECT_NEAR(law->evaluate(10.0, 1.0, 1.0, 0.79999).cd, 6.333533333333333, 6.4 * kRel);
  EXPECT_NEAR(law->evaluate(10.0, 1.0, 1.0, 0.8).cd, 5.998755398094949, 6.0 * kRel);
  EXPECT_FALSE(law->evaluate(10.0, 1.0, 1.0, 0.5).chi.has_value());
  // d = phi d_v: Ergun with sphericity (Kunii & Levenspiel 1991, eq. 3.17),
  // C_D on pi d_v^2/4 = 4/3 (150 (1-eps) / (phi^2 Re) + 1.75 / phi) with Re on
  // d_v: 4/3 (11.71875 + 2.1875) at phi 0.8, eps 0.5, Re 10. For a sphere it
  // is the default.
  auto sauter = make("gidaspow", ", diameter: surface-volume");
  EXPECT_NEAR(sauter->evaluate(10.0, 0.8, 0.7, 0.5).cd, 4.0 / 3.0 * (11.71875 + 2.1875), 18.6 * kRel);
  EXPECT_DOUBLE_EQ(sauter->evaluate(10.0, 1.0, 1.0, 0.5).cd, law->evaluate(10.0, 1.0, 1.0, 0.5).cd);
  // The Huilin-Gidaspow blend is continuous across the switch: the jump over
  // 2e-6 in eps is bounded by the blend's slope, far below the 5% step.
  auto smooth = make("gidaspow", ", switching: huilin");
  const double below = smooth->evaluate(10.0, 1.0, 1.0, 0.799999).cd;
  const double above = smooth->evaluate(10.0, 1.0, 1.0, 0.800001).cd;
  EXPECT_LT(std::abs(above - below) / below, 1e-3);
  // At the switch itself the blend is the mean of the two branches.
  // At the switch itself the blend weighs both branches equally: Ergun gives
  // 4/3 (150 (1-eps)/Re + 1.75) = 6.33333 at eps 0.8, Re 10.
  EXPECT_NEAR(smooth->evaluate(10.0, 1.0, 1.0, 0.8).cd, 0.5 * (19.0 / 3.0 + 5.998755398094949), 1e-9);
}

TEST(DragLaws, MonotonicTrends) {
  // Hoelzer-Sommerfeld C_D0 falls with Re over the whole sub-critical range.
  // Ganser's passes a minimum near Re 540 (phi = 0.8) and rises towards its
  // Newton value 0.4305 K2, as published, so its check stops at Re 300.
  for (const auto& [name, re_max] :
       {std::pair<const char*, double>{"holzer-sommerfeld", 1e4}, {"ganser", 300.0}}) {
    auto law = make(name);
    double previous = INFINITY;
    for (double re = 0.01; re < re_max; re *= 1.5) {
      const double cd0 = law->evaluate(re, 0.8, 0.8, 1.0).cd0;
      EXPECT_LT(cd0, previous) << name << " Re " << re;
      previous = cd0;
    }
  }
  // Less spherical -> more drag; more frontal area (smaller phi_perp) -> more
  // drag. Ganser's phi_perp enters only its Stokes factor K1, so at Re ~ 1000
  // the trend reverses (a known limit of that correlation); check it at Re <= 100.
  for (double re : {0.1, 10.0, 1000.0}) {
    auto hs = make("holzer-sommerfeld");
    EXPECT_GT(hs->evaluate(re, 0.6, 0.8, 1.0).cd0, hs->evaluate(re, 0.9, 0.8, 1.0).cd0);
    EXPECT_GT(hs->evaluate(re, 0.8, 0.6, 1.0).cd0, hs->evaluate(re, 0.8, 1.0, 1.0).cd0);
  }
  for (double re : {0.1, 10.0, 100.0}) {
    auto ganser = make("ganser");
    EXPECT_GT(ganser->evaluate(re, 0.6, 0.8, 1.0).cd0, ganser->evaluate(re, 0.9, 0.8, 1.0).cd0);
    EXPECT_GT(ganser->evaluate(re, 0.8, 0.6, 1.0).cd0, ganser->evaluate(re, 0.8, 1.0, 1.0).cd0);
  }
  // Denser suspension -> more drag per particle.
  for (const char* name : {"holzer-sommerfeld", "ganser", "di-felice", "gidaspow"}) {
    auto law = make(name);
    EXPECT_GT(law->evaluate(10.0, 1.0, 1.0, 0.5).cd, law->evaluate(10.0, 1.0, 1.0, 0.9).cd) << name;
  }
}

TEST(DragLaws, BatchKernelForceIsCoefficientTimesRelativeVelocity) {
  // f = K (u_g - v_p), and K = 1/2 rho A C_D |u-v| with C_D from evaluate().
  auto law = make("holzer-sommerfeld");
  const int n = 3;
  Kokkos::View<double*[3]> rel("rel", n), force("force", n);
  Kokkos::View<double*> eps("eps", n), dv("dv", n), phi("phi", n), phi_perp("phi_perp", n), K("K", n);
  auto h_rel = Kokkos::create_mirror_view(rel);
  auto h_eps = Kokkos::create_mirror_view(eps);
  for (int i = 0; i < n; ++i) {
    h_rel(i, 0) = 0.1 * (i + 1);
    h_rel(i, 1) = -0.2;
    h_rel(i, 2) = 0.5 * (i + 1);
    h_eps(i) = 0.5 + 0.2 * i;
  }
  Kokkos::deep_copy(rel, h_rel);
  Kokkos::deep_copy(eps, h_eps);
  Kokkos::deep_copy(dv, 4e-3);
  Kokkos::deep_copy(phi, 0.85);
  Kokkos::deep_copy(phi_perp, 0.9);
  const double rho = 1.205, mu = 1.8e-5;
  law->compute(sqdem::DragInput{rel, eps, dv, phi, phi_perp, rho, mu}, sqdem::DragOutput{K, force});
  auto h_K = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), K);
  auto h_f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), force);
  for (int i = 0; i < n; ++i) {
    const double w =
        std::sqrt(h_rel(i, 0) * h_rel(i, 0) + h_rel(i, 1) * h_rel(i, 1) + h_rel(i, 2) * h_rel(i, 2));
    const double re = h_eps(i) * rho * 4e-3 * w / mu;
    const double cd = law->evaluate(re, 0.85, 0.9, h_eps(i)).cd;
    const double expected_K = 0.5 * rho * M_PI * 4e-3 * 4e-3 / 4.0 * cd * w;
    EXPECT_NEAR(h_K(i), expected_K, 1e-12 * expected_K);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(h_f(i, c), h_K(i) * h_rel(i, c), 1e-15 + 1e-13 * std::abs(h_f(i, c)));
  }
}

}  // namespace
