#include "sqdem/sim/blow_up_guard.hpp"

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace sqdem::sim {

Schema blow_up_guard_schema() {
  Schema s(
      "guard",
      "the blow-up guard: a particle faster than gravity over the domain, the initial speeds and the gas "
      "inlets can make it, or an overlap deeper than a fraction of the size, stops the run (centres "
      "through walls and non-finite or absurd coordinates always do)");
  s.boolean("enabled", true, "check speed and overlap (false: only walls and absurd coordinates)");
  s.real("speed_factor", 10.0, "-",
         "bound = speed_factor x max(sqrt(2 |g| D) + initial speed + 3 x inlet speed, 0.1 m/s), D the domain "
         "diagonal")
      .greater_than(0.0);
  s.real("max_speed", 0.0, "m/s", "explicit speed bound (0: derived as above)").at_least(0.0);
  s.real("max_overlap", 0.2, "-",
         "largest overlap as a fraction of the smaller volume-equivalent diameter of the pair")
      .greater_than(0.0);
  s.integer("check_every", 10, "DEM steps between checks (each costs a pass over particles and pairs)")
      .at_least(1);
  return s;
}

namespace {
// Largest |v| of any 3-vector called `velocity` under `node` (gas inlets and their schedules).
double largest_velocity(const YAML::Node& node) {
  double best = 0.0;
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const YAML::Node& v = kv.second;
      if (kv.first.Scalar() == "velocity" && v.IsSequence() && v.size() == 3) {
        double s = 0.0;
        for (std::size_t k = 0; k < 3; ++k) s += v[k].as<double>() * v[k].as<double>();
        best = std::max(best, std::sqrt(s));
      } else {
        best = std::max(best, largest_velocity(v));
      }
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) best = std::max(best, largest_velocity(item));
  }
  return best;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}
}  // namespace

BlowUpGuardLimits blow_up_guard_limits(const Params& root) {
  const Params dem_p = root.section("dem");
  const Params g = dem_p.section("guard");
  BlowUpGuardLimits out;
  out.enabled = g.boolean("enabled");
  out.max_overlap = g.real("max_overlap");
  out.check_every = g.integer("check_every");
  if (g.real("max_speed") > 0.0) {
    out.max_speed = g.real("max_speed");
    out.speed_origin = g.where("max_speed");
    return out;
  }
  const auto lo = root.section("domain").reals("lower"), hi = root.section("domain").reals("upper");
  double diagonal2 = 0.0, gravity2 = 0.0;
  const auto gravity = dem_p.reals("gravity");
  for (std::size_t k = 0; k < 3; ++k) {
    diagonal2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    gravity2 += gravity[k] * gravity[k];
  }
  const double fall = std::sqrt(2.0 * std::sqrt(gravity2) * std::sqrt(diagonal2));
  double initial = 0.0;
  for (const Params& p : root.list("particles")) {
    const auto v = p.reals("velocity");
    initial = std::max(initial, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  }
  const double inlet = root.has("gas") ? largest_velocity(root.section("gas").node()) : 0.0;
  const double supply = fall + initial + 3.0 * inlet;
  out.max_speed = g.real("speed_factor") * std::max(supply, 0.1);
  out.speed_origin = g.where("speed_factor") + " x (free fall over the domain diagonal " + number(fall) +
                     " m/s + initial speed " + number(initial) + " m/s + 3 x gas inlet speed " +
                     number(inlet) + " m/s)";
  return out;
}

std::optional<BlowUpFinding> check_blow_up(const dem::DemSolver& solver, const BlowUpGuardLimits& limits) {
  if (!limits.enabled) return std::nullopt;
  const auto& s = solver.state();
  const std::size_t n = s.size();
  if (n == 0) return std::nullopt;
  const auto v = s.velocity, w = s.angular_velocity;
  const auto shape = s.shape;
  const auto bounding = solver.shapes().bounding_radius;
  using MaxLoc = Kokkos::MaxLoc<double, int>;
  MaxLoc::value_type fastest;
  Kokkos::parallel_reduce(
      "sqdem::sim::fastest_particle", static_cast<int>(n),
      KOKKOS_LAMBDA(const int i, MaxLoc::value_type& best) {
        const double speed = std::fmax(norm(v(i)), norm(w(i)) * bounding(shape(i)));
        // NaN compares false: a non-finite speed is taken as the worst.
        if (!(speed <= best.val)) best.val = speed, best.loc = i;
      },
      MaxLoc(fastest));
  if (!(fastest.val <= limits.max_speed)) {
    std::int64_t id = -1;
    Kokkos::deep_copy(id, Kokkos::subview(s.id, static_cast<std::size_t>(fastest.loc)));
    return BlowUpFinding{"particle " + std::to_string(id) + " moves at " + number(fastest.val) +
                             " m/s (translation or the surface speed of its rotation), beyond the " +
                             number(limits.max_speed) + " m/s the scene can supply (" + limits.speed_origin +
                             ")",
                         {id}};
  }
  const dem::DemSolver::Overlap o = solver.max_overlap();
  if (o.fraction > limits.max_overlap) {
    std::string who = o.wall >= 0
                          ? "particle " + std::to_string(o.id_a) + " and wall " + std::to_string(o.wall)
                          : "particles " + std::to_string(o.id_a) + " and " + std::to_string(o.id_b);
    BlowUpFinding f{who + " overlap by " + number(o.fraction) +
                        " of the smaller volume-equivalent diameter, beyond dem.guard.max_overlap = " +
                        number(limits.max_overlap),
                    {o.id_a}};
    if (o.id_b >= 0) f.ids.push_back(o.id_b);
    return f;
  }
  return std::nullopt;
}

}  // namespace sqdem::sim
