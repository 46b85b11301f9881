#include "sqdem/sim/dem_scene.hpp"

#include <mpi.h>
#include <algorithm>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "sqdem/coupling/coupling_schema.hpp"
#include "sqdem/dem/insertion.hpp"
#include "sqdem/dem/integrator.hpp"
#include "sqdem/dem/time_step.hpp"
#include "sqdem/gas/gas_output.hpp"
#include "sqdem/gas/gas_schema.hpp"
#include "sqdem/geometry/shape_validation.hpp"
#include "sqdem/io/checkpoint.hpp"
#include "sqdem/io/memory_budget.hpp"
#include "sqdem/io/particle_snapshots.hpp"
#include "sqdem/sim/blow_up_guard.hpp"

namespace sqdem::sim {

namespace {

Vec3 vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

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

struct Scene {
  std::unique_ptr<dem::DemSolver> solver;
  std::vector<std::string> material_names;
  struct Pour {
    Params group;
    dem::InsertionRequest request;
    int shape = 0, material = 0, colour = 0;
    double mass = 0.0;
    Vec3 inertia;
    std::size_t remaining = 0;
    double interval = 0.0, next = 0.0;
    int idle_rounds = 0;  // pours in a row that placed nothing
  };
  std::vector<Pour> pours;
  std::vector<std::pair<std::size_t, double>> orifices;  // wall index, open_at
  double rayleigh_time = 0.0;
  std::int64_t next_id = 0;
  std::mt19937_64 rng;
  // CFD-DEM (a `gas:` section): built before the run, coupled from the
  // start of the main phase (the bed fills and settles without gas).
  std::unique_ptr<gas::GasSolver> gas;
  std::shared_ptr<DragLaw> drag;
  coupling::CouplingOptions coupling;
};

int material_index(const std::vector<std::string>& names, const Params& p, const std::string& key) {
  const std::string name = p.string(key);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string message = p.where(key) + ": unknown material '" + name + "'";
  const std::string near = nearest_match(name, names);
  if (!near.empty()) message += "; did you mean '" + near + "'?";
  throw ParamError(message);
}

std::vector<dem::Wall> make_walls(const Params& w, const std::vector<std::string>& materials, Scene& scene,
                                  std::size_t first_index) {
  const std::string type = w.string("type");
  const int material = material_index(materials, w, "material");
  std::vector<dem::Wall> out;
  auto plane = [&](const Vec3& point, const Vec3& normal) {
    dem::Wall wall;
    wall.point = point;
    wall.normal = normalized(normal);
    dem::plane_axes(wall.normal, wall.u, wall.v);
    wall.material = material;
    return wall;
  };
  if (type == "box") {
    const Vec3 lo = vec3(w.reals("lower")), hi = vec3(w.reals("upper"));
    if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
      throw ParamError(w.where("upper") + ": must exceed lower");
    const auto open = w.strings("open_faces");
    auto is_open = [&](const char* f) { return std::find(open.begin(), open.end(), f) != open.end(); };
    if (!is_open("x-")) out.push_back(plane(lo, {1, 0, 0}));
    if (!is_open("x+")) out.push_back(plane(hi, {-1, 0, 0}));
    if (!is_open("y-")) out.push_back(plane(lo, {0, 1, 0}));
    if (!is_open("y+")) out.push_back(plane(hi, {0, -1, 0}));
    if (!is_open("z-")) out.push_back(plane(lo, {0, 0, 1}));
    if (!is_open("z+")) out.push_back(plane(hi, {0, 0, -1}));
    return out;
  }
  const Vec3 n = vec3(w.reals("normal"));
  if (norm(n) == 0.0) throw ParamError(w.where("normal") + ": the normal must not be zero");
  dem::Wall wall = plane(vec3(w.reals("point")), n);
  if (type == "rectangle") {
    const Vec3 u = vec3(w.reals("u_axis"));
    if (norm(u) > 0.0) {
      const Vec3 u_in_plane = u - dot(u, wall.normal) * wall.normal;
      if (norm(u_in_plane) < 1e-12 * norm(u))
        throw ParamError(w.where("u_axis") + ": must not be along the normal");
      wall.u = normalized(u_in_plane);
      wall.v = cross(wall.normal, wall.u);
    }
    const auto half = w.reals("half_extents");
    wall.half_u = half[0];
    wall.half_v = half[1];
    if (w.has("orifice")) {
      const Params o = w.section("orifice");
      const auto c = o.reals("centre"), h = o.reals("half_extents");
      wall.has_orifice = true;
      wall.orifice_u = c[0];
      wall.orifice_v = c[1];
      wall.orifice_half_u = h[0];
      wall.orifice_half_v = h[1];
      wall.orifice_open_time = INFINITY;  // set when the main phase starts
      scene.orifices.emplace_back(first_index, o.real("open_at"));
    }
  } else if (w.has("orifice")) {
    throw ParamError(w.where("orifice") + ": only a rectangle wall can have an orifice");
  }
  out.push_back(wall);
  return out;
}

// Host arrays for `placed` new particles of one group.
dem::ParticleState new_particles(const std::vector<dem::InsertedParticle>& placed, const Scene::Pour& g,
                                 const Vec3& velocity, std::int64_t& next_id) {
  const std::size_t k = placed.size();
  dem::ParticleState p(k);
  auto pos = Kokkos::create_mirror_view(p.position);
  auto vel = Kokkos::create_mirror_view(p.velocity);
  auto q = Kokkos::create_mirror_view(p.orientation);
  auto mass = Kokkos::create_mirror_view(p.mass);
  auto inertia = Kokkos::create_mirror_view(p.inertia);
  auto shape = Kokkos::create_mirror_view(p.shape);
  auto material = Kokkos::create_mirror_view(p.material);
  auto colour = Kokkos::create_mirror_view(p.colour);
  auto id = Kokkos::create_mirror_view(p.id);
  for (std::size_t i = 0; i < k; ++i) {
    pos(i) = placed[i].position;
    q(i) = placed[i].orientation;
    vel(i) = velocity;
    mass(i) = g.mass;
    inertia(i) = g.inertia;
    shape(i) = g.shape;
    material(i) = g.material;
    colour(i) = g.colour;
    id(i) = next_id++;
  }
  Kokkos::deep_copy(p.position, pos);
  Kokkos::deep_copy(p.velocity, vel);
  Kokkos::deep_copy(p.orientation, q);
  Kokkos::deep_copy(p.mass, mass);
  Kokkos::deep_copy(p.inertia, inertia);
  Kokkos::deep_copy(p.shape, shape);
  Kokkos::deep_copy(p.material, material);
  Kokkos::deep_copy(p.colour, colour);
  Kokkos::deep_copy(p.id, id);
  return p;
}

// Positions and bounding radii of the particles already placed (for insertion).
void occupied(const dem::DemSolver* solver, const dem::ShapeTable& shapes, std::vector<Vec3>& centres,
              std::vector<double>& radii) {
  centres.clear();
  radii.clear();
  if (!solver) return;
  auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver->state().position);
  auto shape = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver->state().shape);
  for (std::size_t i = 0; i < pos.extent(0); ++i) {
    centres.push_back(pos(i));
    radii.push_back(shapes.properties[static_cast<std::size_t>(shape(i))].bounding_radius);
  }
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

namespace {

// The gas solver, drag law and coupling options of a CFD-DEM scene. The gas
// step is made exactly n DEM steps (n from the deck or round(gas dt / dem dt)).
void build_gas(const Params& root, Registry& registry, const Box& box, double dem_dt, Scene& scene) {
  const Params gas_p = root.section("gas");
  if (!root.has("coupling"))
    throw ParamError(
        root.where() +
        ": a deck with gas and particles needs a 'coupling' section, e.g. coupling: {drag: {model: "
        "holzer-sommerfeld}}");
  const Params cp = root.section("coupling");
  const Params time = gas_p.section("time");
  if (time.boolean("adaptive"))
    throw ParamError(time.where("adaptive") +
                     ": with particles the gas step is a fixed number of DEM steps; set adaptive: false and "
                     "watch the CFL column of monitors/coupling.csv");
  scene.coupling = coupling::coupling_options(cp);
  int n = scene.coupling.dem_steps_per_gas_step;
  if (n == 0) n = std::max(1, static_cast<int>(std::lround(time.real("dt") / dem_dt)));
  scene.coupling.dem_steps_per_gas_step = n;
  scene.gas = gas::make_gas_solver(gas_p, box, MPI_COMM_WORLD, n * dem_dt);
  scene.drag = registry.create<DragLaw>("drag", cp.section("drag"));
}

// A bed saved by another run (dem.initial_state) must be made of the deck's
// particles: every particle's shape and material exist and its mass is the
// deck's density times the shape's volume (a changed semi-axis or density is
// refused, not run on quietly).
void check_initial_state(const dem::ParticleState& particles, const dem::ShapeTable& shapes,
                         const std::vector<ContactMaterial>& materials, const Params& dem_p) {
  auto shape = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particles.shape);
  auto material = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particles.material);
  auto mass = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particles.mass);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particles.id);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const std::string who = dem_p.where("initial_state") + ": particle id " + std::to_string(id(i));
    if (shape(i) < 0 || static_cast<std::size_t>(shape(i)) >= shapes.shapes.size() || material(i) < 0 ||
        static_cast<std::size_t>(material(i)) >= materials.size())
      throw ParamError(who + " has shape " + std::to_string(shape(i)) + " and material " +
                       std::to_string(material(i)) + ", which the deck's particle groups and materials lack");
    const double expected = materials[static_cast<std::size_t>(material(i))].density *
                            shapes.properties[static_cast<std::size_t>(shape(i))].volume;
    if (std::abs(mass(i) - expected) > 1e-9 * expected)
      throw ParamError(who + " has mass " + io::CsvWriter::number(mass(i)) + " kg, the deck's group gives " +
                       io::CsvWriter::number(expected) +
                       " kg: the checkpoint holds other particles (semi_axes or density changed?)");
  }
}

