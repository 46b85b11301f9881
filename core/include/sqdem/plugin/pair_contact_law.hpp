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
//
// Two paths run the same evaluate_pair(): compute() over a gathered batch of
// ContactKinematics, and compute_fused() (fused_contact.hpp), whose kernels
// compute each contact's geometry and kinematics themselves and add forces
// and torques to the particles directly, with the same expressions in the
// same order, so both give the same bits.
#include <Kokkos_Core.hpp>
#include <climits>
#include <string>
#include <vector>

#include "sqdem/plugin/contact_law.hpp"
#include "sqdem/plugin/fused_contact.hpp"
#include "sqdem/plugin/material_pair.hpp"
#include "sqdem/plugin/rolling_resistance.hpp"
#include "sqdem/plugin/tangential_spring.hpp"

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
KOKKOS_FORCEINLINE_FUNCTION PairContactResult evaluate_pair(const NormalModel& model,
                                                            const PairMaterial& pair,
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
  Vec3 ft;
  coulomb_limit(xi, vt, r.tangential_stiffness, r.tangential_damping, pair.friction * out.normal_force, ft,
                out.spring, out.sliding);
  out.force_on_b = out.normal_force * n + ft;
  out.rolling_torque_on_b = constant_rolling_torque(c.relative_angular_velocity, pair.rolling_friction,
                                                    c.effective_radius, out.normal_force);
  return out;
}

// A contact the law can evaluate: known materials and, when touching, a
// positive effective mass and radius; a NaN overlap is invalid too.
KOKKOS_INLINE_FUNCTION bool contact_is_valid(const ContactKinematics& c, int materials) {
  const bool valid_materials =
      c.material_a >= 0 && c.material_a < materials && c.material_b >= 0 && c.material_b < materials;
  const bool valid_geometry = !(c.overlap > 0.0) || (c.effective_mass > 0.0 && c.effective_radius > 0.0);
  return valid_materials && valid_geometry && c.overlap == c.overlap;
}

// The host error for contact `index` of the batch (pair contacts first, then wall contacts).
inline ContactLawError invalid_contact_error(int index, const ContactKinematics& c, int materials) {
  return ContactLawError("contact law: pair " + std::to_string(index) + " is invalid (materials " +
                         std::to_string(c.material_a) + ", " + std::to_string(c.material_b) + " of " +
                         std::to_string(materials) + "; overlap " + std::to_string(c.overlap) +
                         " m, effective mass " + std::to_string(c.effective_mass) + " kg, radius " +
                         std::to_string(c.effective_radius) + " m)");
}

// Geometry of a candidate pair or wall slot of a fused batch: computed for
// spheres (kSpheres), else read from the narrow phase's results.
template <bool kSpheres>
struct FusedGeometry {
  FusedContactBatch batch;
  KOKKOS_INLINE_FUNCTION contact::ContactGeometry pair(int s) const {
    if constexpr (kSpheres)
      return sphere_pair_geometry(batch.bodies, batch.box, batch.pairs(s).i, batch.pairs(s).j);
    else
      return batch.pair_geometry(s);
  }
  KOKKOS_INLINE_FUNCTION contact::ContactGeometry wall(int slot) const {
    if constexpr (kSpheres)
      return sphere_wall_geometry(batch.bodies, batch.walls(slot % batch.num_walls), batch.time,
                                  slot / batch.num_walls);
    else
      return batch.wall_geometry(slot);
  }
};

// Resets the spring of a pair or slot out of contact. Most of them hold
// +0 already: testing first leaves their cache lines clean, so a step does
// not write back every candidate's spring (~25 bytes per candidate). A -0
// is reset too, so the history has the same bits as after a plain store.
KOKKOS_FORCEINLINE_FUNCTION void forget(Vec3& spring) {
  if (spring.x != 0.0 || spring.y != 0.0 || spring.z != 0.0 || std::signbit(spring.x) ||
      std::signbit(spring.y) || std::signbit(spring.z))
    spring = Vec3{};
}

// Shared by the fused kernels: the law's constants and the tally's reduction.
template <class NormalModel>
struct FusedKernelBase {
  using value_type = FusedTally;
  NormalModel model;
  Kokkos::View<const PairMaterial**> table;
  int materials = 0;
  FusedContactBatch batch;

  KOKKOS_INLINE_FUNCTION void init(value_type& t) const { t = FusedTally{}; }
  KOKKOS_INLINE_FUNCTION void join(volatile value_type& dst, const volatile value_type& src) const {
    dst.contacts += src.contacts;
    if (src.first_bad < dst.first_bad) dst.first_bad = src.first_bad;
  }
};

