#include "sqdem/coupling/cfd_dem_coupler.hpp"

#include <mpi.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sqdem/geometry/projected_area.hpp"

namespace sqdem::coupling {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Adds the seconds since construction (or the last lap) to a timer.
class Lap {
 public:
  Lap() : t_(Clock::now()) {}
  void to(double& timer) {
    const auto now = Clock::now();
    timer += std::chrono::duration<double>(now - t_).count();
    t_ = now;
  }

 private:
  Clock::time_point t_;
};

// Owned slab -> all cells on every rank (slabs are contiguous global ranges).
template <class T>
std::vector<T> all_cells(const gas::StructuredGrid& g, const std::vector<T>& owned) {
  const int per = static_cast<int>(sizeof(T) / sizeof(double));
  const std::int64_t plane = static_cast<std::int64_t>(g.nx()) * g.ny();
  std::vector<int> counts(static_cast<std::size_t>(g.num_ranks())), displs(counts.size());
  for (int r = 0; r < g.num_ranks(); ++r) {
    counts[static_cast<std::size_t>(r)] =
        static_cast<int>(plane * (g.k_begin_of(r + 1) - g.k_begin_of(r))) * per;
    displs[static_cast<std::size_t>(r)] = static_cast<int>(plane * g.k_begin_of(r)) * per;
  }
  std::vector<T> all(static_cast<std::size_t>(g.num_global_cells()));
  MPI_Allgatherv(owned.data(), static_cast<int>(owned.size()) * per, MPI_DOUBLE, all.data(), counts.data(),
                 displs.data(), MPI_DOUBLE, g.comm());
  return all;
}

template <class T, class View>
void copy_to_view(const std::vector<T>& v, const View& view) {
  auto host = Kokkos::create_mirror_view(view);
  for (std::size_t i = 0; i < v.size(); ++i) host(i) = v[i];
  Kokkos::deep_copy(view, host);
}

template <class T>
constexpr int doubles_of() {
  static_assert(sizeof(T) % sizeof(double) == 0, "cell fields of doubles");
  return static_cast<int>(sizeof(T) / sizeof(double));
}

// The owned slab `owned` into the window view (CellHalo::owned_to_window).
template <class T>
void owned_to_window(const CellHalo& halo, const std::vector<T>& owned, const Kokkos::View<T*>& window) {
  auto host = Kokkos::create_mirror_view(window);
  halo.owned_to_window(reinterpret_cast<const double*>(owned.data()), doubles_of<T>(),
                       reinterpret_cast<double*>(host.data()));
  Kokkos::deep_copy(window, host);
}

// The window view summed into the owned slab (CellHalo::sum_window_to_owned).
template <class T>
void sum_window_to_owned(const CellHalo& halo, const Kokkos::View<T*>& window, std::vector<T>& owned,
                         std::size_t owned_cells) {
  const auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), window);
  owned.assign(owned_cells, T{});
  halo.sum_window_to_owned(reinterpret_cast<const double*>(host.data()), doubles_of<T>(),
                           reinterpret_cast<double*>(owned.data()));
}

}  // namespace

// Per shape: the drag shape factors and the projected-area table (eq. 17).
struct CfdDemCoupler::Shapes {
  std::vector<geometry::ProjectedAreaTable> area;
  Kokkos::View<double*> dv, sphericity, volume;
  // Per particle, refreshed each step.
  Kokkos::View<double*> dv_p, phi_p, phi_perp_p;
  Kokkos::View<double* [3]> relative;
};

CfdDemCoupler::CfdDemCoupler(gas::GasSolver& gas, dem::DemSolver& dem, std::shared_ptr<const DragLaw> drag,
                             const CouplingOptions& options)
    : CfdDemCoupler(gas,
                    DistributedParticles{[&dem]() -> dem::DemSolver& { return dem; }, [&dem] { dem.step(); },
                                         [] { return Kokkos::View<const bool*>(); }, MPI_COMM_NULL},
                    std::move(drag), options) {}