// The checkpoint a run directory's main phase started from (its lowest step),
// or the file itself.
std::filesystem::path initial_state_file(const Params& dem_p) {
  const std::filesystem::path given = dem_p.string("initial_state");
  if (std::filesystem::is_regular_file(given)) return given;
  if (!std::filesystem::is_directory(given))
    throw ParamError(dem_p.where("initial_state") + ": '" + given.string() +
                     "' is neither a checkpoint file nor a run directory");
  const auto found = io::checkpoints_newest_first(given);  // the oldest is its main phase's start
  if (found.empty())
    throw ParamError(
        dem_p.where("initial_state") + ": no checkpoint in " + (given / "checkpoints").string() +
        " (a run writes one at the start of its main phase when output.checkpoint_interval > 0)");
  return found.back();
}

Scene build_scene(const Params& root, Registry& registry, const io::CheckpointData* restart,
                  const io::CheckpointData* settled) {
  Scene scene;
  if (!root.has("domain"))
    throw ParamError(root.where() + ": a deck with particles needs a 'domain' section");
  if (!root.has("dem")) throw ParamError(root.where() + ": a deck with particles needs a 'dem' section");
  const Params dem_p = root.section("dem");
  scene.rng.seed(static_cast<std::uint64_t>(dem_p.integer("seed")));

  std::vector<ContactMaterial> materials;
  for (const Params& m : root.list("materials")) {
    if (std::find(scene.material_names.begin(), scene.material_names.end(), m.string("name")) !=
        scene.material_names.end())
      throw ParamError(m.where("name") + ": material '" + m.string("name") + "' is defined twice");
    scene.material_names.push_back(m.string("name"));
    materials.push_back({m.real("density"), m.real("young"), m.real("poisson"), m.real("restitution"),
                         m.real("friction"), m.real("rolling_friction")});
  }
  if (materials.empty()) throw ParamError(root.where() + ": a deck with particles needs 'materials'");

  const Params domain = root.section("domain");
  Box box;
  box.lower = vec3(domain.reals("lower"));
  box.upper = vec3(domain.reals("upper"));
  if (!(box.lower.x < box.upper.x && box.lower.y < box.upper.y && box.lower.z < box.upper.z))
    throw ParamError(domain.where("upper") + ": every component must exceed domain.lower");
  for (const auto& d : domain.strings("periodic")) box.periodic[static_cast<std::size_t>(d[0] - 'x')] = true;

  std::vector<dem::Wall> walls;
  for (const Params& w : root.list("walls")) {
    auto made = make_walls(w, scene.material_names, scene, walls.size());
    walls.insert(walls.end(), made.begin(), made.end());
  }

  // Before anything is inserted: the particles' arrays with their neighbour
  // lists (the state, ~250 B, and ~6 candidate pairs of ~300 B each: a
  // lower bound, so only the impossible is refused).
  constexpr double kBytesPerParticle = 2000.0;
  double particles_so_far = 0.0;
  for (const Params& g : root.list("particles")) {
    particles_so_far += static_cast<double>(g.integer("count"));
    try {
      io::check_memory(io::CsvWriter::number(particles_so_far) + " particles",
                       kBytesPerParticle * particles_so_far);
    } catch (const std::invalid_argument& e) {
      throw ParamError(g.where("count") + ": " + e.what());
    }
  }

  // Shapes, masses and the Rayleigh time over all groups.
  dem::ShapeTable shapes;
  double t_rayleigh = INFINITY, largest_volume_radius = 0.0;
  for (const Params& g : root.list("particles")) {
    const auto ax = g.reals("semi_axes"), n = g.reals("blockiness");
    const geometry::SuperQuadric q{ax[0], ax[1], ax[2], n[0], n[1]};
    Scene::Pour pour;
    pour.group = g;
    try {
      pour.shape = shapes.add(q);
    } catch (const std::invalid_argument& e) {
      throw ParamError(g.where("semi_axes") + ": " + e.what());
    }
    pour.material = material_index(scene.material_names, g, "material");
    const ContactMaterial& mat = materials[static_cast<std::size_t>(pour.material)];
    const auto& props = shapes.properties[static_cast<std::size_t>(pour.shape)];
    pour.mass = mat.density * props.volume;
    pour.inertia = mat.density * props.inertia;
    pour.colour = static_cast<int>(g.integer("colour"));
    t_rayleigh = std::min(t_rayleigh,
                          dem::rayleigh_time(dem::rayleigh_diameter(q), mat.density, mat.young, mat.poisson));
    largest_volume_radius = std::max(largest_volume_radius, 0.5 * props.dv);
    const Params region = g.section("region");
    pour.request.lower = vec3(region.reals("lower"));
    pour.request.upper = vec3(region.reals("upper"));
    pour.request.count = static_cast<std::size_t>(g.integer("count"));
    pour.request.bounding_radius = props.bounding_radius;
    pour.request.random_orientation = g.string("orientation") == "random";
    const auto qv = g.reals("quaternion");
    pour.request.orientation = normalized(Quat{qv[0], qv[1], qv[2], qv[3]});
    pour.request.velocity = vec3(g.reals("velocity"));
    pour.remaining = pour.request.count;
    pour.interval = g.string("insertion") == "pour" ? g.real("pour_interval") : 0.0;
    scene.pours.push_back(pour);
  }
  scene.rayleigh_time = t_rayleigh;

  dem::DemOptions options;
  const double alpha = dem_p.real("rayleigh_fraction");
  options.dt = dem_p.real("dt") > 0.0 ? dem_p.real("dt") : alpha * t_rayleigh;
  options.gravity = vec3(dem_p.reals("gravity"));
  // The skin is how far particles may move between rebuilds, so it scales
  // with their size, d_v / 2, not with the bounding sphere of an elongated
  // one: a rotation that moves a surface by more expires the list anyway
  // (CellListBroadPhase::needs_rebuild). For the AR-2 bench bed 0.5 mm
  // instead of 0.79 mm: 18% fewer candidates, 1.15-1.29 -> 1.40-1.44 M
  // particle-steps/s, three more rebuilds per 1000 steps (bench/dem/RESULTS.md).
  options.skin = dem_p.real("skin_fraction") * largest_volume_radius;
  options.box = box;
  options.sort_every_rebuilds = dem_p.integer("sort_every_rebuilds");
  options.sort_min_particles = static_cast<std::size_t>(dem_p.integer("sort_min_particles"));
  options.delete_below_z = dem_p.real("delete_below_z") > -1e29 ? dem_p.real("delete_below_z")
                                                                : -std::numeric_limits<double>::infinity();

  if (root.has("gas")) build_gas(root, registry, box, options.dt, scene);

  // A restart, or a settled bed from another run (dem.initial_state): the
  // checkpoint's particles, contact history and clock; nothing is inserted.
  // The solver's constructor recomputes forces and history; both are put
  // back from the checkpoint so the continuation is bit for bit.
  if (const io::CheckpointData* from = restart ? restart : settled) {
    if (settled) check_initial_state(settled->particles, shapes, materials, dem_p);
    for (auto& pour : scene.pours) pour.remaining = 0;
    const dem::ParticleState& saved = from->particles;
    Kokkos::View<Vec3*> force("force", saved.size()), torque("torque", saved.size());
    Kokkos::deep_copy(force, saved.force);
    Kokkos::deep_copy(torque, saved.torque);
    auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), saved.id);
    for (std::size_t i = 0; i < ids.extent(0); ++i)
      scene.next_id = std::max<std::int64_t>(scene.next_id, ids(i) + 1);
    auto law = registry.create<ContactLaw>("contact", root.section("contact"));
    scene.solver = std::make_unique<dem::DemSolver>(saved, shapes, materials, std::move(law), walls, options);
    Kokkos::deep_copy(scene.solver->state().force, force);
    Kokkos::deep_copy(scene.solver->state().torque, torque);
    scene.solver->restore_history(*from);
    scene.solver->set_clock(from->time, from->step);
    if (restart) {
      std::istringstream rng(restart->rng_state);
      rng >> scene.rng;
    }
    return scene;
  }

  // The first insertion: every fill group, and the first layer of pours.
  std::vector<Vec3> centres;
  std::vector<double> radii;
  dem::ParticleState initial;
  std::vector<dem::ParticleState> batches;
  for (auto& pour : scene.pours) {
    std::vector<dem::InsertedParticle> placed;
    try {
      placed = dem::insert_random(pour.request, centres, radii, scene.rng, pour.interval == 0.0);
    } catch (const dem::InsertionError& e) {
      throw ParamError(pour.group.where("count") + ": " + e.what());
    }
    for (const auto& p : placed) {
      centres.push_back(p.position);
      radii.push_back(pour.request.bounding_radius);
    }
    pour.remaining -= placed.size();
    pour.next = pour.interval;
    batches.push_back(new_particles(placed, pour, pour.request.velocity, scene.next_id));
  }
  std::size_t total = 0;
  for (const auto& b : batches) total += b.size();
  initial.resize(total);
  {
    std::size_t offset = 0;
    for (const auto& b : batches) {
      const auto range = std::make_pair(offset, offset + b.size());
      Kokkos::deep_copy(Kokkos::subview(initial.position, range), b.position);
      Kokkos::deep_copy(Kokkos::subview(initial.velocity, range), b.velocity);
      Kokkos::deep_copy(Kokkos::subview(initial.orientation, range), b.orientation);
      Kokkos::deep_copy(Kokkos::subview(initial.mass, range), b.mass);
      Kokkos::deep_copy(Kokkos::subview(initial.inertia, range), b.inertia);
      Kokkos::deep_copy(Kokkos::subview(initial.shape, range), b.shape);
      Kokkos::deep_copy(Kokkos::subview(initial.material, range), b.material);
      Kokkos::deep_copy(Kokkos::subview(initial.colour, range), b.colour);
      Kokkos::deep_copy(Kokkos::subview(initial.id, range), b.id);
      offset += b.size();
    }
  }
  auto law = registry.create<ContactLaw>("contact", root.section("contact"));
  scene.solver = std::make_unique<dem::DemSolver>(initial, shapes, materials, std::move(law), walls, options);
  return scene;
}

