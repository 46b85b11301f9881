#pragma once
// The part every pairwise contact law shares (paper eqs. 7-9): material-pair
// table, clipped normal force, tangential spring with the Coulomb limit and
// rolling resistance. A law supplies only its normal model, a small copyable
// struct with
//   KOKKOS_INLINE_FUNCTION NormalResponse respond(const PairMaterial&, double overlap,
//                                                 double effective_radius, double effective_mass) const;
//   double damping_constant(double restitution) const;         // host, stored in PairMaterial::damping
//   double tangent_stiffness(const PairMaterial&, double effective_radius, double overlap) const;  // host
//
// Signs (ContactKinematics): n points from A to B, v_n = v_rel . n < 0 while
// the bodies approach. The normal force on B is
//   F_n = max(0, F_elastic(delta) - eta_n v_n) n,
// clipped at zero so that the dashpot never pulls the bodies together at the
// end of a contact. The lever-arm torques L x F (eq. 9) are applied by the
// core from force_on_b; the law adds only the rolling torque.
#include <Kokkos_Core.hpp>
#include <climits>
#include <string>
#include <vector>

#include "sqdem/contact_law.hpp"
#include "sqdem/contact_laws/material_pair.hpp"
#include "sqdem/contact_laws/rolling_resistance.hpp"
#include "sqdem/contact_laws/tangential_spring.hpp"

namespace sqdem::contact_laws {

struct NormalResponse {
  double elastic_force = 0.0;         // spring part of |F_n| [N]
  double normal_damping = 0.0;        // eta_n [N s/m]
  double tangential_stiffness = 0.0;  // k_t [N/m]
  double tangential_damping = 0.0;    // eta_t [N s/m]
};

struct PairContactResult {
  Vec3 force_on_b;            // [N]
  Vec3 rolling_torque_on_b;   // [N m]
  Vec3 spring;                // updated tangential history [m]
  double normal_force = 0.0;  // |F_n| after clipping [N]
  bool sliding = false;
};

// One contact, one step. A pair that no longer overlaps gets zero force and a
// reset spring, so a later contact of the same pair starts fresh.
template <class NormalModel>
KOKKOS_INLINE_FUNCTION PairContactResult evaluate_pair(const NormalModel& model, const PairMaterial& pair,
                                                       const ContactKinematics& c, const Vec3& spring,
                                                       double dt) {
  PairContactResult out;
  if (!(c.overlap > 0.0)) return out;
  const Vec3 n = c.normal;
  const double vn = dot(c.relative_velocity, n);
  const Vec3 vt = c.relative_velocity - vn * n;
  const NormalResponse r = model.respond(pair, c.overlap, c.effective_radius, c.effective_mass);
  const double fn_trial = r.elastic_force - r.normal_damping * vn;
  out.normal_force = fn_trial > 0.0 ? fn_trial : 0.0;

  const Vec3 xi = rotate_onto_tangent_plane(spring, n) + dt * vt;
  const TangentialForce ft = coulomb_limited_force(xi, vt, r.tangential_stiffness, r.tangential_damping,
                                                   pair.friction * out.normal_force);
  out.spring = ft.spring;
  out.sliding = ft.sliding;
  out.force_on_b = out.normal_force * n + ft.force;
  out.rolling_torque_on_b = constant_rolling_torque(c.relative_angular_velocity, pair.rolling_friction,
                                                    c.effective_radius, out.normal_force);
  return out;
}

// ContactLaw for a normal model: pair table on the device, one kernel per batch.
template <class NormalModel>
class PairContactLaw : public ContactLaw {
 public:
  PairContactLaw(NormalModel model, PairMixing mixing) : model_(model), mixing_(mixing) {}

  void set_materials(const std::vector<ContactMaterial>& materials) override {
    const std::size_t n = materials.size();
    if (n == 0) throw ContactLawError("contact law: empty material table");
    for (std::size_t i = 0; i < n; ++i) check_material(materials[i], i);
    pairs_ = Kokkos::View<PairMaterial**>("sqdem::contact_laws::pairs", n, n);
    host_pairs_ = Kokkos::create_mirror_view(pairs_);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        PairMaterial p = mix_pair(materials[a], materials[b], mixing_);
        p.damping = model_.damping_constant(p.restitution);
        host_pairs_(a, b) = p;
      }
    Kokkos::deep_copy(pairs_, host_pairs_);
  }