CfdDemCoupler::CfdDemCoupler(gas::GasSolver& gas, DistributedParticles particles,
                             std::shared_ptr<const DragLaw> drag, const CouplingOptions& options)
    : gas_(gas),
      particles_(std::move(particles)),
      distributed_(particles_.comm != MPI_COMM_NULL),
      drag_(std::move(drag)),
      options_(options),
      shapes_(std::make_unique<Shapes>()) {
  const dem::DemSolver& solver = dem();
  if (!drag_) throw std::invalid_argument("coupling: no drag law");
  if (options_.dem_steps_per_gas_step < 1)
    throw std::invalid_argument("coupling: dem_steps_per_gas_step < 1");
  const double dt_g = gas_.options().dt, dt_p = solver.dt();
  if (gas_.options().adaptive_dt || std::abs(dt_g - options_.dem_steps_per_gas_step * dt_p) > 1e-9 * dt_g)
    throw std::invalid_argument(
        "coupling: the gas step must be fixed and equal dem_steps_per_gas_step x dem dt");
  const gas::StructuredGrid& g = gas_.grid();
  geometry_.origin = g.origin();
  geometry_.spacing = g.spacing();
  for (int d = 0; d < 3; ++d) {
    geometry_.cells[d] = g.cells(d);
    geometry_.periodic[d] =
        gas_.options().boundaries[static_cast<std::size_t>(2 * d)].type == gas::GasBoundaryType::periodic;
  }
  map_ = std::make_unique<DpvmMap>(geometry_, solver.shapes(), options_.sub_boxes);
  const std::size_t ns = solver.shapes().size();
  shapes_->dv = Kokkos::View<double*>("coupling_dv", ns);
  shapes_->sphericity = Kokkos::View<double*>("coupling_sphericity", ns);
  shapes_->volume = Kokkos::View<double*>("coupling_volume", ns);
  std::vector<double> dv(ns), phi(ns), vol(ns);
  for (std::size_t s = 0; s < ns; ++s) {
    const auto& p = solver.shapes().properties[s];
    dv[s] = p.dv;
    phi[s] = p.sphericity;
    vol[s] = p.volume;
    shapes_->area.push_back(geometry::make_projected_area_table(
        solver.shapes().shapes[s], options_.projected_area_nodes, options_.projected_area_nodes));
  }
  copy_to_view(dv, shapes_->dv);
  copy_to_view(phi, shapes_->sphericity);
  copy_to_view(vol, shapes_->volume);
  halo_ = std::make_unique<CellHalo>(g, !distributed_);
}

CfdDemCoupler::~CfdDemCoupler() = default;

void CfdDemCoupler::set_window() {
  const gas::StructuredGrid& g = gas_.grid();
  if (distributed_) {
    const auto [first, end] = map_->cell_range();  // [first, end) in global index
    const int plane = g.nx() * g.ny();
    halo_->set_window(first / plane, end > first ? (end - 1) / plane + 1 : first / plane);
  }
  // The gas velocity fetched for the last window is not this one's (the
  // windows move with the particles). Every rank fetches again, since the
  // fetch is collective and another rank's window may have moved.
  if (distributed_) ug_current_ = false;
  map_->set_cell_window(static_cast<int>(halo_->window_first_cell()));
  const auto n = static_cast<std::size_t>(halo_->window_cells());
  if (eps_.extent(0) == n) return;
  eps_ = Kokkos::View<double*>("coupling_eps", n);
  solid_ = Kokkos::View<double*>("coupling_solid", n);
  beta_ = Kokkos::View<double*>("coupling_beta", n);
  ug_ = Kokkos::View<Vec3*>("coupling_ug", n);
  gradp_ = Kokkos::View<Vec3*>("coupling_gradp", n);
  source_ = Kokkos::View<Vec3*>("coupling_source", n);
}

double CfdDemCoupler::seam_bytes_sent() const { return halo_->bytes_sent(); }
std::int64_t CfdDemCoupler::window_cells() const { return halo_->window_cells(); }

void CfdDemCoupler::resize(std::size_t n) {
  if (K_.extent(0) == n) return;
  K_ = Kokkos::View<double*>("coupling_K", n);
  eps_p_ = Kokkos::View<double*>("coupling_eps_p", n);
  ug_p_ = Kokkos::View<Vec3*>("coupling_ug_p", n);
  gradp_p_ = Kokkos::View<Vec3*>("coupling_gradp_p", n);
  fd_ = Kokkos::View<Vec3*>("coupling_fd", n);
  kv_ = Kokkos::View<Vec3*>("coupling_kv", n);
  shapes_->dv_p = Kokkos::View<double*>("coupling_dv_p", n);
  shapes_->phi_p = Kokkos::View<double*>("coupling_phi_p", n);
  shapes_->phi_perp_p = Kokkos::View<double*>("coupling_phi_perp_p", n);
  shapes_->relative = Kokkos::View<double* [3]>("coupling_relative", n);
}

