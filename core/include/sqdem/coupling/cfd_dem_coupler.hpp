#pragma once
// The coupled CFD-DEM step of the paper's Fig. 2 (DESIGN.md "One coupled
// step"), with one gas step of dt_g = n dt_p per n DEM sub-steps:
//
//  1. DPVM (eqs. 18-20) maps the particles to the grid: voidage eps_j
//     (floored at voidage_floor, counted) becomes the gas voidage at the end
//     of the coming gas step.
//  2. At each particle: eps, u_g (interpolated with the DPVM weights) and
//     phi_perp(n) from the projected area normal to u_g - v_p in the body
//     frame (eq. 17; tables for general super-quadrics). The drag plugin
//     gives K_i = f_d / (u_g - v_p) (eq. 13).
//  3. Gas: the drag enters eq. 2 as F_pg,j = beta_j u_g,j - s_j with
//     beta_j = sum_i w_ij K_i / V_j and s_j = sum_i w_ij K_i v_i / V_j;
//     beta multiplies the NEW gas velocity, so the gas side is implicit and
//     stable however dense the bed (its relaxation time eps rho_g / beta is
//     ~1e-4 s in these beds, shorter than dt_g). One PISO step.
//  4. Particles: f_d,i = K_i (u~_g,i(t + dt_g) - v_i(t)) with the NEW gas
//     velocity interpolated by the same weights, plus -V_i grad p (eq. 5),
//     held over the n DEM sub-steps. Because the weights are adjoint,
//     sum_i f_d,i = sum_j V_j F_pg,j exactly: the momentum the particles get
//     is the momentum the gas loses, to round-off (checked every step,
//     CouplingStepStats). The particle side is explicit in v_i; it is stable
//     while dt_g K_i / m_i < 2 and accurate while it is small (reported as
//     max_drag_number; particle relaxation times m/K are ~0.1 s here).
//
// Multi-rank: the gas is distributed (k-slabs) and its cell fields are
// gathered to every rank. The particles are either replicated on every rank
// (same state, same arithmetic) or distributed (parallel/distributed_dem.hpp):
// then each rank maps its own particles, not its ghost copies, and the
// particle-to-cell sums (solid volume, drag sources) are summed over ranks.
#include <mpi.h>

#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "sqdem/coupling/cell_halo.hpp"
#include "sqdem/coupling/dpvm.hpp"
#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/drag/drag_law.hpp"
#include "sqdem/gas/gas_solver.hpp"
#include "sqdem/observer.hpp"

namespace sqdem::coupling {

struct CouplingOptions {
  std::array<int, 3> sub_boxes{5, 5, 5};  // DPVM sub-boxes per shape bounding box
  double voidage_floor = 0.25;            // eps is clamped from below here (counted)
  int dem_steps_per_gas_step = 10;        // n: dt_g = n dt_p
  bool move_particles = true;             // false: particles held fixed (packed beds)
  bool pressure_gradient_force = true;    // -V grad p on the particles (eq. 5)
  int projected_area_nodes = 33;          // table size per angle for non-ellipsoids
};

struct CouplingStepStats {
  gas::GasStepStats gas;
  int dem_steps = 0;
  double min_voidage = 1.0;      // after the floor
  long floored_cells = 0;        // cells clamped to the voidage floor this step
  long outside_points = 0;       // DPVM points outside a non-periodic side
  double max_drag_number = 0.0;  // max_i dt_g K_i / m_i
  Vec3 drag_on_particles;        // sum_i f_d,i [N]
  Vec3 drag_from_gas;            // sum_j V_j F_pg,j [N]
  double seconds_coupling = 0.0, seconds_gas = 0.0, seconds_dem = 0.0;
};

// Wall-clock totals over all steps. coupling is split into dpvm (the
// particle-to-cell map, voidage and the spread of the drag sources),
// interpolation (cell fields gathered to particles), drag (relative
// velocity, crosswise sphericity, the drag law, the particle forces) and
// the rest (gathering the gas's cell fields, handing the sources over, the
// momentum-balance check).
struct CouplingTimers {
  double coupling = 0.0, gas = 0.0, dem = 0.0;
  double dpvm = 0.0, interpolation = 0.0, drag = 0.0;
};

// Where the coupler finds the particles of a distributed run: this rank's
// solver (replaced at migrations, so asked for each time), one collective
// DEM step, which rows this rank owns, and the communicator of the sums.
struct DistributedParticles {
  std::function<dem::DemSolver&()> solver;
  std::function<void()> step;
  std::function<Kokkos::View<const bool*>()> owned;
  MPI_Comm comm = MPI_COMM_WORLD;
};

class CfdDemCoupler {
 public:
  // The gas solver's dt must equal dem_steps_per_gas_step x the DEM dt (the
  // scene builds it so); throws std::invalid_argument otherwise.
  CfdDemCoupler(gas::GasSolver& gas, dem::DemSolver& dem, std::shared_ptr<const DragLaw> drag,
                const CouplingOptions& options);
  CfdDemCoupler(gas::GasSolver& gas, DistributedParticles particles, std::shared_ptr<const DragLaw> drag,
                const CouplingOptions& options);
  ~CfdDemCoupler();