// Pours in a row that placed nothing before a pour is given up as impossible.
constexpr int kMaxIdlePours = 20;

// Inserts the pours that are due; returns how many particles are still to come.
std::size_t pour_due(Scene& scene) {
  std::size_t pending = 0;
  dem::DemSolver& solver = *scene.solver;
  std::vector<Vec3> centres;
  std::vector<double> radii;
  bool have_occupied = false;
  for (auto& pour : scene.pours) {
    if (pour.remaining > 0 && solver.time() >= pour.next) {
      if (!have_occupied) {
        occupied(&solver, solver.shapes(), centres, radii);
        have_occupied = true;
      }
      dem::InsertionRequest request = pour.request;
      request.count = pour.remaining;
      const auto placed = dem::insert_random(request, centres, radii, scene.rng, false);
      for (const auto& p : placed) {
        centres.push_back(p.position);
        radii.push_back(request.bounding_radius);
      }
      pour.remaining -= placed.size();
      pour.next = solver.time() + pour.interval;
      // A region that stays full would make the fill phase run for ever.
      pour.idle_rounds = placed.empty() ? pour.idle_rounds + 1 : 0;
      if (pour.idle_rounds >= kMaxIdlePours)
        throw ParamError(
            pour.group.where("count") + ": " + std::to_string(pour.remaining) + " of " +
            std::to_string(pour.request.count) + " particles could not be poured: the region took none in " +
            std::to_string(kMaxIdlePours) + " pours in a row (t = " + std::to_string(solver.time()) +
            " s); enlarge the region or lower the count");
      if (!placed.empty()) solver.add_particles(new_particles(placed, pour, request.velocity, scene.next_id));
    }
    pending += pour.remaining;
  }
  return pending;
}

double rms_speed(const dem::DemSolver& solver) {
  const auto v = solver.state().velocity;
  const std::size_t n = v.extent(0);
  if (n == 0) return 0.0;
  double sum = 0.0;
  Kokkos::parallel_reduce(
      "sqdem::sim::rms_speed", n, KOKKOS_LAMBDA(const int i, double& s) { s += norm2(v(i)); }, sum);
  return std::sqrt(sum / static_cast<double>(n));
}

// Replicated particles (several MPI ranks): every rank must hold the same
// state bit for bit. A hash of the raw bits of positions and velocities,
// compared over the ranks; a mismatch means a rank-dependent code path.
void check_replicas(const dem::DemSolver& solver, double time) {
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks == 1) return;
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver.state().position);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver.state().velocity);
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a
  auto mix = [&](double d) {
    std::uint64_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    hash = (hash ^ bits) * 1099511628211ull;
  };
  for (std::size_t i = 0; i < x.extent(0); ++i)
    for (const Vec3& a : {x(i), v(i)}) mix(a.x), mix(a.y), mix(a.z);
  unsigned long long low = hash, high = hash;
  MPI_Allreduce(MPI_IN_PLACE, &low, 1, MPI_UNSIGNED_LONG_LONG, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &high, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
  if (low != high)
    throw std::runtime_error("the particle replicas of the " + std::to_string(ranks) +
                             " MPI ranks differ at t = " + std::to_string(time) +
                             " s (a rank-dependent code path; please report it); run on one rank");
}