void CfdDemCoupler::map_voidage(CouplingStepStats& st) {
  Lap lap;
  map_->update(dem().state(), particles_.owned());
  st.outside_points = map_->outside_points();
  if (distributed_) MPI_Allreduce(MPI_IN_PLACE, &st.outside_points, 1, MPI_LONG, MPI_SUM, particles_.comm);
  set_window();
  map_->solid_volume(solid_);
  // The solid volume of the owned cells, summed over the windows that hold
  // them; their voidage; back to every window that reads it.
  const gas::StructuredGrid& g = gas_.grid();
  sum_window_to_owned(*halo_, solid_, eps_owned_, static_cast<std::size_t>(g.num_owned_cells()));
  const double vc = geometry_.cell_volume(), floor = options_.voidage_floor;
  long floored = 0;
  double min_eps = 1.0;
  for (double& e : eps_owned_) {
    e = 1.0 - e / vc;
    if (e < floor) {
      e = floor;
      ++floored;
    }
    min_eps = std::min(min_eps, e);
  }
  if (g.num_ranks() > 1) {
    MPI_Allreduce(MPI_IN_PLACE, &floored, 1, MPI_LONG, MPI_SUM, g.comm());
    MPI_Allreduce(MPI_IN_PLACE, &min_eps, 1, MPI_DOUBLE, MPI_MIN, g.comm());
  }
  owned_to_window(*halo_, eps_owned_, eps_);
  lap.to(timers_.dpvm);
  st.floored_cells = floored;
  st.min_voidage = min_eps;
}

void CfdDemCoupler::evaluate_drag(CouplingStepStats& st) {
  const dem::ParticleState& s = dem().state();
  const std::size_t n = s.size();
  resize(n);
  // The cell velocities still hold the gas state of the last step (fetched
  // for the particle forces) unless this is the first step of a run.
  if (!ug_current_) fetch_cell_velocity();
  Lap lap;
  map_->gather(eps_, eps_p_);
  map_->gather(ug_, ug_p_);
  const Kokkos::View<const bool*> owned = particles_.owned();
  if (owned.extent(0) != 0) {
    // Ghost copies are not mapped: clear gas at rest for them, so the drag
    // law sees finite inputs (their drag is zeroed below and never used).
    const auto eps_p = eps_p_;
    const auto ug = ug_p_;
    Kokkos::parallel_for(
        "sqdem::coupling::ghost_inputs", n, KOKKOS_LAMBDA(const int i) {
          if (owned(i)) return;
          eps_p(i) = 1.0;
          ug(i) = Vec3{};
        });
  }
  lap.to(timers_.interpolation);
  Shapes& sh = *shapes_;
  const auto rel = sh.relative;
  const auto ug_p = ug_p_;
  const auto v = s.velocity;
  const auto shape = s.shape;
  const auto dv = sh.dv, phi = sh.sphericity;
  const auto dv_p = sh.dv_p, phi_p = sh.phi_p, phi_perp = sh.phi_perp_p;
  Kokkos::parallel_for(
      "sqdem::coupling::relative_velocity", n, KOKKOS_LAMBDA(const int i) {
        const Vec3 r = ug_p(i) - v(i);
        rel(i, 0) = r.x;
        rel(i, 1) = r.y;
        rel(i, 2) = r.z;
        dv_p(i) = dv(shape(i));
        phi_p(i) = phi(shape(i));
      });
  // phi_perp = (pi dv^2 / 4) / A_perp(n), n the flow direction in the body
  // frame (eq. 17). At zero slip the direction is undefined; the sphericity
  // stands in (the drag force is then zero anyway).
  const auto q = s.orientation;
  for (std::size_t k = 0; k < sh.area.size(); ++k) {
    const geometry::ProjectedAreaTable table = sh.area[k];
    const int id = static_cast<int>(k);
    Kokkos::parallel_for(
        "sqdem::coupling::crosswise_sphericity", n, KOKKOS_LAMBDA(const int i) {
          if (shape(i) != id) return;
          const Vec3 r{rel(i, 0), rel(i, 1), rel(i, 2)};
          const double speed = norm(r);
          if (!(speed > 0.0)) {
            phi_perp(i) = phi_p(i);
            return;
          }
          const Vec3 body = transpose_times(rotation_matrix(q(i)), r / speed);
          phi_perp(i) = 0.78539816339744831 * dv_p(i) * dv_p(i) / table(body);
        });
  }
  DragInput in;
  in.relative_velocity = rel;
  in.voidage = eps_p_;
  in.dv = dv_p;
  in.sphericity = phi_p;
  in.crosswise_sphericity = phi_perp;
  in.gas_density = gas_.options().density;
  in.gas_viscosity = gas_.options().viscosity;
  DragOutput out;
  out.coefficient = K_;
  drag_->compute(in, out);
  const double dt_g = gas_.options().dt;
  const auto K = K_;
  if (owned.extent(0) != 0)
    Kokkos::parallel_for(
        "sqdem::coupling::ghost_drag", n, KOKKOS_LAMBDA(const int i) {
          if (!owned(i)) K(i) = 0.0;
        });
  const auto mass = s.mass;
  double worst = 0.0;
  Kokkos::parallel_reduce(
      "sqdem::coupling::drag_number", n,
      KOKKOS_LAMBDA(const int i, double& m) {
        const double x = dt_g * K(i) / mass(i);
        m = x > m ? x : m;
      },
      Kokkos::Max<double>(worst));
  if (distributed_) MPI_Allreduce(MPI_IN_PLACE, &worst, 1, MPI_DOUBLE, MPI_MAX, particles_.comm);
  lap.to(timers_.drag);
  st.max_drag_number = worst;
  last_drag_number_ = worst;
}