  // Voidage from the current particles as the gas's initial state, and the
  // particle forces for the current gas field (no time step).
  void initialise();
  CouplingStepStats step();

  const CouplingOptions& options() const { return options_; }
  const CouplingTimers& timers() const { return timers_; }
  // Global gas fields for observers and output (every rank holds them).
  GasFrame gas_frame() const;
  // eps u_g averaged over the inlet faces (zero without an inlet) [m/s].
  // The largest dt_g K / m of the drag evaluated last (known before the
  // DEM sub-steps of a step, so a blow-up inside them can name it).
  double last_drag_number() const { return last_drag_number_; }
  Vec3 inlet_superficial_velocity() const;
  // Per particle (device views, current particle order): voidage, gas
  // velocity at the particle, drag coefficient K, drag force f_d.
  Kokkos::View<const double*> particle_voidage() const { return eps_p_; }
  Kokkos::View<const Vec3*> particle_gas_velocity() const { return ug_p_; }
  Kokkos::View<const double*> drag_coefficient() const { return K_; }
  Kokkos::View<const Vec3*> drag_force() const { return fd_; }
  // Bytes this rank sent between the gas's slabs and the particles' cell
  // windows (CellHalo), and its window's cells now.
  double seam_bytes_sent() const;
  std::int64_t window_cells() const;

 private:
  void map_voidage(CouplingStepStats& st);
  void evaluate_drag(CouplingStepStats& st);
  void set_gas_sources();
  void set_particle_forces(CouplingStepStats& st);
  void resize(std::size_t n);
  void fetch_cell_velocity();
  // The cell fields' window after the particles were mapped: the planes
  // this rank's particles touch (all of them with replicated particles).
  void set_window();

  dem::DemSolver& dem() const { return particles_.solver(); }

  gas::GasSolver& gas_;
  DistributedParticles particles_;
  bool distributed_ = false;
  std::shared_ptr<const DragLaw> drag_;
  CouplingOptions options_;
  GridGeometry geometry_;
  std::unique_ptr<DpvmMap> map_;
  std::unique_ptr<CellHalo> halo_;
  struct Shapes;
  std::unique_ptr<Shapes> shapes_;
  // Cell fields of this rank's window (halo_): what its particles map to and
  // read; the gas's owned slab of those the gas takes.
  Kokkos::View<double*> eps_, solid_, beta_;
  Kokkos::View<Vec3*> ug_, gradp_, source_;
  std::vector<double> eps_owned_, beta_owned_;
  std::vector<Vec3> source_owned_, ug_owned_;
  // Particle fields.
  Kokkos::View<double*> eps_p_, K_;
  Kokkos::View<Vec3*> ug_p_, gradp_p_, fd_, kv_;
  CouplingTimers timers_;
  bool ug_current_ = false;  // ug_ holds the gas's present cell velocities
  double last_drag_number_ = 0.0;
};

}  // namespace sqdem::coupling
