#pragma once
// Properties of a material pair, from two ContactMaterial records (a wall is
// a material too).
//
// Elastic constants follow contact mechanics (Johnson 1985, Contact Mechanics,
// eq. 4.22 and sec. 7.2; Mindlin 1949):
//   Y* = 1 / ((1 - nu_a^2)/Y_a + (1 - nu_b^2)/Y_b)
//   G* = 1 / ((2 - nu_a)/G_a + (2 - nu_b)/G_b),   G = Y / (2 (1 + nu))
// so that for one material k_t/k_n = 8 G*/(2 Y*) = 2 (1 - nu)/(2 - nu), the
// Mindlin ratio. A rigid wall is a very large Y (e.g. 1e20 Pa): its terms vanish.
//
// Restitution e, friction mu and rolling friction mu_r are pair properties
// that a material table cannot know; the rule that combines them is a
// model parameter `pair_mixing`:
//   geometric (default): sqrt(x_a x_b), the LAMMPS `pair granular` mixing;
//                        a perfectly plastic (e = 0) or frictionless partner
//                        makes the pair so, as it should;
//   mean:                (x_a + x_b)/2;
//   min:                 min(x_a, x_b), YADE's rule for friction (the weaker
//                        or lossier surface governs).
// Every rule returns x for two equal materials.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqdem/plugin/contact_law.hpp"

namespace sqdem::contact_laws {

// A host-side problem with the material table or a contact batch.
struct ContactLawError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class PairMixing { Geometric, Mean, Min };

inline PairMixing pair_mixing_from_string(const std::string& name) {
  if (name == "geometric") return PairMixing::Geometric;
  if (name == "mean") return PairMixing::Mean;
  if (name == "min") return PairMixing::Min;
  throw ContactLawError("unknown pair_mixing '" + name + "' (geometric, mean, min)");
}

inline double mix(PairMixing rule, double a, double b) {
  switch (rule) {
    case PairMixing::Geometric:
      return std::sqrt(a * b);
    case PairMixing::Mean:
      return 0.5 * (a + b);
    case PairMixing::Min:
      return a < b ? a : b;
  }
  return a;
}

// Trivially copyable pair constants read inside the kernels.
struct PairMaterial {
  double young_eff = 0.0;  // Y* [Pa]
  double shear_eff = 0.0;  // G* [Pa]
  double restitution = 1.0;
  double friction = 0.0;
  double rolling_friction = 0.0;
  double damping = 0.0;  // law-specific damping constant derived from e (see each law)
};

inline double shear_modulus(const ContactMaterial& m) { return m.young / (2.0 * (1.0 + m.poisson)); }

inline double effective_young(const ContactMaterial& a, const ContactMaterial& b) {
  return 1.0 / ((1.0 - a.poisson * a.poisson) / a.young + (1.0 - b.poisson * b.poisson) / b.young);
}

inline double effective_shear(const ContactMaterial& a, const ContactMaterial& b) {
  return 1.0 / ((2.0 - a.poisson) / shear_modulus(a) + (2.0 - b.poisson) / shear_modulus(b));
}

// Throws ContactLawError naming the material if a value is outside its physical range.
inline void check_material(const ContactMaterial& m, std::size_t index) {
  const auto fail = [&](const std::string& what) {
    throw ContactLawError("material " + std::to_string(index) + ": " + what);
  };
  if (!(m.young > 0.0) || !std::isfinite(m.young)) fail("Young's modulus must be > 0 and finite");
  if (!(m.poisson > -1.0 && m.poisson < 0.5)) fail("Poisson ratio must lie in (-1, 0.5)");
  if (!(m.restitution >= 0.0 && m.restitution <= 1.0)) fail("restitution must lie in [0, 1]");
  if (!(m.friction >= 0.0) || !std::isfinite(m.friction)) fail("friction must be >= 0");
  if (!(m.rolling_friction >= 0.0) || !std::isfinite(m.rolling_friction))
    fail("rolling_friction must be >= 0");
}

// Pair constants without the law-specific damping (filled by the law).
inline PairMaterial mix_pair(const ContactMaterial& a, const ContactMaterial& b, PairMixing rule) {
  PairMaterial p;
  p.young_eff = effective_young(a, b);
  p.shear_eff = effective_shear(a, b);
  p.restitution = mix(rule, a.restitution, b.restitution);
  p.friction = mix(rule, a.friction, b.friction);
  p.rolling_friction = mix(rule, a.rolling_friction, b.rolling_friction);
  return p;
}

}  // namespace sqdem::contact_laws