// A checkpoint signal seen by any rank stops all of them at the same step.
bool stop_requested() {
  int flag = io::checkpoint_requested() ? 1 : 0, ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks > 1) MPI_Allreduce(MPI_IN_PLACE, &flag, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return flag != 0;
}

// Stops the run after the checkpoint a signal asked for.
[[noreturn]] void interrupted(io::Log& log, const io::RunDirectory& run, const std::filesystem::path& path) {
  log.line("signal " + std::to_string(io::checkpoint_signal()) + ": checkpoint " + path.string() +
           "; continue with: sqdem run DECK --out " + run.path().string() + " --restart");
  throw RunInterrupted("interrupted by signal " + std::to_string(io::checkpoint_signal()) +
                       "; checkpoint written to " + path.string());
}

// Copies `from` to `to` without the rows whose first column (time) is past
// `until`, then removes `from` (a restart keeps an observer's earlier rows).
void keep_rows_until(const std::filesystem::path& from, const std::filesystem::path& to, double until) {
  {
    std::ifstream in(from);
    std::ofstream out(to.string() + ".tmp", std::ios::trunc);
    std::string line;
    for (int k = 0; std::getline(in, line); ++k) {
      if (in.eof()) break;  // a row cut off by a kill
      char* end = nullptr;
      const double t = std::strtod(line.c_str(), &end);
      if (k >= 1 && line[0] != '#' && end != line.c_str() && t > until) break;
      out << line << "\n";
    }
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + to.string() + ".tmp");
  }
  std::filesystem::rename(to.string() + ".tmp", to);
  std::filesystem::remove(from);
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

// Coupled-step statistics summed over the main phase (summary.json `dem.coupling`).
struct CouplingTotals {
  long gas_steps = 0, pressure_iterations = 0, floored_cells = 0, outside_points = 0;
  double max_mass_residual = 0.0, max_cfl = 0.0, max_drag_number = 0.0, min_voidage = 1.0;
  double max_momentum_imbalance = 0.0;  // |sum f_particles - sum F_gas| / |sum f_particles|
  bool warned_cfl = false, warned_drag = false, warned_floor = false;
  void add(const coupling::CouplingStepStats& st) {
    ++gas_steps;
    pressure_iterations += st.gas.pressure_iterations;
    floored_cells += st.floored_cells;
    outside_points = std::max(outside_points, st.outside_points);
    max_mass_residual = std::max(max_mass_residual, st.gas.mass_residual);
    max_cfl = std::max(max_cfl, st.gas.cfl);
    max_drag_number = std::max(max_drag_number, st.max_drag_number);
    min_voidage = std::min(min_voidage, st.min_voidage);
    const double scale = norm(st.drag_on_particles);
    if (scale > 0.0)
      max_momentum_imbalance =
          std::max(max_momentum_imbalance, norm(st.drag_on_particles - st.drag_from_gas) / scale);
  }
  YAML::Node summary(const coupling::CfdDemCoupler& c, const gas::GasSolver& g) const {
    YAML::Node n;
    n["gas_steps"] = gas_steps;
    n["gas_dt_s"] = g.options().dt;
    n["dem_steps_per_gas_step"] = c.options().dem_steps_per_gas_step;
    n["grid"] = std::vector<int>{g.grid().nx(), g.grid().ny(), g.grid().nz()};
    n["mean_pressure_iterations"] =
        gas_steps > 0 ? static_cast<double>(pressure_iterations) / static_cast<double>(gas_steps) : 0.0;
    n["max_mass_residual_per_s"] = max_mass_residual;
    n["max_cfl"] = max_cfl;
    n["min_voidage"] = min_voidage;
    n["floored_cell_steps"] = floored_cells;
    n["max_dpvm_points_outside"] = outside_points;
    n["max_drag_number"] = max_drag_number;
    n["max_relative_momentum_imbalance"] = max_momentum_imbalance;
    YAML::Node t;
    t["dem_s"] = c.timers().dem;
    t["coupling_s"] = c.timers().coupling;
    t["gas_s"] = c.timers().gas;
    n["timers"] = t;
    n["gas_step_split"] = gas_step_split(g);
    return n;
  }
  // The gas step's parts summed over the main phase, per step and per cell
  // (GasSolver::timers()): where a gas step's time goes.
  static YAML::Node gas_step_split(const gas::GasSolver& g) {
    const gas::GasTimers& tm = g.timers();
    const double steps = static_cast<double>(std::max(tm.steps, 1L));
    const double cells = static_cast<double>(g.grid().num_global_cells());
    YAML::Node n;
    n["steps"] = tm.steps;
    n["cells"] = g.grid().num_global_cells();
    n["us_per_cell_step"] = 1e6 * tm.sum.total_s / steps / cells;
    n["mean_momentum_sweeps"] = static_cast<double>(tm.momentum_sweeps) / steps;
    YAML::Node s;
    s["total_s"] = tm.sum.total_s;
    s["explicit_terms_s"] = tm.sum.explicit_terms_s;
    s["momentum_predictor_s"] = tm.sum.momentum_predictor_s;
    s["corrector_update_s"] = tm.sum.corrector_update_s;
    s["pressure_assembly_s"] = tm.sum.pressure_assembly_s;
    s["pressure_setup_s"] = tm.sum.pressure_setup_s;
    s["pressure_iterate_s"] = tm.sum.pressure_iterate_s;
    s["ghost_fill_s"] = tm.sum.ghost_fill_s;
    s["bookkeeping_s"] = tm.sum.bookkeeping_s;
    n["seconds"] = s;
    for (std::size_t c = 0; c < tm.per_corrector.size(); ++c) {
      const auto& pc = tm.per_corrector[c];
      const double k = static_cast<double>(std::max(pc.solves, 1L));
      YAML::Node p;
      p["solves"] = pc.solves;
      p["mean_iterations"] = static_cast<double>(pc.iterations) / k;
      p["hierarchy_rebuilds"] = pc.rebuilds;
      p["setup_s"] = pc.setup_s;
      p["iterate_s"] = pc.iterate_s;
      p["us_per_cell_solve"] = 1e6 * (pc.setup_s + pc.iterate_s) / k / cells;
      n["pressure_solves"].push_back(p);
    }
    return n;
  }
  // One log line of the split (ms per gas step).
  static std::string gas_step_line(const gas::GasSolver& g) {
    const gas::GasTimers& tm = g.timers();
    const double ms = 1e3 / static_cast<double>(std::max(tm.steps, 1L));
    const double cells = static_cast<double>(g.grid().num_global_cells());
    auto f = [](double v, int d) {
      std::ostringstream o;
      o.setf(std::ios::fixed);
      o.precision(d);
      o << v;
      return o.str();
    };
    std::string line = "gas: " + std::to_string(tm.steps) + " steps, " + f(tm.sum.total_s * ms, 2) +
                       " ms/step = " + f(1e3 * tm.sum.total_s * ms / cells, 2) + " us/cell/step (explicit " +
                       f(tm.sum.explicit_terms_s * ms, 2) + ", predictor " +
                       f(tm.sum.momentum_predictor_s * ms, 2) + " ms in " +
                       f(static_cast<double>(tm.momentum_sweeps) / std::max(tm.steps, 1L), 1) +
                       " sweeps, correctors " + f(tm.sum.corrector_update_s * ms, 2) + ", assembly " +
                       f(tm.sum.pressure_assembly_s * ms, 2);
    for (std::size_t c = 0; c < tm.per_corrector.size(); ++c) {
      const auto& pc = tm.per_corrector[c];
      const double k = static_cast<double>(std::max(pc.solves, 1L));
      line += ", solve " + std::to_string(c + 1) + " setup " + f(1e3 * pc.setup_s / k, 2) + " + iterate " +
              f(1e3 * pc.iterate_s / k, 2) + " ms (" + f(static_cast<double>(pc.iterations) / k, 1) + " its)";
    }
    line += ", ghosts " + f(tm.sum.ghost_fill_s * ms, 2) + ", bookkeeping " +
            f(tm.sum.bookkeeping_s * ms, 2) + " ms)";
    return line;
  }
};

