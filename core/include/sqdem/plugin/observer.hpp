#pragma once
// Observer (post-processing) plugin interface, category "observer". An
// observer samples the simulation at its own interval, writes its own
// monitors/<name>.csv, and returns its headline results for summary.json
// (`observers.<name>`). The same observer runs after the fact on stored
// snapshots (`sqdem analyze`), which is why it only sees host copies of
// the particle state. On N MPI ranks every rank runs every observer on the
// particles it owns and reduces over the ranks through the ObserverComm it
// is started with; rank 0 writes the CSV, and its finish() is the summary's.
#include <yaml-cpp/yaml.h>

#include <Kokkos_Core.hpp>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sqdem/plugin/model.hpp"
#include "sqdem/plugin/observer_comm.hpp"
#include "sqdem/plugin/run_directory.hpp"
#include "sqdem/plugin/vec3.hpp"

namespace sqdem {

// The simulation box as observers need it (unwrapping, binning).
struct Box {
  Vec3 lower, upper;
  std::array<bool, 3> periodic{false, false, false};
  Vec3 length() const { return upper - lower; }
};

// Host copy of the gas fields at one sample time (coupled runs only), over
// ALL cells of the grid in global order g = i + nx (j + ny k), z vertical.
// Cell (i, j, k) spans origin + (i, j, k) * spacing to one spacing more.
struct GasFrame {
  Vec3 origin;                      // lower corner of the grid [m]
  Vec3 spacing;                     // cell edge lengths [m]
  std::array<int, 3> cells{};       // nx, ny, nz
  std::vector<double> voidage;      // eps_g [-]
  std::vector<double> pressure;     // p [Pa]
  std::vector<Vec3> velocity;       // interstitial gas velocity u_g at cell centres [m/s]
  Vec3 inlet_superficial_velocity;  // eps u_g averaged over the inlet face (zero if none) [m/s]
  std::size_t size() const { return voidage.size(); }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(cells[0]) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(cells[1]) * static_cast<std::size_t>(k));
  }
  Vec3 centre(int i, int j, int k) const {
    return {origin.x + (i + 0.5) * spacing.x, origin.y + (j + 0.5) * spacing.y,
            origin.z + (k + 0.5) * spacing.z};
  }
};

// Host copy of the particle state at one sample time: on N ranks, of the
// particles this rank owns (no ghosts; any subset of the ids, in any order).
struct ParticleFrame {
  using Host = Kokkos::HostSpace;
  double time = 0.0;  // [s]
  long step = 0;
  Box box;
  Kokkos::View<const double*[3], Host> position, velocity, angular_velocity;
  Kokkos::View<const double* [4], Host> orientation;
  Kokkos::View<const int* [3], Host> image;  // unwrapped x = x + image * box.length()
  Kokkos::View<const int*, Host> shape, colour;
  Kokkos::View<const std::int64_t*, Host> id;
  Kokkos::View<const double*, Host> mass;  // [kg]
  std::vector<double> shape_volume;        // per shape id [m^3]
  const GasFrame* gas = nullptr;           // null when the scene has no gas phase
  std::size_t size() const { return id.extent(0); }
  Vec3 unwrapped(std::size_t i) const {
    const Vec3 L = box.length();
    return {position(i, 0) + image(i, 0) * L.x, position(i, 1) + image(i, 1) * L.y,
            position(i, 2) + image(i, 2) * L.z};
  }
};

// Owns the host arrays behind a ParticleFrame (a copy taken from the
// device state, or data read from a snapshot).
struct ParticleFrameData {
  using Host = Kokkos::HostSpace;
  double time = 0.0;
  long step = 0;
  Box box;
  Kokkos::View<double*[3], Host> position, velocity, angular_velocity;
  Kokkos::View<double* [4], Host> orientation;
  Kokkos::View<int* [3], Host> image;
  Kokkos::View<int*, Host> shape, colour;
  Kokkos::View<std::int64_t*, Host> id;
  Kokkos::View<double*, Host> mass;
  std::vector<double> shape_volume;

  explicit ParticleFrameData(std::size_t n = 0)
      : position("position", n),
        velocity("velocity", n),
        angular_velocity("angular_velocity", n),
        orientation("orientation", n),
        image("image", n),
        shape("shape", n),
        colour("colour", n),
        id("id", n),
        mass("mass", n) {}
  ParticleFrame frame() const {
    ParticleFrame f;
    f.time = time;
    f.step = step;
    f.box = box;
    f.position = position;
    f.velocity = velocity;
    f.angular_velocity = angular_velocity;
    f.orientation = orientation;
    f.image = image;
    f.shape = shape;
    f.colour = colour;
    f.id = id;
    f.mass = mass;
    f.shape_volume = shape_volume;
    return f;
  }
};

// The scene as an observer may check its parameters against before the run
// starts (so `sqdem check` refuses them too): the simulation box and the
// main step after which observers are sampled (the gas step of a CFD-DEM
// scene, else the DEM step).
struct ObserverScene {
  Box box;
  double sample_step = 0.0;  // [s]
};

class Observer : public Model {
 public:
  ~Observer() override;
  // Name of this instance (the deck's `name:`, default the model name);
  // its CSV is monitors/<name>.csv and its summary key observers.<name>.
  virtual std::string name() const = 0;
  // Simulated time between samples [s].
  virtual double interval() const = 0;
  // Opens outputs (on comm.is_root() only); called once before the first
  // sample. `comm` outlives the observer's last call: sample() and finish()
  // reduce through it (collectively, on every rank alike).
  virtual void start(const io::RunDirectory& run, const ObserverComm& comm) = 0;
  virtual void sample(const ParticleFrame& frame) = 0;
  // True when sample() needs frame.gas; such an observer in a scene
  // without a gas section is a deck error.
  virtual bool needs_gas() const { return false; }
  // Throws ParamError (located at the observer's own key) when a parameter
  // cannot work in this scene, e.g. a sampling cell larger than the box.
  virtual void check_scene(const ObserverScene& /*scene*/) const {}
  // A restarted main phase, after start(): `earlier` holds this observer's
  // monitor rows from before the restart, oldest file first (each kept up to
  // its restart's checkpoint; read them with io::read_monitor_rows). An
  // observer whose state is its rows rebuilds it here and returns true, so
  // its summary covers the whole phase; the default (false) starts again at
  // the restart.
  virtual bool resume(const std::vector<std::filesystem::path>& /*earlier*/) { return false; }
  // Flushes outputs and returns the headline results (collective; rank 0's
  // go into summary.json, the others may return the same or nothing).
  virtual YAML::Node finish() = 0;
};

}  // namespace sqdem
