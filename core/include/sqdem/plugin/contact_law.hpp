#pragma once
// Contact-law plugin interface (category "contact"), paper eqs. 7-9.
//
// The DEM core finds the contacts (overlap, normal, contact point, lever
// arms) and hands the law a batch of ContactKinematics; the law returns the
// force on B (A receives the opposite) and updates each pair's tangential
// spring, which the core keeps per pair across steps and neighbour
// rebuilds. Torques follow from the lever arms (eq. 9); a law may add a
// rolling-resistance torque.
//
// Host-virtual, device-static: compute() launches one Kokkos kernel over
// the batch that calls an inline per-pair function.
//
// Fused path (optional): compute_fused() goes from the candidate pairs and
// wall slots straight to the per-particle forces and torques in one kernel
// per kind, with no ContactKinematics array in between (the gather -> law ->
// scatter passes write and re-read ~200 bytes per contact). A law that does
// not override it keeps working through compute(). Every PairContactLaw
// (contact_laws/pair_contact_law.hpp) implements it; the batch and the
// per-contact helpers are in contact_laws/fused_contact.hpp.
#include <Kokkos_Core.hpp>

#include "sqdem/plugin/model.hpp"
#include "sqdem/plugin/vec3.hpp"

namespace sqdem {

// Elastic and frictional properties of one material (deck `materials`).
struct ContactMaterial {
  double density = 0.0;           // [kg/m^3]
  double young = 0.0;             // Young's modulus Y [Pa]
  double poisson = 0.0;           // Poisson ratio nu [-]
  double restitution = 0.0;       // normal coefficient of restitution e [-]
  double friction = 0.0;          // Coulomb coefficient mu_s [-]
  double rolling_friction = 0.0;  // rolling-resistance coefficient mu_r [-] (0: none)
};

// One contact as the core measured it. B is the second body; for a wall
// contact B is the wall (infinite mass, zero velocity unless it moves).
struct ContactKinematics {
  double overlap = 0.0;            // delta >= 0 [m]
  Vec3 normal;                     // unit, from A to B
  Vec3 lever_a, lever_b;           // contact point minus each centroid [m]
  Vec3 relative_velocity;          // velocity of B's material point minus A's at the contact [m/s]
  Vec3 relative_angular_velocity;  // omega_B - omega_A [rad/s]
  double effective_mass = 0.0;     // m_A m_B / (m_A + m_B), or m_A against a wall [kg]
  double effective_radius = 0.0;   // R_A R_B / (R_A + R_B), or R_A against a wall [m]
  int material_a = 0, material_b = 0;
};

struct ContactBatch {
  Kokkos::View<const ContactKinematics*> kinematics;
  Kokkos::View<double* [3]> tangential_spring;    // per-pair history [m], read and updated
  Kokkos::View<double* [3]> force_on_b;           // output [N]
  Kokkos::View<double* [3]> rolling_torque_on_b;  // output [N m]; A receives the opposite
  double dt = 0.0;                                // DEM step [s]
};

struct FusedContactBatch;  // contact_laws/fused_contact.hpp

// What a fused evaluation found.
struct FusedContactCounts {
  int pair_contacts = 0;  // candidate pairs in contact
  int wall_contacts = 0;  // (particle, wall) slots in contact
};

class ContactLaw : public Model {
 public:
  ~ContactLaw() override;
  // Called once with the deck's materials before any compute().
  virtual void set_materials(const std::vector<ContactMaterial>& materials) = 0;
  virtual void compute(const ContactBatch& batch) const = 0;
  // Fused path: for every candidate pair in order, then every wall slot in
  // order, evaluate the contact and add its forces and torques to the
  // particles (and the wall impulse) exactly as the core's scatter adds the
  // results of compute(), update the springs (reset those of slots out of
  // contact) and count the contacts. Returns false, touching nothing, if the
  // law offers no fused path (the default): the core then gathers the
  // contacts and calls compute(). Throws on the host like compute() for an
  // invalid contact.
  virtual bool compute_fused(const FusedContactBatch& /*batch*/, FusedContactCounts& /*counts*/) const {
    return false;
  }
  // Normal stiffness scale [N/m] at overlap `overlap` for the material pair,
  // used by the time-step check; for linear laws independent of overlap.
  virtual double normal_stiffness(int material_a, int material_b, double effective_radius,
                                  double overlap) const = 0;
};

}  // namespace sqdem