namespace {

// The first key path where two resolved decks differ, with both values, or
// "" when they agree. Keys that do not change the physics of a continued
// run are left out: the case name and description, output intervals,
// observers, dem.end_time (a run may be extended) and the blow-up guard.
std::string first_difference(const YAML::Node& a, const YAML::Node& b, const std::string& path) {
  static const std::set<std::string> ignored = {"name",       "description",  "output",   "observers",
                                                "drag_study", "dem.end_time", "dem.guard"};
  if (ignored.count(path)) return "";
  auto shown = [](const YAML::Node& n) {
    if (!n.IsDefined() || n.IsNull()) return std::string("(absent)");
    YAML::Emitter e;
    e << YAML::Flow << n;
    return std::string(e.c_str());
  };
  auto child = [&](const std::string& key) { return path.empty() ? key : path + "." + key; };
  if (a.IsMap() && b.IsMap()) {
    std::set<std::string> keys;
    for (const auto& kv : a) keys.insert(kv.first.Scalar());
    for (const auto& kv : b) keys.insert(kv.first.Scalar());
    for (const auto& k : keys) {
      const std::string d = first_difference(a[k], b[k], child(k));
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a.IsSequence() && b.IsSequence() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d = first_difference(a[i], b[i], child(std::to_string(i)));
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a.IsScalar() && b.IsScalar() && a.Scalar() == b.Scalar()) return "";
  if (!a.IsDefined() && !b.IsDefined()) return "";
  return path + " is " + shown(a) + " in the checkpoint's deck but " + shown(b) + " now";
}

// A restart continues the checkpointed run only with the deck it ran; a
// change of anything physical (a count, a density, a time step) is refused.
void refuse_other_physics(const io::CheckpointData& checkpoint, const Params& root, const std::string& file) {
  if (checkpoint.deck.empty()) return;  // written before checkpoints kept their deck
  YAML::Emitter e;
  e << root.node();
  const std::string d = first_difference(YAML::Load(checkpoint.deck), YAML::Load(e.c_str()), "");
  if (!d.empty())
    throw std::runtime_error("--restart: " + file + " was written by a run of another deck: " + d +
                             ". That changes the physics; run the changed deck from the start into another "
                             "--out (output intervals, observers and dem.end_time may change)");
}

}  // namespace

struct PreparedDemScene {
  Scene scene;
  std::vector<std::unique_ptr<Observer>> observers;
  std::optional<io::CheckpointData> restart;
  std::optional<io::CheckpointData> initial;  // dem.initial_state: a bed settled by another run
};

std::shared_ptr<PreparedDemScene> prepare_dem_scene(const Params& root, Registry& registry,
                                                    const std::string& restart_from) {
  auto prepared = std::make_shared<PreparedDemScene>();
  if (!restart_from.empty()) {
    prepared->restart = io::read_checkpoint(restart_from);
    refuse_other_physics(*prepared->restart, root, restart_from);
  }
  const Params dem_p = root.section("dem");
  if (!prepared->restart && dem_p.has("initial_state")) {
    const auto file = initial_state_file(dem_p);
    try {
      prepared->initial = io::read_checkpoint(file);
    } catch (const std::exception& e) {
      throw ParamError(dem_p.where("initial_state") + ": " + e.what());
    }
  }
  prepared->scene = build_scene(root, registry, prepared->restart ? &*prepared->restart : nullptr,
                                prepared->initial ? &*prepared->initial : nullptr);
  const auto observers = root.list("observers");
  // Observers are sampled after whole main steps (a coupled step in a CFD-DEM
  // scene); each checks its parameters against that step and the box.
  const Scene& scene = prepared->scene;
  const double main_dt = scene.gas ? scene.gas->options().dt : scene.solver->dt();
  std::map<std::string, std::string> names;  // observer name -> where it was given
  for (const Params& o : observers) {
    prepared->observers.push_back(registry.create<Observer>("observer", o));
    const Observer& made = *prepared->observers.back();
    // Its name becomes monitors/<name>.csv and a summary key.
    const std::string name = made.name();
    const std::string where = o.has("name") ? o.where("name") : o.where("model");
    if (!io::is_plain_name(name))
      throw ParamError(
          where + ": observer name '" + name +
          "' must be a plain name (letters, digits, '_', '-', '.'; not starting with '.' or '-'): "
          "it names its file in monitors/");
    if (!names.emplace(name, where).second)
      throw ParamError(where + ": two observers are called '" + name + "' (the other at " + names[name] +
                       "); give one a different 'name:' so their outputs do not overwrite each other");
    if (made.needs_gas() && !scene.gas)
      throw ParamError(o.where("model") + ": observer '" + o.string("model") +
                       "' samples the gas phase, but the deck has no 'gas' section");
    made.check_scene(ObserverScene{scene.solver->options().box, main_dt});
  }
  return prepared;
}

YAML::Node run_dem_scene(PreparedDemScene& prepared, const Params& root, io::RunDirectory& run) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  Scene& scene = prepared.scene;
  auto& observers = prepared.observers;
  dem::DemSolver& solver = *scene.solver;
  const Params dem_p = root.section("dem"), out_p = root.section("output");
  const double dt = solver.dt();
  auto& log = run.log();
  log.line("DEM: " + std::to_string(solver.state().size()) + " particles placed, dt = " +
           io::CsvWriter::number(dt) + " s = " + fixed(dt / scene.rayleigh_time, 3) +
           " of the Rayleigh time " + io::CsvWriter::number(scene.rayleigh_time) + " s (eq. 22)");
  if (dem_p.real("dt") > 0.5 * scene.rayleigh_time)
    log.line("WARNING: " + dem_p.where("dt") + " = " + io::CsvWriter::number(dem_p.real("dt")) +
             " s exceeds the safe limit 0.5 x Rayleigh time = " +
             io::CsvWriter::number(0.5 * scene.rayleigh_time) + " s; contacts may gain energy");

  const bool restarting = prepared.restart.has_value();
  // A checkpoint written while filling or settling carries the fill schedule;
  // one of the main phase carries main_schedule.
  const io::ExtraArray* fill_schedule = restarting ? prepared.restart->find_extra("fill_schedule") : nullptr;
  const io::ExtraArray* main_schedule = restarting ? prepared.restart->find_extra("main_schedule") : nullptr;
  if (restarting && !fill_schedule && !main_schedule)
    throw std::runtime_error("the checkpoint has neither a fill nor a main-phase schedule");
  // One main step: a DEM step, or a coupled step (one gas step and its DEM sub-steps).
  const double main_dt = scene.gas ? scene.gas->options().dt : dt;
  const double end_time = dem_p.real("end_time");
  const long main_steps = static_cast<long>(std::ceil(end_time / main_dt - 1e-9));
  if (main_schedule && static_cast<long>(main_schedule->as_doubles().at(1)) >= main_steps)
    throw RunComplete("the checkpoint at step " + std::to_string(solver.steps()) +
                      " is the end of the main phase (" + dem_p.where("end_time") + " = " +
                      io::CsvWriter::number(end_time) +
                      " s): nothing to continue; the run's results are left as they are");
  io::CsvWriter monitor(run.monitor_path("dem"),
                        {"time", "phase", "particles", "kinetic_translational", "kinetic_rotational",
                         "contacts", "wall_contacts", "rms_speed", "momentum_z", "wall_impulse_z"},
                        {"s", "-", "-", "J", "J", "-", "-", "m/s", "kg m/s", "N s"}, restarting,
                        restarting ? solver.time() + 0.5 * dt : std::numeric_limits<double>::infinity());
  const double monitor_interval = out_p.real("monitor_interval");
  const double progress_interval = out_p.real("progress_interval");
  double next_monitor = 0.0;
  auto last_progress = Clock::now();
  long particle_steps = 0;
  auto write_monitor = [&](const char* phase) {
    check_replicas(solver, solver.time());
    monitor.row({io::CsvWriter::number(solver.time()), phase, std::to_string(solver.state().size()),
                 io::CsvWriter::number(solver.translational_energy()),
                 io::CsvWriter::number(solver.rotational_energy()), std::to_string(solver.contacts()),
                 std::to_string(solver.wall_contacts()), io::CsvWriter::number(rms_speed(solver)),
                 io::CsvWriter::number(solver.momentum().z), io::CsvWriter::number(solver.wall_impulse().z)});
  };