// One candidate pair s = (i, j) per work item: geometry, kinematics, force,
// accumulation (fused_contact.hpp for the order). Spheres keep their
// geometry in a ContactFrame (registers), others read the narrow phase's record.
template <class NormalModel, bool kSpheres, class ExecutionSpace>
struct FusedPairKernel : FusedKernelBase<NormalModel> {
  using value_type = FusedTally;

  KOKKOS_INLINE_FUNCTION void operator()(const int s, FusedTally& t) const {
    const FusedContactBatch& b = this->batch;
    const int i = b.pairs(s).i, j = b.pairs(s).j;
    if constexpr (kSpheres) {
      contact::ContactFrame f;
      if (sphere_pair_frame(b.bodies, b.box, i, j, f))
        touching(s, i, j, f, t);
      else
        forget(b.pair_spring(s));  // the contact is broken: its tangential spring is forgotten
    } else {
      const contact::ContactGeometry& g = b.pair_geometry(s);
      if (g.in_contact)
        touching(s, i, j, g, t);
      else
        forget(b.pair_spring(s));
    }
  }

  template <class Geometry>
  KOKKOS_FORCEINLINE_FUNCTION void touching(const int s, const int i, const int j, const Geometry& g,
                                            FusedTally& t) const {
    const FusedContactBatch& b = this->batch;
    ++t.contacts;
    ContactKinematics c;
    write_pair_kinematics(c, b.bodies, i, j, g);
    if (!contact_is_valid(c, this->materials)) {
      if (s < t.first_bad) t.first_bad = s;
      return;
    }
    const PairContactResult r =
        evaluate_pair(this->model, this->table(c.material_a, c.material_b), c, b.pair_spring(s), b.dt);
    b.pair_spring(s) = r.spring;
    const Vec3& F = r.force_on_b;
    const Vec3& Mr = r.rolling_torque_on_b;
    accumulate<ExecutionSpace>(b.force(j), F);
    accumulate<ExecutionSpace>(b.force(i), -F);
    accumulate<ExecutionSpace>(b.torque(j), cross(g.lever_b, F) + Mr);
    accumulate<ExecutionSpace>(b.torque(i), cross(g.lever_a, -F) - Mr);
  }
};

// One wall slot (particle i, wall w) per work item.
template <class NormalModel, bool kSpheres, class ExecutionSpace>
struct FusedWallKernel : FusedKernelBase<NormalModel> {
  using value_type = FusedTally;

  KOKKOS_INLINE_FUNCTION void operator()(const int slot, FusedTally& t) const {
    const FusedContactBatch& b = this->batch;
    const int i = slot / b.num_walls, w = slot % b.num_walls;
    if constexpr (kSpheres) {
      contact::ContactFrame f;
      if (sphere_wall_frame(b.bodies, b.walls(w), b.time, i, f))
        touching(slot, i, w, f, t);
      else
        forget(b.wall_spring(slot));
    } else {
      const contact::ContactGeometry& g = b.wall_geometry(slot);
      if (g.in_contact)
        touching(slot, i, w, g, t);
      else
        forget(b.wall_spring(slot));
    }
  }

