#pragma once
// Test helpers shared by the unit and verification tests of the contact-law
// plugins: build a law through the registry (as a deck would) and run
// batches through its compute().
#include <memory>
#include <string>
#include <vector>

#include "registered_contact_law.hpp"  // make_contact_law()
#include "sqdem/contact_law.hpp"
#include "sqdem/deck.hpp"
#include "sqdem/registry.hpp"

namespace sqdem::test {

// The helpers touch views from the host; fine for the Serial/OpenMP builds this project targets.
static_assert(
    Kokkos::SpaceAccessibility<Kokkos::HostSpace, Kokkos::DefaultExecutionSpace::memory_space>::accessible,
    "contact-law test harness needs host-accessible default memory");

inline ContactMaterial material(double density, double young, double poisson, double restitution,
                                double friction, double rolling_friction = 0.0) {
  ContactMaterial m;
  m.density = density;
  m.young = young;
  m.poisson = poisson;
  m.restitution = restitution;
  m.friction = friction;
  m.rolling_friction = rolling_friction;
  return m;
}

// Views of one batch, allocated once and reused (the collision tests call
// compute() tens of thousands of times).
class BatchRunner {
 public:
  explicit BatchRunner(std::size_t n)
      : kinematics_("kinematics", n), spring_("spring", n), force_("force", n), torque_("torque", n) {}

  std::size_t size() const { return kinematics_.extent(0); }
  void set(std::size_t i, const ContactKinematics& c) { kinematics_(i) = c; }
  void set_spring(std::size_t i, const Vec3& s) {
    for (int d = 0; d < 3; ++d) spring_(i, d) = s[d];
  }
  void run(const ContactLaw& law, double dt) {
    ContactBatch batch;
    batch.kinematics = kinematics_;
    batch.tangential_spring = spring_;
    batch.force_on_b = force_;
    batch.rolling_torque_on_b = torque_;
    batch.dt = dt;
    law.compute(batch);
    Kokkos::fence();
  }
  Vec3 force(std::size_t i) const { return {force_(i, 0), force_(i, 1), force_(i, 2)}; }
  Vec3 torque(std::size_t i) const { return {torque_(i, 0), torque_(i, 1), torque_(i, 2)}; }
  Vec3 spring(std::size_t i) const { return {spring_(i, 0), spring_(i, 1), spring_(i, 2)}; }

 private:
  // Host-accessible (the Debian Kokkos is Serial-only, the default space is host).
  Kokkos::View<ContactKinematics*> kinematics_;
  Kokkos::View<double*[3]> spring_, force_, torque_;
};

}  // namespace sqdem::test