  // Checkpoints: the state at the top of a loop iteration of its phase, with
  // that phase's schedule, so the restarted run enters the same iteration.
  const std::string deck_text = [&] {
    YAML::Emitter e;
    e << root.node();
    return std::string(e.c_str());
  }();
  std::unique_ptr<coupling::CfdDemCoupler> coupler;
  auto checkpoint_to = [&](const std::filesystem::path& path, io::ExtraArray schedule) {
    io::CheckpointData c;
    c.particles = solver.state();
    c.time = solver.time();
    c.step = solver.steps();
    std::ostringstream rng;
    rng << scene.rng;
    c.rng_state = rng.str();
    c.deck = deck_text;
    c.extras = solver.history();
    c.extras.push_back(std::move(schedule));
    if (coupler)
      for (auto& a : scene.gas->checkpoint_state()) c.extras.push_back(std::move(a));
    io::write_checkpoint(path, c);
    return path;
  };

  // The blow-up guard: the DEM step flags centres through walls and absurd
  // coordinates, the integrator non-finite states, and check_blow_up() speeds
  // and overlaps beyond the scene's limits. The run stops with the step,
  // the particles and the likely cause, after a last checkpoint (for a look
  // at the state, never picked by --restart) and with its monitors on disk.
  const BlowUpGuardLimits guard = blow_up_guard_limits(root);
  double max_drag_number = 0.0;  // of the coupled steps so far
  auto blew_up = [&](const std::string& what, const char* phase, long step) {
    if (coupler) max_drag_number = std::max(max_drag_number, coupler->last_drag_number());
    std::string cause = "dt = " + io::CsvWriter::number(dt) + " s is " + fixed(dt / scene.rayleigh_time, 3) +
                        " of the Rayleigh time " + io::CsvWriter::number(scene.rayleigh_time) + " s (eq. 22)";
    if (dt > 0.5 * scene.rayleigh_time)
      cause = "the time step: " + cause + ", above the safe 0.5; lower dem.dt (" + dem_p.where("dt") +
              "), or set it to 0 for rayleigh_fraction x the Rayleigh time";
    else if (max_drag_number > 1.0)
      cause = "stiff drag: the drag number dt_g K / m reached " + fixed(max_drag_number, 2) +
              " (> 1: the explicit drag over a gas step is unstable); lower the gas step (" + cause + ")";
    else
      cause = "not the DEM step (" + cause + "); check the velocities, walls and materials of the deck";
    std::string saved;
    try {
      const auto path = run.path() / "checkpoints" / ("blown_up_" + std::to_string(solver.steps()) + ".h5");
      checkpoint_to(path, io::ExtraArray::doubles("blown_up", {1}, {solver.time()}));
      saved = "; its state is in " + path.string();
    } catch (const std::exception& e) {
      saved = "; its state could not be saved: " + std::string(e.what());
    }
    const std::string message = "blow-up in the " + std::string(phase) + " phase at step " +
                                std::to_string(step) + ": " + what + ". Likely cause: " + cause + saved +
                                "; monitors/ holds the rows up to here. The guard is set in dem.guard";
    log.line("ERROR: " + message);
    throw RunBlewUp(message);
  };
  long steps_since_check = 0;
  // For tests of the signal path at a chosen phase: SQDEM_TEST_SIGNAL_AT_STEP=N
  // raises SIGINT once the DEM step count reaches N (as a Ctrl-C then would).
  const char* signal_env = std::getenv("SQDEM_TEST_SIGNAL_AT_STEP");
  long signal_at_step = signal_env ? std::atol(signal_env) : -1;
  auto guarded = [&](auto&& step, const char* phase) {
    if (signal_at_step >= 0 && solver.steps() >= signal_at_step) {
      signal_at_step = -1;
      std::raise(SIGINT);
    }
    try {
      step();
    } catch (const dem::BlowUpError& e) {
      blew_up(e.what(), phase, e.step());
    } catch (const dem::IntegratorError& e) {
      blew_up(e.what(), phase, solver.steps() + 1);
    }
    steps_since_check +=
        scene.gas && std::string(phase) == "main" ? scene.coupling.dem_steps_per_gas_step : 1;
    if (steps_since_check >= guard.check_every) {
      steps_since_check = 0;
      if (auto found = check_blow_up(solver, guard))
        blew_up(found->what + " at t = " + io::CsvWriter::number(solver.time()) + " s", phase,
                solver.steps());
    }
  };
  auto advance = [&](const char* phase) {
    guarded([&] { solver.step(); }, phase);
    particle_steps += static_cast<long>(solver.state().size());
    if (solver.time() >= next_monitor) {
      write_monitor(phase);
      next_monitor += monitor_interval;
    }
  };

  // Fill and settle.
  const Params settle = dem_p.section("settle");
  double settle_time = 0.0;
  std::size_t pending = 0;
  double next_check = settle.real("check_interval");
  double settle_start = INFINITY;
  if (fill_schedule) {
    // [next_monitor, next_check, settle_start, then per pour: remaining, next]
    const auto& v = fill_schedule->as_doubles();
    if (v.size() != 3 + 2 * scene.pours.size())
      throw std::runtime_error("the checkpoint's fill schedule does not match the deck's particle groups");
    next_monitor = v[0];
    next_check = v[1];
    settle_start = v[2];
    for (std::size_t k = 0; k < scene.pours.size(); ++k) {
      scene.pours[k].remaining = static_cast<std::size_t>(v[3 + 2 * k]);
      scene.pours[k].next = v[4 + 2 * k];
    }
    log.line("restarted in the fill/settle phase from the checkpoint at t = " + fixed(solver.time(), 6) +
             " s, step " + std::to_string(solver.steps()));
  }
  for (const auto& p : scene.pours) pending += p.remaining;
  if (prepared.initial) {
    settle_time = solver.time();
    log.line("settled bed from " + dem_p.string("initial_state") + ": " +
             std::to_string(solver.state().size()) + " particles at t = " + fixed(settle_time, 4) +
             " s, rms speed " + io::CsvWriter::number(rms_speed(solver)) + " m/s");
  } else if (fill_schedule || (!restarting && (pending > 0 || settle.boolean("enabled")))) {
    const double max_time = settle.real("max_time");
    while (true) {
      if (stop_requested()) {
        std::vector<double> v{next_monitor, next_check, settle_start};
        for (const auto& p : scene.pours) v.insert(v.end(), {static_cast<double>(p.remaining), p.next});
        const std::size_t size = v.size();
        const auto path = checkpoint_to(io::checkpoint_path(run.path(), solver.steps()),
                                        io::ExtraArray::doubles("fill_schedule", {size}, std::move(v)));
        interrupted(log, run, path);
      }
      advance("fill");
      if (pending > 0) {
        pending = pour_due(scene);
        if (pending == 0) settle_start = solver.time();
      } else if (!std::isfinite(settle_start)) {
        settle_start = solver.time();
      }
      const double t = solver.time();
      if (std::chrono::duration<double>(Clock::now() - last_progress).count() > progress_interval) {
        last_progress = Clock::now();
        log.line("fill/settle: t = " + fixed(t, 4) + " s, " + std::to_string(solver.state().size()) +
                 " particles (" + std::to_string(pending) + " to pour), rms speed " +
                 fixed(rms_speed(solver), 5) + " m/s");
      }
      if (pending > 0 || t < next_check) continue;
      next_check = t + settle.real("check_interval");
      if (!settle.boolean("enabled")) break;
      const double v = rms_speed(solver);
      if (v < settle.real("speed_threshold")) break;
      if (t - settle_start > max_time) {
        log.line("WARNING: " + settle.where("max_time") + ": not settled after " + fixed(max_time, 3) +
                 " s (rms speed " + io::CsvWriter::number(v) + " m/s); starting the main phase anyway");
        break;
      }
    }
    settle_time = solver.time();
    log.line("settled at t = " + fixed(settle_time, 4) + " s, rms speed " +
             io::CsvWriter::number(rms_speed(solver)) + " m/s");
  }