  template <class Geometry>
  KOKKOS_FORCEINLINE_FUNCTION void touching(const int slot, const int i, const int w, const Geometry& g,
                                            FusedTally& t) const {
    const FusedContactBatch& b = this->batch;
    ++t.contacts;
    ContactKinematics c;
    write_wall_kinematics(c, b.bodies, i, b.walls(w).material, g);
    if (!contact_is_valid(c, this->materials)) {
      if (slot < t.first_bad) t.first_bad = slot;
      return;
    }
    const PairContactResult r =
        evaluate_pair(this->model, this->table(c.material_a, c.material_b), c, b.wall_spring(slot), b.dt);
    b.wall_spring(slot) = r.spring;
    const Vec3& F = r.force_on_b;
    const Vec3& Mr = r.rolling_torque_on_b;
    accumulate<ExecutionSpace>(b.force(i), -F);
    if (b.counted.extent(0) == 0 || b.counted(i)) accumulate<ExecutionSpace>(b.wall_impulse(w), b.dt * F);
    accumulate<ExecutionSpace>(b.torque(i), cross(g.lever_a, -F) - Mr);
  }
};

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
          if (!contact_is_valid(c, materials)) {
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
      throw invalid_contact_error(first_bad, one(0), materials);
    }
  }

  bool compute_fused(const FusedContactBatch& batch, FusedContactCounts& counts) const override {
    const std::size_t slots = batch.bodies.position.extent(0) * static_cast<std::size_t>(batch.num_walls);
    if (batch.pair_spring.extent(0) < static_cast<std::size_t>(batch.num_pairs) ||
        batch.pairs.extent(0) < static_cast<std::size_t>(batch.num_pairs) ||
        batch.wall_spring.extent(0) < slots ||
        (!batch.spheres && (batch.pair_geometry.extent(0) < static_cast<std::size_t>(batch.num_pairs) ||
                            batch.wall_geometry.extent(0) < slots)))
      throw ContactLawError("contact law: fused batch views shorter than its " +
                            std::to_string(batch.num_pairs) + " pairs and " + std::to_string(slots) +
                            " wall slots");
    if (pairs_.extent(0) == 0) throw ContactLawError("contact law: compute_fused() before set_materials()");
    if (batch.spheres)
      run_fused<true>(batch, counts);
    else
      run_fused<false>(batch, counts);
    return true;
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
  template <bool kSpheres>
  void run_fused(const FusedContactBatch& batch, FusedContactCounts& counts) const {
    using Exec = Kokkos::DefaultExecutionSpace;
    const int materials = static_cast<int>(pairs_.extent(0));
    const FusedKernelBase<NormalModel> base{model_, pairs_, materials, batch};
    FusedTally pair_tally, wall_tally;
    Kokkos::parallel_reduce(
        kSpheres ? "sqdem::contact_laws::fused_sphere_pairs" : "sqdem::contact_laws::fused_pairs",
        Kokkos::RangePolicy<Exec>(0, batch.num_pairs), FusedPairKernel<NormalModel, kSpheres, Exec>{base},
        pair_tally);
    if (pair_tally.first_bad != INT_MAX) report_invalid<kSpheres>(batch, true, pair_tally.first_bad, 0);
    const int slots = static_cast<int>(batch.bodies.position.extent(0)) * batch.num_walls;
    if (slots > 0) {
      Kokkos::parallel_reduce(
          kSpheres ? "sqdem::contact_laws::fused_sphere_walls" : "sqdem::contact_laws::fused_walls",
          Kokkos::RangePolicy<Exec>(0, slots), FusedWallKernel<NormalModel, kSpheres, Exec>{base},
          wall_tally);
      if (wall_tally.first_bad != INT_MAX)
        report_invalid<kSpheres>(batch, false, wall_tally.first_bad, pair_tally.contacts);
    }
    counts.pair_contacts = pair_tally.contacts;
    counts.wall_contacts = wall_tally.contacts;
  }

  // Throws the error compute() would throw for the invalid contact at pair
  // (or wall slot) `bad`: its batch index is `offset` plus the contacts
  // before it, its record is rebuilt from the batch.
  template <bool kSpheres>
  [[noreturn]] void report_invalid(const FusedContactBatch& batch, bool pair, int bad, int offset) const {
    const FusedGeometry<kSpheres> geometry{batch};
    int before = 0;
    Kokkos::parallel_reduce(
        "sqdem::contact_laws::fused_invalid_index", bad,
        KOKKOS_LAMBDA(const int s, int& n) {
          if ((pair ? geometry.pair(s) : geometry.wall(s)).in_contact) ++n;
        },
        before);
    Kokkos::View<ContactKinematics*> record("sqdem::contact_laws::invalid_contact", 1);
    Kokkos::parallel_for(
        "sqdem::contact_laws::fused_invalid_record", 1, KOKKOS_LAMBDA(const int) {
          const FusedContactBatch& b = geometry.batch;
          if (pair) {
            write_pair_kinematics(record(0), b.bodies, b.pairs(bad).i, b.pairs(bad).j, geometry.pair(bad));
          } else {
            const int w = bad % b.num_walls;
            write_wall_kinematics(record(0), b.bodies, bad / b.num_walls, b.walls(w).material,
                                  geometry.wall(bad));
          }
        });
    const auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), record);
    throw invalid_contact_error(offset + before, host(0), static_cast<int>(pairs_.extent(0)));
  }

  NormalModel model_;
  PairMixing mixing_;
  Kokkos::View<PairMaterial**> pairs_;
  typename Kokkos::View<PairMaterial**>::HostMirror host_pairs_;
};

}  // namespace sqdem::contact_laws
