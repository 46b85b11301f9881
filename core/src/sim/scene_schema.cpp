// The deck schema of a particle scene: materials, domain, walls, particle
// groups, contact law, DEM time stepping, output, and the gas and coupling
// sections that make it a CFD-DEM scene. Assembly from these sections is
// scene_assembly.cpp.
#include <optional>
#include <string>
#include <vector>

#include "sqdem/coupling/coupling_schema.hpp"
#include "sqdem/gas/gas_schema.hpp"
#include "sqdem/sim/blow_up_guard.hpp"
#include "sqdem/sim/dem_scene.hpp"

namespace sqdem::sim {

namespace {

Schema material_schema() {
  Schema s("material", "elastic and frictional properties of a particle or wall material");
  s.string("name", std::nullopt, "name used by particles and walls");
  s.real("density", std::nullopt, "kg/m^3", "density rho_p").greater_than(0.0);
  s.real("young", std::nullopt, "Pa", "Young's modulus Y_p").greater_than(0.0);
  s.real("poisson", std::nullopt, "-", "Poisson ratio nu_p").range(0.0, 0.5).max_exclusive = true;
  s.real("restitution", std::nullopt, "-", "normal coefficient of restitution e_p").range(0.01, 1.0);
  s.real("friction", std::nullopt, "-", "Coulomb friction coefficient mu_p").at_least(0.0);
  s.real("rolling_friction", 0.0, "-", "rolling-resistance coefficient mu_r (0: none)").at_least(0.0);
  return s;
}

Schema wall_schema() {
  Schema orifice("orifice", "a rectangular hole in a rectangle wall that opens during the main phase");
  orifice.reals("centre", 2, std::vector<double>{0.0, 0.0}, "m",
                "centre in the wall's (u, v) axes from its point");
  orifice.reals("half_extents", 2, std::nullopt, "m", "half widths along u and v").greater_than(0.0);
  orifice.real("open_at", 0.0, "s", "time after the start of the main phase at which it opens").at_least(0.0);

  Schema s("wall", "a plane wall, a finite rectangle or an axis-aligned box of planes");
  s.choice("type", "plane", {"plane", "rectangle", "box"},
           "plane: infinite; rectangle: finite; box: six planes");
  s.string("material", std::nullopt, "material name");
  s.reals("point", 3, std::vector<double>{0.0, 0.0, 0.0}, "m",
          "plane/rectangle: a point on it (rectangle: centre)");
  s.reals("normal", 3, std::vector<double>{0.0, 0.0, 1.0}, "-", "plane/rectangle: normal into the free side");
  s.reals("u_axis", 3, std::vector<double>{0.0, 0.0, 0.0}, "-",
          "rectangle: first in-plane axis (zero: chosen automatically)");
  s.reals("half_extents", 2, std::vector<double>{1.0, 1.0}, "m", "rectangle: half widths along u and v")
      .greater_than(0.0);
  s.reals("lower", 3, std::vector<double>{0.0, 0.0, 0.0}, "m", "box: lower corner");
  s.reals("upper", 3, std::vector<double>{1.0, 1.0, 1.0}, "m", "box: upper corner");
  s.strings("open_faces", std::vector<std::string>{}, "box: faces left out, of x-, x+, y-, y+, z-, z+")
      .choices = {"x-", "x+", "y-", "y+", "z-", "z+"};
  s.section("orifice", orifice, "rectangle: an orifice (absent: none)");
  return s;
}

Schema particle_group_schema() {
  Schema region("region", "an axis-aligned box");
  region.reals("lower", 3, std::nullopt, "m", "lower corner");
  region.reals("upper", 3, std::nullopt, "m", "upper corner");

  Schema s("particle group", "particles of one shape and material, inserted into a region");
  s.string("name", std::string("particles"), "name of the group");
  s.integer("count", std::nullopt, "number of particles").at_least(1);
  s.reals("semi_axes", 3, std::nullopt, "m", "semi-axes a, b, c along body x, y, z").greater_than(0.0);
  s.reals("blockiness", 2, std::vector<double>{2.0, 2.0}, "-", "exponents n1 (z) and n2 (xy) of eq. 4")
      .range(2.0, 20.0);
  s.string("material", std::nullopt, "material name");
  s.section("region", region, "where the particles are inserted").is_required();
  s.choice(
      "insertion", "fill", {"fill", "pour"},
      "fill: all at t = 0 (error if the region cannot take them); pour: as many as fit every pour_interval");
  s.real("pour_interval", 0.05, "s", "time between pour insertions").greater_than(0.0);
  s.choice("orientation", "random", {"random", "fixed"}, "random (uniform) or the given quaternion");
  s.reals("quaternion", 4, std::vector<double>{1.0, 0.0, 0.0, 0.0}, "-",
          "fixed orientation q0..q3 (normalised)");
  s.reals("velocity", 3, std::vector<double>{0.0, 0.0, 0.0}, "m/s", "initial velocity");
  s.integer("colour", 0, "colour label for mixing analysis").at_least(0);
  return s;
}

Schema domain_schema() {
  Schema s("domain", "the simulation box: bounds periodic directions and the neighbour search");
  s.reals("lower", 3, std::nullopt, "m", "lower corner");
  s.reals("upper", 3, std::nullopt, "m", "upper corner");
  s.strings("periodic", std::vector<std::string>{}, "periodic directions, of x, y, z").choices = {"x", "y",
                                                                                                  "z"};
  return s;
}

Schema parallel_schema() {
  Schema s("parallel",
           "the particles on several MPI ranks (docs/distributed-dem.md): from the main phase on, each rank "
           "owns the particles of its sub-domain and holds ghost copies of their neighbours");
  s.real("margin", 0.0, "m",
         "extra ghost range; particles migrate to new owners when one has moved half of it (0 = half "
         "the largest bounding diameter)")
      .at_least(0.0);
  s.integer("steps_per_migration", 50,
            "at each migration the margin grows (up to 8 times its value) so that the fastest particle "
            "needs about this many DEM steps to move half of it: fills and discharges migrate less (0 = the "
            "margin stays)")
      .at_least(0);
  s.real("imbalance_threshold", 1.25, "-",
         "at a migration, the sub-domains are redrawn when the most particles a rank owns exceed this times "
         "the mean")
      .greater_than(1.0);
  return s;
}

Schema settle_schema() {
  Schema s("settle", "after insertion, run until the bed is at rest before the main phase starts");
  s.boolean("enabled", true, "settle before the main phase");
  s.real("speed_threshold", 1e-3, "m/s", "settled when the rms particle speed falls below").greater_than(0.0);
  s.real("check_interval", 0.01, "s", "how often the criterion is evaluated").greater_than(0.0);
  s.real("max_time", 5.0, "s", "give up settling after this long (a warning)").greater_than(0.0);
  return s;
}

Schema dem_schema() {
  Schema s("dem", "DEM time stepping");
  s.real("dt", 0.0, "s", "time step; 0 = rayleigh_fraction of the Rayleigh time (eq. 22)").at_least(0.0);
  s.real("rayleigh_fraction", 0.2, "-", "alpha of eq. 22 for the automatic step").range(0.01, 1.0);
  s.real("end_time", std::nullopt, "s", "duration of the main phase").greater_than(0.0);
  s.reals("gravity", 3, std::vector<double>{0.0, 0.0, -9.81}, "m/s^2", "gravitational acceleration");
  s.real(
       "skin_fraction", 0.25, "-",
       "neighbour-list skin as a fraction of the largest volume-equivalent radius d_v / 2 (for spheres their "
       "radius)")
      .range(0.01, 2.0);
  s.real("delete_below_z", -1e30, "m", "particles whose centre falls below this height are removed");
  s.integer("seed", 12345, "random seed of insertion and orientations");
  s.integer("sort_every_rebuilds", 8,
            "renumber the particles along a Morton curve of cells every this many neighbour rebuilds, so "
            "neighbours are near in memory (0 = never; output rows then keep their order, otherwise use id)")
      .at_least(0);
  s.integer("sort_min_particles", 1024, "scenes with fewer particles are never renumbered").at_least(0);
  s.section("settle", settle_schema(), "settling before the main phase").default_value = "{}";
  s.string("initial_state", std::nullopt,
           "start the main phase from the particles of a checkpoint instead of inserting and settling them "
           "(a bed settled once, reused by several runs): a checkpoint file, or a run directory, whose "
           "checkpoint at the start of its main phase is taken. The deck's particle groups must describe "
           "the same shapes and materials; the gas starts afresh")
      .required = false;
  s.section("guard", blow_up_guard_schema(), "the blow-up guard (on by default)").default_value = "{}";
  s.section("parallel", parallel_schema(), "the particles on several MPI ranks").default_value = "{}";
  return s;
}

Schema output_schema() {
  Schema s("output", "what a run writes and how often");
  s.real("monitor_interval", 0.01, "s", "interval of monitors/dem.csv rows").greater_than(0.0);
  s.real("progress_interval", 10.0, "s", "wall-clock seconds between progress lines").greater_than(0.0);
  s.real("snapshot_interval", 0.0, "s",
         "interval of particle snapshots (HDF5 + particles.xmf for ParaView) in the main phase; 0 = none")
      .at_least(0.0);
  s.real("checkpoint_interval", 0.0, "s",
         "interval of checkpoints in the main phase (also one at its start, the settled bed, and one at its "
         "end); 0 = none. SIGINT/SIGTERM always write one and stop")
      .at_least(0.0);
  return s;
}

}  // namespace

void add_dem_schema(Schema& deck) {
  deck.section_list("materials", material_schema(), "materials of particles and walls");
  deck.section("domain", domain_schema(), "the simulation box (required with particles)");
  deck.section_list("walls", wall_schema(), "walls");
  deck.section_list("particles", particle_group_schema(),
                    "particle groups (their presence makes a DEM scene)");
  deck.model("contact", "contact", std::string("hertz-mindlin"), "contact law");
  deck.section("dem", dem_schema(), "DEM time stepping (required with particles)");
  deck.section("output", output_schema(), "output intervals").default_value = "{}";
  deck.section("gas", gas::gas_schema(),
               "gas phase over the domain (with particles: a CFD-DEM scene; needs 'coupling')");
  deck.section("coupling", coupling::coupling_schema(),
               "gas-particle coupling (required with gas and particles)");
  deck.model_list("observers", "observer", "post-processing observers sampled during the main phase");
}

bool has_dem_scene(const Params& root) { return root.has("particles") && !root.list("particles").empty(); }

}  // namespace sqdem::sim