  // Main phase: orifices open at their times; observers sample.
  auto restored = [&](const char* name, std::size_t k) {
    const io::ExtraArray* a = prepared.restart->find_extra(name);
    if (!a) throw std::runtime_error(std::string("checkpoint lacks '") + name + "'");
    return a->as_doubles().at(k);
  };
  const bool main_restart = main_schedule != nullptr;
  const double t0 = main_restart ? restored("main_schedule", 0) : solver.time();
  const long first_step = main_restart ? static_cast<long>(restored("main_schedule", 1)) : 0;
  if (main_restart) {
    next_monitor = restored("main_schedule", 2);
    log.line("restarted from the checkpoint at t = " + fixed(solver.time(), 6) + " s, step " +
             std::to_string(solver.steps()) + "; observers start again from here");
    // Earlier observer output is kept beside the new one, never overwritten,
    // up to the checkpoint's time (its first column is main-phase time).
    for (auto& o : observers) {
      const auto csv = run.monitor_path(o->name());
      if (std::filesystem::exists(csv))
        keep_rows_until(csv, run.monitor_path(o->name() + ".before-step-" + std::to_string(solver.steps())),
                        solver.time() - t0 + 0.5 * dt);
    }
  }
  for (const auto& [wall, open_at] : scene.orifices) solver.walls()[wall].orifice_open_time = t0 + open_at;
  for (auto& o : observers) o->start(run);
  // CFD-DEM: the gas clock starts with the main phase (inlet schedules are
  // in main-phase time), from the settled bed's voidage.
  std::unique_ptr<io::CsvWriter> coupling_monitor;
  std::unique_ptr<gas::GasFieldWriter> fields;
  CouplingTotals totals;
  if (scene.gas) {
    // A restart takes the gas state from the checkpoint (the particles'
    // drag and pressure forces come back with the DEM history).
    if (main_restart)
      scene.gas->restore_state(*prepared.restart);
    else
      scene.gas->set_time(0.0);
    coupler = std::make_unique<coupling::CfdDemCoupler>(*scene.gas, solver, scene.drag, scene.coupling);
    if (!main_restart) coupler->initialise();
    const auto& g = scene.gas->grid();
    log.line("CFD-DEM: grid " + std::to_string(g.nx()) + " x " + std::to_string(g.ny()) + " x " +
             std::to_string(g.nz()) + ", gas dt = " + std::to_string(scene.coupling.dem_steps_per_gas_step) +
             " x DEM dt = " + io::CsvWriter::number(scene.gas->options().dt) + " s, drag '" +
             root.section("coupling").section("drag").string("model") + "', DPVM " +
             std::to_string(scene.coupling.sub_boxes[0]) + "x" + std::to_string(scene.coupling.sub_boxes[1]) +
             "x" + std::to_string(scene.coupling.sub_boxes[2]) + " sub-boxes" +
             (scene.coupling.move_particles ? "" : ", particles held fixed"));
    coupling_monitor = std::make_unique<io::CsvWriter>(
        run.monitor_path("coupling"),
        std::vector<std::string>{"time", "gas_dt", "cfl", "pressure_iterations", "momentum_sweeps",
                                 "mass_residual", "min_voidage", "floored_cells", "max_drag_number",
                                 "drag_on_particles_z", "drag_from_gas_z", "inlet_superficial_velocity_z"},
        std::vector<std::string>{"s", "s", "-", "-", "-", "1/s", "-", "-", "-", "N", "N", "m/s"},
        main_restart,
        main_restart ? scene.gas->time() + 0.5 * scene.gas->options().dt
                     : std::numeric_limits<double>::infinity());
    if (out_p.real("snapshot_interval") > 0.0) {
      // After a restart the fields written before stay in fields.xmf (they
      // share the particle snapshots' steps and times).
      std::vector<std::pair<long, double>> earlier;
      if (main_restart)
        for (const auto& e : io::list_snapshots(run.path()))
          if (std::filesystem::exists(run.path() / "fields" / ("fields_" + std::to_string(e.step) + ".h5")))
            earlier.emplace_back(e.step, e.time);
      fields = std::make_unique<gas::GasFieldWriter>(run.path().string(), earlier);
    }
  }
  std::vector<double> next_sample(observers.size(), main_restart ? solver.time() - t0 : 0.0);
  // Snapshots carry main-phase time, the clock observers see, so that
  // `sqdem analyze` on them reproduces the in-run observers.
  const double snapshot_interval = out_p.real("snapshot_interval");
  std::unique_ptr<io::SnapshotWriter> snapshots;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (snapshot_interval > 0.0 && rank == 0)  // replicas: rank 0 writes the particles
    snapshots = std::make_unique<io::SnapshotWriter>(run.path(), solver.shapes().shapes);
  double next_snapshot = main_restart ? restored("main_schedule", 3) : 0.0;
  const double checkpoint_interval = out_p.real("checkpoint_interval");
  double next_checkpoint = checkpoint_interval;
  if (main_restart) next_checkpoint = restored("main_schedule", 4);
  // The gas state in it includes how the pressure solver reuses its
  // multigrid hierarchy, so writing one changes nothing in the run.
  auto write_checkpoint = [&](long main_step) {
    return checkpoint_to(io::checkpoint_path(run.path(), solver.steps()),
                         io::ExtraArray::doubles("main_schedule", {5},
                                                 {t0, static_cast<double>(main_step), next_monitor,
                                                  next_snapshot, next_checkpoint}));
  };
  auto sample_due = [&]() {
    if (snapshot_interval > 0.0 && solver.time() - t0 >= next_snapshot - 1e-12 * dt) {
      if (snapshots) snapshots->write(solver.state(), solver.time() - t0, solver.steps());
      if (fields) fields->write(*scene.gas, solver.steps());  // collective: rank 0 writes
      next_snapshot += snapshot_interval;
    }
    bool any = false;
    for (std::size_t k = 0; k < observers.size(); ++k)
      any = any || solver.time() - t0 >= next_sample[k] - 1e-12 * dt;
    if (!any) return;
    ParticleFrameData data = solver.frame();
    data.time = solver.time() - t0;
    ParticleFrame frame = data.frame();
    GasFrame gas_frame;
    if (coupler) {
      gas_frame = coupler->gas_frame();
      frame.gas = &gas_frame;
    }
    for (std::size_t k = 0; k < observers.size(); ++k)
      if (data.time >= next_sample[k] - 1e-12 * dt) {
        observers[k]->sample(frame);
        next_sample[k] += observers[k]->interval();
      }
  };
  // The bed the main phase starts from (the settled bed): a restart point
  // before the first interval, and the dem.initial_state of other runs.
  if (!main_restart && checkpoint_interval > 0.0)
    log.line("checkpoint at the start of the main phase " + write_checkpoint(0).string());
  if (!main_restart) sample_due();
  const auto main_start = Clock::now();
  auto coupled_step = [&]() {
    coupling::CouplingStepStats st;
    guarded([&] { st = coupler->step(); }, "main");
    max_drag_number = std::max(max_drag_number, st.max_drag_number);
    particle_steps += static_cast<long>(st.dem_steps) * static_cast<long>(solver.state().size());
    totals.add(st);
    if (solver.time() >= next_monitor) {
      write_monitor("main");
      next_monitor += monitor_interval;
      const Vec3 u_in = coupler->inlet_superficial_velocity();
      coupling_monitor->row(
          {io::CsvWriter::number(scene.gas->time()), io::CsvWriter::number(st.gas.dt),
           io::CsvWriter::number(st.gas.cfl), std::to_string(st.gas.pressure_iterations),
           std::to_string(st.gas.momentum_sweeps), io::CsvWriter::number(st.gas.mass_residual),
           io::CsvWriter::number(st.min_voidage), std::to_string(st.floored_cells),
           io::CsvWriter::number(st.max_drag_number), io::CsvWriter::number(st.drag_on_particles.z),
           io::CsvWriter::number(st.drag_from_gas.z), io::CsvWriter::number(u_in.z)});
    }
    if (st.gas.cfl > 1.0 && !totals.warned_cfl) {
      totals.warned_cfl = true;
      log.line("WARNING: gas CFL " + fixed(st.gas.cfl, 2) + " > 1 at t = " + fixed(scene.gas->time(), 4) +
               " s (eq. 21); lower " + root.section("gas").section("time").where("dt") +
               " or coupling.dem_steps_per_gas_step");
    }
    if (st.floored_cells > 0 && !totals.warned_floor) {
      totals.warned_floor = true;
      log.line(
          "WARNING: " + std::to_string(st.floored_cells) + " cell(s) below " +
          root.section("coupling").where("voidage_floor") + " = " +
          io::CsvWriter::number(scene.coupling.voidage_floor) + " at t = " + fixed(scene.gas->time(), 4) +
          " s were clamped to it (counted in monitors/coupling.csv floored_cells; the gas grid may be too "
          "fine for the particles)");
    }
    if (st.max_drag_number > 1.0 && !totals.warned_drag) {
      totals.warned_drag = true;
      log.line("WARNING: dt_g K / m = " + fixed(st.max_drag_number, 2) +
               " > 1: the explicit particle drag over a gas step is inaccurate; lower the gas step");
    }
  };
  for (long s = first_step; s < main_steps; ++s) {
    if (coupler)
      coupled_step();
    else
      advance("main");
    sample_due();
    if (checkpoint_interval > 0.0 && solver.time() - t0 >= next_checkpoint - 1e-12 * dt) {
      next_checkpoint += checkpoint_interval;
      log.line("checkpoint " + write_checkpoint(s + 1).string());
    }
    if (stop_requested()) interrupted(log, run, write_checkpoint(s + 1));
    if (std::chrono::duration<double>(Clock::now() - last_progress).count() > progress_interval) {
      last_progress = Clock::now();
      const double done = static_cast<double>(s + 1) / static_cast<double>(main_steps);
      const double elapsed = std::chrono::duration<double>(Clock::now() - main_start).count();
      log.line("main: t = " + fixed(solver.time() - t0, 4) + " / " + fixed(end_time, 4) + " s (" +
               fixed(100.0 * done, 1) + "%), " + fixed(static_cast<double>(s + 1) / elapsed, 0) +
               " steps/s, " + std::to_string(solver.state().size()) + " particles, about " +
               fixed(elapsed * (1.0 / done - 1.0), 0) + " s left");
    }
  }
  write_monitor("main");
  if (checkpoint_interval > 0.0) log.line("final checkpoint " + write_checkpoint(main_steps).string());
  const double main_wall = std::chrono::duration<double>(Clock::now() - main_start).count();
  const double main_particle_steps =
      static_cast<double>(main_steps - first_step) *
      static_cast<double>(coupler ? scene.coupling.dem_steps_per_gas_step : 1) *
      static_cast<double>(solver.state().size());