  void compute(const ContactBatch& batch) const override {
    const std::size_t count = batch.kinematics.extent(0);
    if (batch.tangential_spring.extent(0) != count || batch.force_on_b.extent(0) != count ||
        batch.rolling_torque_on_b.extent(0) != count)
      throw ContactLawError("contact law: batch views differ in length (kinematics " + std::to_string(count) +
                            ", spring " + std::to_string(batch.tangential_spring.extent(0)) + ", force " +
                            std::to_string(batch.force_on_b.extent(0)) + ", torque " +
                            std::to_string(batch.rolling_torque_on_b.extent(0)) + ")");
    if (count == 0) return;
    if (pairs_.extent(0) == 0) throw ContactLawError("contact law: compute() before set_materials()");
    const NormalModel model = model_;
    const auto pairs = pairs_;
    const int materials = static_cast<int>(pairs_.extent(0));
    const auto kin = batch.kinematics;
    const auto spring = batch.tangential_spring;
    const auto force = batch.force_on_b;
    const auto torque = batch.rolling_torque_on_b;
    const double dt = batch.dt;
    int first_bad = INT_MAX;
    Kokkos::parallel_reduce(
        "sqdem::contact_laws::PairContactLaw", Kokkos::RangePolicy<>(0, count),
        KOKKOS_LAMBDA(const int i, int& bad) {
          const ContactKinematics c = kin(i);
          const bool valid_materials =
              c.material_a >= 0 && c.material_a < materials && c.material_b >= 0 && c.material_b < materials;
          const bool valid_geometry =
              !(c.overlap > 0.0) || (c.effective_mass > 0.0 && c.effective_radius > 0.0);
          if (!valid_materials || !valid_geometry || c.overlap != c.overlap) {
            if (i < bad) bad = i;
            for (int d = 0; d < 3; ++d) force(i, d) = torque(i, d) = 0.0;
            return;
          }
          const Vec3 xi{spring(i, 0), spring(i, 1), spring(i, 2)};
          const PairContactResult r = evaluate_pair(model, pairs(c.material_a, c.material_b), c, xi, dt);
          for (int d = 0; d < 3; ++d) {
            force(i, d) = r.force_on_b[d];
            torque(i, d) = r.rolling_torque_on_b[d];
            spring(i, d) = r.spring[d];
          }
        },
        Kokkos::Min<int>(first_bad));
    if (first_bad != INT_MAX) {
      auto one = Kokkos::create_mirror_view_and_copy(
          Kokkos::HostSpace(), Kokkos::subview(kin, std::make_pair(first_bad, first_bad + 1)));
      const ContactKinematics& c = one(0);
      throw ContactLawError("contact law: pair " + std::to_string(first_bad) + " is invalid (materials " +
                            std::to_string(c.material_a) + ", " + std::to_string(c.material_b) + " of " +
                            std::to_string(materials) + "; overlap " + std::to_string(c.overlap) +
                            " m, effective mass " + std::to_string(c.effective_mass) + " kg, radius " +
                            std::to_string(c.effective_radius) + " m)");
    }
  }

  double normal_stiffness(int material_a, int material_b, double effective_radius,
                          double overlap) const override {
    return model_.tangent_stiffness(pair(material_a, material_b), effective_radius, overlap);
  }

  // Host copy of a pair's constants (throws on an unknown index).
  PairMaterial pair(int material_a, int material_b) const {
    const int n = static_cast<int>(host_pairs_.extent(0));
    if (material_a < 0 || material_a >= n || material_b < 0 || material_b >= n)
      throw ContactLawError("contact law: material pair (" + std::to_string(material_a) + ", " +
                            std::to_string(material_b) + ") outside the table of " + std::to_string(n));
    return host_pairs_(material_a, material_b);
  }
  const NormalModel& model() const { return model_; }

 private:
  NormalModel model_;
  PairMixing mixing_;
  Kokkos::View<PairMaterial**> pairs_;
  typename Kokkos::View<PairMaterial**>::HostMirror host_pairs_;
};

}  // namespace sqdem::contact_laws