void CfdDemCoupler::set_gas_sources() {
  Lap lap;
  const auto K = K_;
  const auto kv = kv_;
  const auto v = dem().state().velocity;
  Kokkos::parallel_for(
      "sqdem::coupling::kv", K.extent(0), KOKKOS_LAMBDA(const int i) { kv(i) = K(i) * v(i); });
  map_->spread(Kokkos::View<const double*>(K_), beta_);
  map_->spread(Kokkos::View<const Vec3*>(kv_), source_);
  const gas::StructuredGrid& g = gas_.grid();
  const auto owned = static_cast<std::size_t>(g.num_owned_cells());
  sum_window_to_owned(*halo_, beta_, beta_owned_, owned);
  sum_window_to_owned(*halo_, source_, source_owned_, owned);
  const double inv_vc = 1.0 / geometry_.cell_volume();
  for (std::size_t j = 0; j < owned; ++j) {
    beta_owned_[j] *= inv_vc;
    source_owned_[j] = -inv_vc * source_owned_[j];  // explicit part of F_pg = beta u_g - s
  }
  lap.to(timers_.dpvm);
  gas_.set_drag_coefficient(beta_owned_);
  gas_.set_momentum_source(source_owned_);
}

void CfdDemCoupler::fetch_cell_velocity() {
  ug_owned_ = gas_.cell_velocity();
  owned_to_window(*halo_, ug_owned_, ug_);
  ug_current_ = true;
}

