// Assembly of a particle scene from a validated deck (scene.hpp): the
// materials, walls and shapes, the DEM solver with the first insertion (or
// the particles of a restart or of dem.initial_state), the pours due later,
// and for a CFD-DEM deck the gas solver, drag law and coupling options; then
// the observers. A restart's deck is checked against the checkpoint's here.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "scene.hpp"
#include "sqdem/coupling/coupling_schema.hpp"
#include "sqdem/dem/time_step.hpp"
#include "sqdem/gas/gas_schema.hpp"
#include "sqdem/io/memory_budget.hpp"
#include "sqdem/io/run_directory.hpp"
#include "sqdem/parallel/id_history.hpp"

namespace sqdem::sim {

namespace {

Vec3 vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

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
void occupied(const dem::ParticleState& particles, const dem::ShapeTable& shapes, const Box& box,
              std::vector<Vec3>& centres, std::vector<double>& radii) {
  centres.clear();
  radii.clear();
  auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particles.position);
  auto shape = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particles.shape);
  double largest = 0.0;
  for (std::size_t i = 0; i < pos.extent(0); ++i) {
    centres.push_back(pos(i));
    radii.push_back(shapes.properties[static_cast<std::size_t>(shape(i))].bounding_radius);
  }
  for (const auto& p : shapes.properties) largest = std::max(largest, p.bounding_radius);
  // Across a periodic face a particle near it is also near the other side.
  // (Without its image, a pour into the paper's bed, periodic in y, placed
  // an ellipsoid over the image of one that straddled the face; the pair was
  // shot apart at 2.8 m/s and the guard stopped the run.)
  dem::add_periodic_images(box, largest, centres, radii);
}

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

  scene.options = options;
  if (root.has("gas")) build_gas(root, registry, box, options.dt, scene);
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);

  // A restart, or a settled bed from another run (dem.initial_state): the
  // checkpoint's particles, contact history and clock; nothing is inserted.
  // A checkpoint of a distributed run keeps the history by particle id
  // (restarts on any rank count); one of a single solver, by its rows.
  if (const io::CheckpointData* from = restart ? restart : settled) {
    if (settled) check_initial_state(settled->particles, shapes, materials, dem_p);
    for (auto& pour : scene.pours) pour.remaining = 0;
    const dem::ParticleState& saved = from->particles;
    auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), saved.id);
    for (std::size_t i = 0; i < ids.extent(0); ++i)
      scene.next_id = std::max<std::int64_t>(scene.next_id, ids(i) + 1);
    auto law = registry.create<ContactLaw>("contact", root.section("contact"));
    if (ranks > 1) {
      parallel::check_history_layout(*from);
      // `from` outlives the run's start (PreparedDemScene holds it).
      auto history = [from](const std::vector<std::int64_t>& held) {
        return parallel::has_id_history(*from) ? parallel::history_from_arrays(*from, &held)
                                               : parallel::history_from_rows(*from, &held);
      };
      scene.start = SolverStart{saved, shapes, materials, std::move(law), walls, options, history, from->time,
                                from->step};
    } else {
      // The solver's constructor recomputes forces and history; both are
      // put back from the checkpoint so the continuation is bit for bit.
      Kokkos::View<Vec3*> force("force", saved.size()), torque("torque", saved.size());
      Kokkos::deep_copy(force, saved.force);
      Kokkos::deep_copy(torque, saved.torque);
      scene.solver = std::make_unique<dem::DemSolver>(saved, shapes, materials, std::move(law), walls, options,
                                                      from->time, from->step);
      if (parallel::has_id_history(*from)) {
        parallel::check_history_layout(*from);
        parallel::apply_history(*scene.solver, parallel::history_from_arrays(*from));
      } else {
        scene.solver->restore_history(*from);
      }
      Kokkos::deep_copy(scene.solver->state().force, force);
      Kokkos::deep_copy(scene.solver->state().torque, torque);
      scene.solver->set_clock(from->time, from->step);
    }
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
  if (ranks > 1)
    scene.start = SolverStart{initial, shapes, materials, std::move(law), walls, options, {}, 0.0, 0};
  else
    scene.solver = std::make_unique<dem::DemSolver>(initial, shapes, materials, std::move(law), walls, options);
  return scene;
}

// Pours in a row that placed nothing before a pour is given up as impossible.
constexpr int kMaxIdlePours = 20;

}  // namespace

// Inserts the pours that are due; returns how many particles are still to come.
std::size_t pour_due(Scene& scene, double time, const dem::ShapeTable& shapes, const Box& box,
                     const std::function<dem::ParticleState()>& occupied_particles,
                     const std::function<void(const dem::ParticleState&)>& add) {
  std::size_t pending = 0;
  std::vector<Vec3> centres;
  std::vector<double> radii;
  bool have_occupied = false;
  for (auto& pour : scene.pours) {
    if (pour.remaining > 0 && time >= pour.next) {
      if (!have_occupied) {
        occupied(occupied_particles(), shapes, box, centres, radii);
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
      pour.next = time + pour.interval;
      // A region that stays full would make the fill phase run for ever.
      pour.idle_rounds = placed.empty() ? pour.idle_rounds + 1 : 0;
      if (pour.idle_rounds >= kMaxIdlePours)
        throw ParamError(
            pour.group.where("count") + ": " + std::to_string(pour.remaining) + " of " +
            std::to_string(pour.request.count) + " particles could not be poured: the region took none in " +
            std::to_string(kMaxIdlePours) + " pours in a row (t = " + std::to_string(time) +
            " s); enlarge the region or lower the count");
      if (!placed.empty()) add(new_particles(placed, pour, request.velocity, scene.next_id));
    }
    pending += pour.remaining;
  }
  return pending;
}

namespace {

// The first key path where two resolved decks differ, with both values, or
// "" when they agree. Keys that do not change the physics of a continued
// run are left out: the case name and description, output intervals,
// observers, dem.end_time (a run may be extended), the blow-up guard and
// dem.parallel (how the particles are shared over ranks).
std::string first_difference(const YAML::Node& a, const YAML::Node& b, const std::string& path) {
  static const std::set<std::string> ignored = {"name",         "description", "output",      "observers",
                                                "drag_study",   "dem.end_time", "dem.guard", "dem.parallel"};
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

std::shared_ptr<PreparedDemScene> prepare_dem_scene(const Params& root, Registry& registry,
                                                    const std::string& restart_from) {
  auto prepared = std::make_shared<PreparedDemScene>();
  if (!restart_from.empty()) {
    prepared->restart = io::read_checkpoint(restart_from);
    prepared->restart_file = restart_from;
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
  const double main_dt = scene.gas ? scene.gas->options().dt : scene.options.dt;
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
    made.check_scene(ObserverScene{scene.options.box, main_dt});
  }
  return prepared;
}

}  // namespace sqdem::sim