  YAML::Node summary(YAML::NodeType::Map);
  const double wall_time = std::chrono::duration<double>(Clock::now() - wall_start).count();
  summary["particles_final"] = static_cast<long>(solver.state().size());
  summary["particles_deleted"] = solver.deleted();
  summary["steps"] = solver.steps();
  summary["dt_s"] = dt;
  summary["rayleigh_time_s"] = scene.rayleigh_time;
  summary["settle_time_s"] = settle_time;
  summary["main_phase_s"] = solver.time() - t0;
  summary["particle_steps"] = particle_steps;
  summary["particle_steps_per_s"] = wall_time > 0.0 ? static_cast<double>(particle_steps) / wall_time : 0.0;
  // The main phase alone (what bench/dem compares): no insertion or settling.
  summary["main_wall_time_s"] = main_wall;
  summary["main_particle_steps_per_s"] = main_wall > 0.0 ? main_particle_steps / main_wall : 0.0;
  summary["snapshots"] = snapshots ? static_cast<long>(snapshots->snapshots().size()) : 0L;
  // The final state's deepest contact (what the guard checks; bench/stability reads it).
  summary["max_overlap_fraction"] = solver.max_overlap().fraction;
  const auto& c = solver.counters();
  YAML::Node contact;
  contact["narrow_phase_pairs"] = c.pairs;
  contact["obb_rejects"] = c.obb_rejects;
  contact["newton_solves"] = c.newton_solves;
  contact["mean_newton_iterations"] =
      c.newton_solves > 0 ? static_cast<double>(c.iterations) / static_cast<double>(c.newton_solves) : 0.0;
  contact["separation_certificates"] = c.separation_certificates;
  contact["carried_chords"] = c.carried_chords;
  contact["carried_gaps"] = c.carried_gaps;
  contact["fallbacks"] = c.fallbacks;
  contact["failures"] = c.failures;
  contact["neighbour_rebuilds"] = solver.rebuilds();
  contact["trimmed_rebuilds"] = solver.trimmed_rebuilds();
  contact["trimmed_pairs"] = solver.trimmed_pairs();
  contact["mover_resets"] = solver.mover_resets();
  contact["spatial_sorts"] = solver.spatial_sorts();
  summary["contact"] = contact;
  const auto& tm = solver.timers();
  YAML::Node timers;
  timers["broad_phase_s"] = tm.broad;
  timers["narrow_phase_s"] = tm.narrow;
  timers["forces_s"] = tm.forces;
  timers["integration_s"] = tm.integration;
  summary["timers"] = timers;
  if (coupler) {
    summary["coupling"] = totals.summary(*coupler, *scene.gas);
    log.line(CouplingTotals::gas_step_line(*scene.gas));
  }
  for (auto& o : observers) summary["observers"][o->name()] = o->finish();
  log.line("DEM done: " + std::to_string(solver.steps()) + " steps, " +
           fixed(summary["particle_steps_per_s"].as<double>(), 0) + " particle-steps/s, " +
           std::to_string(c.fallbacks) + " narrow-phase fallbacks, " + std::to_string(c.failures) +
           " failures");
  return summary;
}

}  // namespace sqdem::sim