void CfdDemCoupler::set_particle_forces(CouplingStepStats& st) {
  const gas::StructuredGrid& g = gas_.grid();
  if (!ug_current_) fetch_cell_velocity();
  Lap lap;
  map_->gather(ug_, ug_p_);
  lap.to(timers_.interpolation);
  const dem::ParticleState& s = dem().state();
  const std::size_t n = s.size();
  const auto K = K_;
  const auto ug_p = ug_p_;
  const auto v = s.velocity;
  const auto fd = fd_;
  Kokkos::parallel_for(
      "sqdem::coupling::drag_force", n, KOKKOS_LAMBDA(const int i) { fd(i) = K(i) * (ug_p(i) - v(i)); });
  lap.to(timers_.drag);
  const auto ext = dem().external_force();
  if (options_.pressure_gradient_force) {
    owned_to_window(*halo_, gas_.pressure_gradient(), gradp_);
    lap = Lap();
    map_->gather(gradp_, gradp_p_);
    lap.to(timers_.interpolation);
    const auto gp = gradp_p_;
    const auto volume = shapes_->volume;
    const auto shape = s.shape;
    Kokkos::parallel_for(
        "sqdem::coupling::particle_force", n,
        KOKKOS_LAMBDA(const int i) { ext(i) = fd(i) - volume(shape(i)) * gp(i); });
  } else {
    Kokkos::deep_copy(ext, fd);
  }
  lap.to(timers_.drag);
  // Momentum balance of the exchange: particles against gas cells.
  Vec3 particles{0.0, 0.0, 0.0}, cells{0.0, 0.0, 0.0};
  auto hf = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fd_);
  for (std::size_t i = 0; i < n; ++i) particles += hf(i);  // ghosts: zero
  if (distributed_) {
    double sum[3] = {particles.x, particles.y, particles.z};
    MPI_Allreduce(MPI_IN_PLACE, sum, 3, MPI_DOUBLE, MPI_SUM, particles_.comm);
    particles = {sum[0], sum[1], sum[2]};
  }
  // The gas side over the owned cells of every gas rank (ug_owned_: the
  // velocities the particle forces above were interpolated from).
  const double vc = geometry_.cell_volume();
  for (std::size_t j = 0; j < ug_owned_.size(); ++j)
    cells += vc * (beta_owned_[j] * ug_owned_[j] + source_owned_[j]);
  if (g.num_ranks() > 1) {
    double sum[3] = {cells.x, cells.y, cells.z};
    MPI_Allreduce(MPI_IN_PLACE, sum, 3, MPI_DOUBLE, MPI_SUM, g.comm());
    cells = {sum[0], sum[1], sum[2]};
  }
  st.drag_on_particles = particles;
  st.drag_from_gas = cells;
}

void CfdDemCoupler::initialise() {
  const CouplingTimers timed = timers_;  // the step timers time steps only
  CouplingStepStats st;
  map_voidage(st);
  gas_.reset_voidage(eps_owned_);
  evaluate_drag(st);
  set_gas_sources();
  set_particle_forces(st);
  timers_ = timed;
}

CouplingStepStats CfdDemCoupler::step() {
  CouplingStepStats st;
  auto t0 = Clock::now();
  map_voidage(st);
  gas_.set_voidage(eps_owned_);
  evaluate_drag(st);
  set_gas_sources();
  st.seconds_coupling = seconds_since(t0);
  t0 = Clock::now();
  st.gas = gas_.step();
  ug_current_ = false;
  st.seconds_gas = seconds_since(t0);
  t0 = Clock::now();
  set_particle_forces(st);
  st.seconds_coupling += seconds_since(t0);
  t0 = Clock::now();
  const int n = options_.dem_steps_per_gas_step;
  if (options_.move_particles) {
    for (int k = 0; k < n; ++k) particles_.step();
  } else {
    dem::DemSolver& d = dem();
    d.set_clock(d.time() + n * d.dt(), d.steps() + n);
  }
  st.dem_steps = n;
  st.seconds_dem = seconds_since(t0);
  timers_.coupling += st.seconds_coupling;
  timers_.gas += st.seconds_gas;
  timers_.dem += st.seconds_dem;
  return st;
}

GasFrame CfdDemCoupler::gas_frame() const {
  const gas::StructuredGrid& g = gas_.grid();
  GasFrame f;
  f.origin = g.origin();
  f.spacing = g.spacing();
  f.cells = {g.nx(), g.ny(), g.nz()};
  f.voidage = all_cells(g, gas_.voidage());
  f.pressure = all_cells(g, gas_.pressure());
  f.velocity = all_cells(g, gas_.cell_velocity());
  f.inlet_superficial_velocity = inlet_superficial_velocity();
  return f;
}

Vec3 CfdDemCoupler::inlet_superficial_velocity() const {
  const gas::StructuredGrid& g = gas_.grid();
  Vec3 u{0.0, 0.0, 0.0};
  for (int face = 0; face < gas::kNumBoxFaces; ++face) {
    const auto bf = static_cast<gas::BoxFace>(face);
    if (gas_.options().boundaries[static_cast<std::size_t>(face)].type != gas::GasBoundaryType::inlet)
      continue;
    const int axis = gas::axis_of(bf);
    const double area = g.lengths()[(axis + 1) % 3] * g.lengths()[(axis + 2) % 3];
    const double flux = gas_.boundary_flux(bf);  // outward: inflow is negative
    u[axis] += (gas::is_upper(bf) ? flux : -flux) / area;
  }
  return u;
}

}  // namespace sqdem::coupling
