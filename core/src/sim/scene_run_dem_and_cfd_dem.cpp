// The run loop of a particle scene, DEM-only or CFD-DEM: fill (pours) and
// settle without gas, then the main phase of DEM steps or of coupled steps
// (one gas step and its DEM sub-steps, coupling/cfd_dem_coupler.cpp), with
// the monitors, observers, snapshots and checkpoints, the blow-up guard and
// the signal checkpoints; and the run's summary. The scene it advances is
// built by scene_assembly.cpp (scene.hpp).
#include <mpi.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "scene.hpp"
#include "rank_warnings.hpp"
#include "scene_particles.hpp"
#include "sqdem/dem/integrator.hpp"
#include "sqdem/gas/gas_output.hpp"
#include "sqdem/io/checkpoint.hpp"
#include "sqdem/io/particle_snapshots.hpp"
#include "sqdem/sim/blow_up_guard.hpp"
#include "sqdem/sim/mpi_observer_comm.hpp"

namespace sqdem::sim {

namespace {

// What a loop iteration asks of all ranks together, decided by any of them:
// a checkpoint signal stops every rank at the same step, a progress line
// is written by every rank at the same step (it may sum over ranks, and
// each rank's wall clock is its own), and a warning of any rank goes to
// rank 0's log.
struct LoopSignals {
  bool stop = false, progress = false;
};
LoopSignals poll_ranks(bool progress_due, RankWarnings& warnings) {
  int flags[3] = {io::checkpoint_requested() ? 1 : 0, progress_due ? 1 : 0, warnings.pending() ? 1 : 0}, ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks > 1) MPI_Allreduce(MPI_IN_PLACE, flags, 3, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (flags[2]) warnings.forward();
  return {flags[0] != 0, flags[1] != 0};
}

// Rank 0's run directory, on every rank: collective files (checkpoints)
// are written there by all ranks together.
std::filesystem::path rank0_path(const io::RunDirectory& run) {
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  std::string path = run.path().string();
  if (ranks == 1) return path;
  unsigned long n = path.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, MPI_COMM_WORLD);
  path.resize(n);
  MPI_Bcast(path.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return path;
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

// An observer's rows kept by earlier restarts (keep_rows_until), oldest
// first: monitors/<name>.before-step-<N>.csv with N up to `step`.
std::vector<std::filesystem::path> earlier_monitors(const std::filesystem::path& run_dir, const std::string& name,
                                                    long step) {
  const std::string prefix = name + ".before-step-";
  std::vector<std::pair<long, std::filesystem::path>> found;
  for (const auto& entry : std::filesystem::directory_iterator(run_dir / "monitors")) {
    const std::string file = entry.path().filename().string();
    if (file.size() <= prefix.size() + 4 || file.compare(0, prefix.size(), prefix) != 0 ||
        file.compare(file.size() - 4, 4, ".csv") != 0)
      continue;
    const std::string digits = file.substr(prefix.size(), file.size() - prefix.size() - 4);
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long n = std::stol(digits);
    if (n <= step) found.emplace_back(n, entry.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> files;
  for (auto& f : found) files.push_back(std::move(f.second));
  return files;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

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
    // The seam between the gas's slabs and the particles' cell windows (this rank's).
    n["seam_mb_sent"] = c.seam_bytes_sent() / 1e6;
    n["window_cells"] = c.window_cells();
    YAML::Node t;
    t["dem_s"] = c.timers().dem;
    t["coupling_s"] = c.timers().coupling;
    t["gas_s"] = c.timers().gas;
    t["coupling_dpvm_s"] = c.timers().dpvm;
    t["coupling_interpolation_s"] = c.timers().interpolation;
    t["coupling_drag_s"] = c.timers().drag;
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

}  // namespace

YAML::Node run_dem_scene(PreparedDemScene& prepared, const Params& root, io::RunDirectory& run) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  Scene& scene = prepared.scene;
  auto& observers = prepared.observers;
  SceneParticles particles(scene);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const Params dem_p = root.section("dem"), out_p = root.section("output");
  auto& log = run.log();
  const std::filesystem::path out_dir = rank0_path(run);
  RankWarnings warnings(run, MPI_COMM_WORLD);
  // On several ranks each builds and advances its share of the particles
  // from here on (a restart's from the sub-domains its checkpoint was
  // written with): nothing holds every particle on every rank.
  if (ranks > 1) {
    const Params par = dem_p.section("parallel");
    parallel::DistributedDemOptions o;
    double bounding = 0.0;
    const dem::ShapeTable& shapes = scene.start ? scene.start->shapes : scene.solver->shapes();
    for (const auto& p : shapes.properties) bounding = std::max(bounding, 2.0 * p.bounding_radius);
    // Half the largest bounding diameter: on the paper bed (35,000 AR-2
    // ellipsoids, 2 ranks, bench/distributed/paper_bed.sh) a quarter migrated
    // 6 times in 0.01 s (1.9 of 13.2 s), a half 3 times (0.8 of 12.4 s).
    o.margin = par.real("margin") > 0.0 ? par.real("margin") : 0.5 * bounding;
    o.imbalance_threshold = par.real("imbalance_threshold");
    o.steps_per_migration = static_cast<int>(par.integer("steps_per_migration"));
    if (prepared.restart) o.start_domains = SceneParticles::checkpoint_domains(*prepared.restart, ranks);
    particles.distribute(o);
    const parallel::DistributedDem& d = *particles.distributed_dem();
    warnings.log_every_rank("particles on " + std::to_string(ranks) + " ranks: this rank owns " +
                            std::to_string(d.owned()) + " particles and holds " + std::to_string(d.ghosts()) +
                            " ghost copies (ghost range " + io::CsvWriter::number(d.ghost_range()) +
                            " m, migration margin " + io::CsvWriter::number(d.margin()) + " m)");
  }
  const double dt = particles.dt();
  log.line("DEM: " + std::to_string(particles.count()) + " particles placed, dt = " +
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
    throw RunComplete("the checkpoint at step " + std::to_string(particles.steps()) +
                      " is the end of the main phase (" + dem_p.where("end_time") + " = " +
                      io::CsvWriter::number(end_time) +
                      " s): nothing to continue; the run's results are left as they are");
  io::CsvWriter monitor(run.monitor_path("dem"),
                        {"time", "phase", "particles", "kinetic_translational", "kinetic_rotational",
                         "contacts", "wall_contacts", "rms_speed", "momentum_z", "wall_impulse_z"},
                        {"s", "-", "-", "J", "J", "-", "-", "m/s", "kg m/s", "N s"}, restarting,
                        restarting ? particles.time() + 0.5 * dt : std::numeric_limits<double>::infinity());
  const double monitor_interval = out_p.real("monitor_interval");
  const double progress_interval = out_p.real("progress_interval");
  double next_monitor = 0.0;
  auto last_progress = Clock::now();
  long particle_steps = 0;
  auto write_monitor = [&](const char* phase) {
    const parallel::DistributedTotals t = particles.totals();
    monitor.row({io::CsvWriter::number(particles.time()), phase, std::to_string(t.particles),
                 io::CsvWriter::number(t.translational_energy), io::CsvWriter::number(t.rotational_energy),
                 std::to_string(t.contacts), std::to_string(t.wall_contacts), io::CsvWriter::number(t.rms_speed),
                 io::CsvWriter::number(t.momentum.z), io::CsvWriter::number(t.wall_impulse.z)});
  };

  // Checkpoints: the state at the top of a loop iteration of its phase, with
  // that phase's schedule, so the restarted run enters the same iteration.
  const std::string deck_text = [&] {
    YAML::Emitter e;
    e << root.node();
    return std::string(e.c_str());
  }();
  std::unique_ptr<coupling::CfdDemCoupler> coupler;
  double checkpoint_seconds = 0.0, checkpoint_write_seconds = 0.0;  // the last one's: all, its file
  auto checkpoint_to = [&](const std::filesystem::path& path, io::ExtraArray schedule) {
    const auto begin = Clock::now();
    io::CheckpointData c;
    particles.fill_checkpoint(c);
    std::ostringstream rng;
    rng << scene.rng;
    c.rng_state = rng.str();
    c.deck = deck_text;
    c.extras.push_back(std::move(schedule));
    if (coupler)
      for (auto& a : scene.gas->checkpoint_state()) c.extras.push_back(std::move(a));
    // One file for all ranks, written by all together.
    const auto write_begin = Clock::now();
    io::write_checkpoint(path, c, MPI_COMM_WORLD);
    checkpoint_seconds = std::chrono::duration<double>(Clock::now() - begin).count();
    checkpoint_write_seconds = std::chrono::duration<double>(Clock::now() - write_begin).count();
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
    if (particles.distributed()) {
      // Writing it needs every rank, and the others are not here.
      saved = "; on several ranks its state is not saved";
    } else try {
      const auto path = run.path() / "checkpoints" / ("blown_up_" + std::to_string(particles.steps()) + ".h5");
      checkpoint_to(path, io::ExtraArray::doubles("blown_up", {1}, {particles.time()}));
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
    if (signal_at_step >= 0 && particles.steps() >= signal_at_step) {
      signal_at_step = -1;
      std::raise(SIGINT);
    }
    try {
      step();
    } catch (const dem::BlowUpError& e) {
      blew_up(e.what(), phase, e.step());
    } catch (const dem::IntegratorError& e) {
      blew_up(e.what(), phase, particles.steps() + 1);
    }
    steps_since_check +=
        scene.gas && std::string(phase) == "main" ? scene.coupling.dem_steps_per_gas_step : 1;
    if (steps_since_check >= guard.check_every) {
      steps_since_check = 0;
      if (auto found = check_blow_up(particles.local(), guard))
        blew_up(found->what + " at t = " + io::CsvWriter::number(particles.time()) + " s", phase,
                particles.steps());
    }
  };
  auto log_repartitions = [&] {
    for (const auto& r : particles.new_repartitions())
      log.line("repartition at t = " + fixed(r.time, 4) + " s: the most particles a rank owns over the mean " +
               fixed(r.imbalance_before, 3) + " -> " + fixed(r.imbalance_after, 3) + " (" +
               dem_p.section("parallel").where("imbalance_threshold") + " = " +
               io::CsvWriter::number(dem_p.section("parallel").real("imbalance_threshold")) + ")");
  };
  auto advance = [&](const char* phase) {
    guarded([&] { particles.step(); }, phase);
    log_repartitions();
    particle_steps += static_cast<long>(particles.count());
    if (particles.time() >= next_monitor) {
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
    log.line("restarted in the fill/settle phase from the checkpoint at t = " + fixed(particles.time(), 6) +
             " s, step " + std::to_string(particles.steps()));
  }
  for (const auto& p : scene.pours) pending += p.remaining;
  if (prepared.initial) {
    settle_time = particles.time();
    log.line("settled bed from " + dem_p.string("initial_state") + ": " +
             std::to_string(particles.count()) + " particles at t = " + fixed(settle_time, 4) +
             " s, rms speed " + io::CsvWriter::number(particles.totals().rms_speed) + " m/s");
  } else if (fill_schedule || (!restarting && (pending > 0 || settle.boolean("enabled")))) {
    const double max_time = settle.real("max_time");
    while (true) {
      const LoopSignals signals =
          poll_ranks(std::chrono::duration<double>(Clock::now() - last_progress).count() > progress_interval, warnings);
      if (signals.stop) {
        std::vector<double> v{next_monitor, next_check, settle_start};
        for (const auto& p : scene.pours) v.insert(v.end(), {static_cast<double>(p.remaining), p.next});
        const std::size_t size = v.size();
        const auto path = checkpoint_to(io::checkpoint_path(out_dir, particles.steps()),
                                        io::ExtraArray::doubles("fill_schedule", {size}, std::move(v)));
        interrupted(log, run, path);
      }
      advance("fill");
      if (pending > 0) {
        pending = pour_due(
            scene, particles.time(), particles.shapes(), particles.local().options().box,
            [&] { return particles.all_particles(); },
            [&](const dem::ParticleState& more) { particles.add_particles(more); });
        if (pending == 0) settle_start = particles.time();
      } else if (!std::isfinite(settle_start)) {
        settle_start = particles.time();
      }
      const double t = particles.time();
      if (signals.progress) {
        last_progress = Clock::now();
        log.line("fill/settle: t = " + fixed(t, 4) + " s, " + std::to_string(particles.count()) +
                 " particles (" + std::to_string(pending) + " to pour), rms speed " +
                 fixed(particles.totals().rms_speed, 5) + " m/s");
      }
      if (pending > 0 || t < next_check) continue;
      next_check = t + settle.real("check_interval");
      if (!settle.boolean("enabled")) break;
      const double v = particles.totals().rms_speed;
      if (v < settle.real("speed_threshold")) break;
      if (t - settle_start > max_time) {
        log.line("WARNING: " + settle.where("max_time") + ": not settled after " + fixed(max_time, 3) +
                 " s (rms speed " + io::CsvWriter::number(v) + " m/s); starting the main phase anyway");
        break;
      }
    }
    settle_time = particles.time();
    log.line("settled at t = " + fixed(settle_time, 4) + " s, rms speed " +
             io::CsvWriter::number(particles.totals().rms_speed) + " m/s");
  }

  // Main phase: orifices open at their times; observers sample.
  auto restored = [&](const char* name, std::size_t k) {
    const io::ExtraArray* a = prepared.restart->find_extra(name);
    if (!a) throw std::runtime_error(std::string("checkpoint lacks '") + name + "'");
    return a->as_doubles().at(k);
  };
  const bool main_restart = main_schedule != nullptr;
  const double t0 = main_restart ? restored("main_schedule", 0) : particles.time();
  const long first_step = main_restart ? static_cast<long>(restored("main_schedule", 1)) : 0;
  if (main_restart) {
    next_monitor = restored("main_schedule", 2);
    log.line("restarted from the checkpoint at t = " + fixed(particles.time(), 6) + " s, step " +
             std::to_string(particles.steps()));
    // Earlier observer output is kept beside the new one, never overwritten,
    // up to the checkpoint's time (its first column is main-phase time).
    for (auto& o : observers) {
      const auto csv = run.monitor_path(o->name());
      if (std::filesystem::exists(csv))
        keep_rows_until(csv, run.monitor_path(o->name() + ".before-step-" + std::to_string(particles.steps())),
                        particles.time() - t0 + 0.5 * dt);
    }
  }
  // Every rank's observers resume from rank 0's rows (the only ones kept),
  // once rank 0 has set them aside.
  if (main_restart && ranks > 1) MPI_Barrier(MPI_COMM_WORLD);
  for (const auto& [wall, open_at] : scene.orifices) particles.set_orifice_open_time(wall, t0 + open_at);
  const MpiObserverComm observer_comm(MPI_COMM_WORLD);
  for (auto& o : observers) o->start(run, observer_comm);
  if (main_restart) {
    std::string resumed, restarted;
    for (auto& o : observers)
      (o->resume(earlier_monitors(out_dir, o->name(), particles.steps())) ? resumed : restarted) += " " + o->name();
    if (!resumed.empty()) log.line("observers continuing from their earlier rows:" + resumed);
    if (!restarted.empty()) log.line("observers starting again from the restart:" + restarted);
  }
  // CFD-DEM: the gas clock starts with the main phase (inlet schedules are
  // in main-phase time), from the settled bed's voidage.
  std::unique_ptr<io::CsvWriter> coupling_monitor;
  std::unique_ptr<gas::GasFieldWriter> fields;
  CouplingTotals totals;
  if (scene.gas) {
    // A restart takes the gas state from the checkpoint (the particles'
    // drag and pressure forces come back with the DEM history).
    const bool exact = [&] {
      if (!main_restart) return true;
      try {
        return scene.gas->restore_state(*prepared.restart);
      } catch (const std::exception& e) {
        throw std::runtime_error("--restart from " + prepared.restart_file + ": " + e.what());
      }
    }();
    if (!exact)
      log.line("restart on " + std::to_string(ranks) + " rank(s) from a checkpoint of " +
               std::to_string(prepared.restart->ranks) +
               ": the gas fields are read in this decomposition's slabs; the pressure solver's multigrid "
               "reuse (each rank's own) is dropped and set up afresh, so the run continues to round-off, "
               "not bit for bit");
    else if (!main_restart)
      scene.gas->set_time(0.0);
    coupler = particles.make_coupler(*scene.gas, scene.drag, scene.coupling);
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
        for (const auto& e : io::list_snapshots(out_dir))
          if (std::filesystem::exists(out_dir / "fields" / ("fields_" + std::to_string(e.step) + ".h5")))
            earlier.emplace_back(e.step, e.time);
      fields = std::make_unique<gas::GasFieldWriter>(out_dir.string(), earlier);
    }
  }
  // A restart keeps each observer on the uninterrupted run's sample times:
  // the first of 0, I, 2I, ... (summed as sample_due sums them) after the
  // checkpoint's time, whose own sample is in the kept rows.
  std::vector<double> next_sample(observers.size(), 0.0);
  if (main_restart)
    for (std::size_t k = 0; k < observers.size(); ++k)
      while (next_sample[k] <= particles.time() - t0 + 1e-12 * dt && observers[k]->interval() > 0.0)
        next_sample[k] += observers[k]->interval();
  // Snapshots carry main-phase time, the clock observers see, so that
  // `sqdem analyze` on them reproduces the in-run observers.
  const double snapshot_interval = out_p.real("snapshot_interval");
  std::unique_ptr<io::SnapshotWriter> snapshots;
  if (snapshot_interval > 0.0)  // one file, every rank its own particles
    snapshots = std::make_unique<io::SnapshotWriter>(out_dir, particles.shapes().shapes, MPI_COMM_WORLD);
  double next_snapshot = main_restart ? restored("main_schedule", 3) : 0.0;
  const double checkpoint_interval = out_p.real("checkpoint_interval");
  double next_checkpoint = checkpoint_interval;
  if (main_restart) next_checkpoint = restored("main_schedule", 4);
  // The gas state in it includes how the pressure solver reuses its
  // multigrid hierarchy, so writing one changes nothing in the run.
  auto write_checkpoint = [&](long main_step) {
    return checkpoint_to(io::checkpoint_path(out_dir, particles.steps()),
                         io::ExtraArray::doubles("main_schedule", {5},
                                                 {t0, static_cast<double>(main_step), next_monitor,
                                                  next_snapshot, next_checkpoint}));
  };
  auto sample_due = [&]() {
    const bool snapshot_due = snapshot_interval > 0.0 && particles.time() - t0 >= next_snapshot - 1e-12 * dt;
    bool any = false;
    for (std::size_t k = 0; k < observers.size(); ++k)
      any = any || particles.time() - t0 >= next_sample[k] - 1e-12 * dt;
    if (!snapshot_due && !any) return;
    if (snapshot_due) {  // collective: every rank writes its own particles and gas slab
      if (snapshots) snapshots->write(particles.owned_particles(), particles.time() - t0, particles.steps());
      if (fields) fields->write(*scene.gas, particles.steps());
      next_snapshot += snapshot_interval;
    }
    if (!any) return;
    // Each rank's own particles: the observers reduce over the ranks (observer_comm).
    ParticleFrameData data = dem::particle_frame(particles.owned_particles(), particles.shapes(),
                                                 particles.local().options().box, particles.time(),
                                                 particles.steps());
    data.time = particles.time() - t0;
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
  // For the test of the warning relay: SQDEM_TEST_WARNING_ON_RANK=r makes
  // rank r alone warn once, at the start of the main phase.
  if (const char* w = std::getenv("SQDEM_TEST_WARNING_ON_RANK"); w && std::atoi(w) == rank)
    log.line("WARNING: a test warning of rank " + std::to_string(rank) + " only (SQDEM_TEST_WARNING_ON_RANK)");
  const auto main_start = Clock::now();
  auto coupled_step = [&]() {
    coupling::CouplingStepStats st;
    guarded([&] { st = coupler->step(); }, "main");
    max_drag_number = std::max(max_drag_number, st.max_drag_number);
    particle_steps += static_cast<long>(st.dem_steps) * static_cast<long>(particles.count());
    totals.add(st);
    if (particles.time() >= next_monitor) {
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
    if (coupler) {
      coupled_step();
      log_repartitions();
    } else {
      advance("main");
    }
    sample_due();
    if (checkpoint_interval > 0.0 && particles.time() - t0 >= next_checkpoint - 1e-12 * dt) {
      next_checkpoint += checkpoint_interval;
      const std::string path = write_checkpoint(s + 1).string();
      log.line("checkpoint " + path + " (" + fixed(checkpoint_seconds, 3) + " s, the file " +
               fixed(checkpoint_write_seconds, 3) + " s)");
    }
    const LoopSignals signals =
        poll_ranks(std::chrono::duration<double>(Clock::now() - last_progress).count() > progress_interval, warnings);
    if (signals.stop) interrupted(log, run, write_checkpoint(s + 1));
    if (signals.progress) {
      last_progress = Clock::now();
      // Rate and time left from the steps this process made (a restart
      // starts at first_step).
      const double done = static_cast<double>(s + 1) / static_cast<double>(main_steps);
      const double elapsed = std::chrono::duration<double>(Clock::now() - main_start).count();
      const double rate = static_cast<double>(s + 1 - first_step) / elapsed;
      log.line("main: t = " + fixed(particles.time() - t0, 4) + " / " + fixed(end_time, 4) + " s (" +
               fixed(100.0 * done, 1) + "%), " + fixed(rate, 1) + " steps/s, " +
               std::to_string(particles.count()) + " particles, about " +
               fixed(static_cast<double>(main_steps - s - 1) / rate, 0) + " s left");
    }
  }
  write_monitor("main");
  if (checkpoint_interval > 0.0) {
    const std::string path = write_checkpoint(main_steps).string();
    log.line("final checkpoint " + path + " (" + fixed(checkpoint_seconds, 3) + " s, the file " +
             fixed(checkpoint_write_seconds, 3) + " s)");
  }
  const double main_wall = std::chrono::duration<double>(Clock::now() - main_start).count();
  const double main_particle_steps =
      static_cast<double>(main_steps - first_step) *
      static_cast<double>(coupler ? scene.coupling.dem_steps_per_gas_step : 1) *
      static_cast<double>(particles.count());

  YAML::Node summary(YAML::NodeType::Map);
  const double wall_time = std::chrono::duration<double>(Clock::now() - wall_start).count();
  summary["particles_final"] = static_cast<long>(particles.count());
  summary["particles_deleted"] = particles.deleted();
  summary["steps"] = particles.steps();
  summary["dt_s"] = dt;
  summary["rayleigh_time_s"] = scene.rayleigh_time;
  summary["settle_time_s"] = settle_time;
  summary["main_phase_s"] = particles.time() - t0;
  summary["particle_steps"] = particle_steps;
  summary["particle_steps_per_s"] = wall_time > 0.0 ? static_cast<double>(particle_steps) / wall_time : 0.0;
  // The main phase alone (what bench/dem compares): no insertion or settling.
  summary["main_wall_time_s"] = main_wall;
  summary["main_particle_steps_per_s"] = main_wall > 0.0 ? main_particle_steps / main_wall : 0.0;
  summary["snapshots"] = snapshots ? static_cast<long>(snapshots->snapshots().size()) : 0L;
  // The final state's deepest contact (what the guard checks; bench/stability reads it).
  summary["max_overlap_fraction"] = particles.max_overlap_fraction();
  const contact::ContactCounters c = particles.counters();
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
  contact["neighbour_rebuilds"] = particles.rebuilds();
  // On several ranks: of this rank's present solver only.
  const dem::DemSolver& local = particles.local();
  contact["trimmed_rebuilds"] = local.trimmed_rebuilds();
  contact["trimmed_pairs"] = local.trimmed_pairs();
  contact["mover_resets"] = local.mover_resets();
  contact["spatial_sorts"] = local.spatial_sorts();
  summary["contact"] = contact;
  const dem::DemTimers tm = particles.timers();
  YAML::Node timers;
  timers["broad_phase_s"] = tm.broad;
  timers["narrow_phase_s"] = tm.narrow;
  timers["forces_s"] = tm.forces;
  timers["integration_s"] = tm.integration;
  summary["timers"] = timers;
  {
    // The peak resident memory of every rank (getrusage: kB on Linux), so a
    // run shows whether adding ranks lowers what one rank needs.
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::vector<long> peak(static_cast<std::size_t>(ranks));
    long mine = usage.ru_maxrss;
    MPI_Allgather(&mine, 1, MPI_LONG, peak.data(), 1, MPI_LONG, MPI_COMM_WORLD);
    for (long kb : peak) summary["peak_memory_mb_per_rank"].push_back(static_cast<double>(kb) / 1024.0);
  }
  if (const parallel::DistributedDem* d = particles.distributed_dem()) {
    // This rank's share and costs (rank 0's in the summary; each rank's log has its own).
    YAML::Node n;
    n["ranks"] = ranks;
    n["owned"] = d->owned();
    n["ghosts"] = d->ghosts();
    n["ghost_range_m"] = d->ghost_range();
    n["migrations"] = d->migrations();
    n["repartitions"] = d->repartitions();
    n["dem_step_s"] = d->timers().dem;
    n["ghost_refresh_s"] = d->timers().ghosts;
    n["migration_s"] = d->timers().migration;
    n["bytes_sent"] = d->timers().bytes_sent;
    summary["distributed"] = n;
    warnings.log_every_rank("distributed: " + std::to_string(d->migrations()) + " migrations (" +
             fixed(d->timers().migration, 2) + " s), ghost refresh " + fixed(d->timers().ghosts, 2) +
             " s, local DEM steps " + fixed(d->timers().dem, 2) + " s, " +
             fixed(d->timers().bytes_sent / 1e6, 1) + " MB sent");
  }
  if (coupler) {
    summary["coupling"] = totals.summary(*coupler, *scene.gas);
    log.line(CouplingTotals::gas_step_line(*scene.gas));
  }
  for (auto& o : observers) summary["observers"][o->name()] = o->finish();
  warnings.forward();  // those since the last poll
  log.line("DEM done: " + std::to_string(particles.steps()) + " steps, " +
           fixed(summary["particle_steps_per_s"].as<double>(), 0) + " particle-steps/s, " +
           std::to_string(c.fallbacks) + " narrow-phase fallbacks, " + std::to_string(c.failures) +
           " failures");
  return summary;
}

}  // namespace sqdem::sim
