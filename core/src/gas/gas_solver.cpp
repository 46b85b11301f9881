// Volume-averaged Navier-Stokes on a MAC grid with PISO (see gas_solver.hpp
// and docs/gas.md for the discrete equations).
//
// Storage: every field (cell scalars and the three face-velocity components)
// lives in a padded array over i in [-G, nx+G], j in [-G, ny+G] and local
// planes kl in [-G, nzl+G] (kl = k - k_begin). Face component d at index I is
// the velocity on the LOW d-face of cell I. G = 2 ghost layers because the
// TVD schemes read two upwind values; ghosts come from the boundary
// conditions, periodic wrap, or the neighbouring ranks (MPI plane exchange).
#include <sqdem/gas/gas_solver.hpp>

#include <mpi.h>
#include <Kokkos_Core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace sqdem::gas {

// ---------------------------------------------------------------- schedule --

Vec3 InletSchedule::at(double t) const {
  std::size_t i = 0;
  while (i + 1 < times.size() && t >= times[i + 1]) ++i;
  return velocities.empty() ? Vec3{0.0, 0.0, 0.0} : velocities[i];
}

double InletSchedule::next_change_after(double t) const {
  for (double ti : times)
    if (ti > t) return ti;
  return std::numeric_limits<double>::infinity();
}

std::string to_string(GasBoundaryType t) {
  switch (t) {
    case GasBoundaryType::wall:
      return "wall";
    case GasBoundaryType::inlet:
      return "inlet";
    case GasBoundaryType::outlet:
      return "outlet";
    case GasBoundaryType::periodic:
      return "periodic";
  }
  return "?";
}
std::string to_string(ConvectionScheme s) {
  switch (s) {
    case ConvectionScheme::central:
      return "central";
    case ConvectionScheme::upwind:
      return "upwind";
    case ConvectionScheme::van_leer:
      return "van-leer";
    case ConvectionScheme::minmod:
      return "minmod";
  }
  return "?";
}
std::string to_string(TimeScheme s) {
  return s == TimeScheme::crank_nicolson ? "crank-nicolson" : "implicit-euler";
}

std::vector<std::string> GasOptions::validate() const {
  std::vector<std::string> p;
  if (!(density > 0.0)) p.push_back("density must be > 0");
  if (!(viscosity >= 0.0)) p.push_back("viscosity must be >= 0");
  if (!(dt > 0.0)) p.push_back("dt must be > 0");
  if (!(cfl > 0.0)) p.push_back("cfl must be > 0");
  if (n_correctors < 1) p.push_back("n_correctors must be >= 1");
  if (max_momentum_sweeps < 1) p.push_back("max_momentum_sweeps must be >= 1");
  if (!(momentum_tolerance > 0.0)) p.push_back("momentum_tolerance must be > 0");
  bool inlet = false, outlet = false;
  for (int d = 0; d < 3; ++d) {
    const bool lo = boundaries[2 * d].type == GasBoundaryType::periodic;
    const bool hi = boundaries[2 * d + 1].type == GasBoundaryType::periodic;
    if (lo != hi) p.push_back("periodic must be set on both faces of direction " + std::string(1, "xyz"[d]));
  }
  for (int f = 0; f < kNumBoxFaces; ++f) {
    const GasBoundary& b = boundaries[f];
    inlet |= b.type == GasBoundaryType::inlet;
    outlet |= b.type == GasBoundaryType::outlet;
    if (b.type == GasBoundaryType::inlet) {
      const auto& s = b.schedule;
      if (s.times.empty() || s.times.size() != s.velocities.size())
        p.push_back("inlet " + to_string(static_cast<BoxFace>(f)) +
                    ": schedule needs as many times as velocities (at least one)");
      for (std::size_t i = 1; i < s.times.size(); ++i)
        if (!(s.times[i] > s.times[i - 1]))
          p.push_back("inlet " + to_string(static_cast<BoxFace>(f)) + ": schedule times must increase");
    }
  }
  if (inlet && !outlet) p.push_back("an inlet needs an outlet (an incompressible gas cannot accumulate)");
  for (auto& s : pressure.validate()) p.push_back("pressure_solver: " + s);
  return p;
}

// ------------------------------------------------------------------ fields --

namespace {

constexpr int G = 2;  // ghost layers

struct Padded {
  int sx = 0, sy = 0, sz = 0;
  std::vector<double> v;
  Padded() = default;
  Padded(int nx, int ny, int nzl)
      : sx(nx + 1 + 2 * G),
        sy(ny + 1 + 2 * G),
        sz(nzl + 1 + 2 * G),
        v(static_cast<std::size_t>(sx) * sy * sz, 0.0) {}
  std::size_t at(int i, int j, int k) const {
    return static_cast<std::size_t>(i + G) +
           static_cast<std::size_t>(sx) *
               (static_cast<std::size_t>(j + G) + static_cast<std::size_t>(sy) * (k + G));
  }
  double& operator()(int i, int j, int k) { return v[at(i, j, k)]; }
  double operator()(int i, int j, int k) const { return v[at(i, j, k)]; }
  std::size_t plane() const { return static_cast<std::size_t>(sx) * sy; }
};

struct Idx {
  int i, j, k;
  Idx operator+(const Idx& o) const { return {i + o.i, j + o.j, k + o.k}; }
  Idx operator-(const Idx& o) const { return {i - o.i, j - o.j, k - o.k}; }
};
constexpr Idx kUnit[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
inline double get(const Padded& f, const Idx& c) { return f(c.i, c.j, c.k); }
inline double& ref(Padded& f, const Idx& c) { return f(c.i, c.j, c.k); }

// Host 3D loop over [b0,e0) x [b1,e1) x [b2,e2), flattened to one range
// (i fastest); each iteration writes only its own entries.
template <class F>
void for_range(const char* name, const std::array<int, 3>& b, const std::array<int, 3>& e, const F& f) {
  if (e[0] <= b[0] || e[1] <= b[1] || e[2] <= b[2]) return;
  const long n0 = e[0] - b[0], n1 = e[1] - b[1], n2 = e[2] - b[2];
  Kokkos::parallel_for(name, Kokkos::RangePolicy<Kokkos::DefaultHostExecutionSpace>(0, n0 * n1 * n2),
                       [&](long q) {
                         f(Idx{b[0] + static_cast<int>(q % n0), b[1] + static_cast<int>((q / n0) % n1),
                               b[2] + static_cast<int>(q / (n0 * n1))});
                       });
}
template <class F>
double max_range(const char* name, const std::array<int, 3>& b, const std::array<int, 3>& e, const F& f) {
  double m = 0.0;
  if (e[0] <= b[0] || e[1] <= b[1] || e[2] <= b[2]) return m;
  const long n0 = e[0] - b[0], n1 = e[1] - b[1], n2 = e[2] - b[2];
  Kokkos::parallel_reduce(
      name, Kokkos::RangePolicy<Kokkos::DefaultHostExecutionSpace>(0, n0 * n1 * n2),
      [&](long q, double& acc) {
        acc = std::max(acc, f(Idx{b[0] + static_cast<int>(q % n0), b[1] + static_cast<int>((q / n0) % n1),
                                  b[2] + static_cast<int>(q / (n0 * n1))}));
      },
      Kokkos::Max<double>(m));
  return m;
}

// Limited convected value between the upwind value uu, its far-upwind
// neighbour uuu and the downwind value ud.
inline double convected(ConvectionScheme s, double uuu, double uu, double ud) {
  switch (s) {
    case ConvectionScheme::central:
      return 0.5 * (uu + ud);
    case ConvectionScheme::upwind:
      return uu;
    case ConvectionScheme::van_leer:
    case ConvectionScheme::minmod: {
      const double den = ud - uu;
      if (std::abs(den) < 1e-300) return uu;
      const double r = (uu - uuu) / den;
      const double psi = s == ConvectionScheme::van_leer ? (r + std::abs(r)) / (1.0 + std::abs(r))
                                                         : std::max(0.0, std::min(1.0, r));
      return uu + 0.5 * psi * den;
    }
  }
  return uu;
}

enum class Kind { scalar, pressure, velocity };

}  // namespace

// ------------------------------------------------------------------- impl --

struct GasSolver::Impl {
  StructuredGrid grid;
  GasOptions opt;
  std::unique_ptr<PressureSolver> psolver;
  int n[3];
  int nzl, kb;
  bool periodic[3];
  bool first_rank, last_rank;
  double h[3];
  double theta;

  Padded u[3], u_old[3], E_old[3], E_older[3], eps, eps_old, p, fx[3], beta, aP[3], uhat[3];
  std::vector<double> mass_res;
  double t = 0.0, dt_prev = 0.0;
  long steps = 0;
  bool have_E_older = false;

  Impl(const StructuredGrid& g, const GasOptions& o) : grid(g), opt(o) {
    for (int d = 0; d < 3; ++d) {
      n[d] = g.cells(d);
      h[d] = g.spacing(d);
      periodic[d] = o.boundaries[2 * d].type == GasBoundaryType::periodic;
    }
    kb = g.k_begin();
    nzl = g.k_end() - g.k_begin();
    first_rank = g.rank() == 0;
    last_rank = g.rank() == g.num_ranks() - 1;
    theta = o.time_scheme == TimeScheme::crank_nicolson ? 0.5 : 1.0;
    if (nzl < G) throw std::invalid_argument("GasSolver: every rank needs at least 2 k-planes");
    auto make = [&] { return Padded(n[0], n[1], nzl); };
    for (int d = 0; d < 3; ++d) {
      u[d] = make(), u_old[d] = make(), E_old[d] = make(), E_older[d] = make();
      fx[d] = make(), aP[d] = make(), uhat[d] = make();
    }
    eps = make(), eps_old = make(), p = make(), beta = make();
    std::fill(eps.v.begin(), eps.v.end(), 1.0);
    eps_old.v = eps.v;
    mass_res.assign(static_cast<std::size_t>(g.num_owned_cells()), 0.0);

    BoundaryConditions bcs;
    for (int f = 0; f < kNumBoxFaces; ++f) {
      const GasBoundary& b = o.boundaries[f];
      bcs[f] = b.type == GasBoundaryType::periodic ? BoundaryCondition::periodic()
               : b.type == GasBoundaryType::outlet ? BoundaryCondition::dirichlet(b.pressure)
                                                   : BoundaryCondition::neumann(0.0);
    }
    psolver = std::make_unique<PressureSolver>(grid, bcs, o.pressure);
  }

  const GasBoundary& bc(int axis, bool upper) const { return opt.boundaries[2 * axis + (upper ? 1 : 0)]; }

  // Owned cell range (local planes).
  std::array<int, 3> cell_end() const { return {n[0], n[1], nzl}; }
  // Owned face range of component d: non-periodic directions own face n too
  // (along z only the last rank).
  std::array<int, 3> face_end(int d) const {
    std::array<int, 3> e = cell_end();
    if (!periodic[d] && (d < 2 || last_rank)) e[static_cast<std::size_t>(d)] += 1;
    return e;
  }
  int global_index(int d, const Idx& c) const { return d == 0 ? c.i : d == 1 ? c.j : c.k + kb; }
  // Face of component d at c is a boundary face of the box (non-periodic).
  int boundary_side(int d, const Idx& c) const {  // -1 low, +1 high, 0 interior
    if (periodic[d]) return 0;
    const int g = global_index(d, c);
    return g == 0 ? -1 : g == n[d] ? 1 : 0;
  }
  bool is_unknown(int d, const Idx& c) const {
    const int s = boundary_side(d, c);
    return s == 0 || bc(d, s > 0).type == GasBoundaryType::outlet;
  }

  // ---- ghost filling ----
  // Ghosts of axis a over the full padded range of the other two axes. Each
  // line along a is addressed by its base offset and the stride of a (the
  // per-point index lambdas this replaced cost ~40 ns a point and made ghost
  // filling the largest part of a small grid's gas step); the boundary data
  // of each side are read once per call, not per point.
  void fill_axis(Padded& f, int a, Kind kind, int comp, double time) {
    const int na = n[a];
    const int o0 = (a + 1) % 3, o1 = (a + 2) % 3;
    auto ext = [&](int ax) { return ax == 2 ? nzl + G : n[ax] + G; };
    const std::ptrdiff_t strides[3] = {1, static_cast<std::ptrdiff_t>(f.sx),
                                       static_cast<std::ptrdiff_t>(f.sx) * f.sy};
    const std::ptrdiff_t st = strides[a];
    const bool normal = kind == Kind::velocity && comp == a;
    const int n_local = a == 2 ? nzl : na;  // local plane count along z
    struct SideData {
      bool mine;
      GasBoundaryType type;
      bool superficial;
      double inlet_normal, inlet_comp, pressure;
    } sides[2];
    for (int side = 0; side < 2; ++side) {
      const GasBoundary& b = bc(a, side == 1);
      const bool inlet = b.type == GasBoundaryType::inlet;
      sides[side] = {a < 2 || (side == 0 ? first_rank : last_rank),     b.type,
                     inlet && b.superficial && face_voidage != nullptr, inlet ? b.schedule.at(time)[a] : 0.0,
                     inlet ? b.schedule.at(time)[comp] : 0.0,           b.pressure};
    }
    for (int s2 = -G; s2 <= ext(o1); ++s2)
      for (int s1 = -G; s1 <= ext(o0); ++s1) {
        Idx c{0, 0, 0};
        int* comps[3] = {&c.i, &c.j, &c.k};
        *comps[o0] = s1;
        *comps[o1] = s2;
        const std::size_t base = f.at(c.i, c.j, c.k);  // axis-a index 0 of this line
        double* line = f.v.data() + base;
        auto at = [&](int ia) -> double& { return line[ia * st]; };
        if (periodic[a]) {
          for (int m = 1; m <= G; ++m) at(-m) = at(na - m);
          for (int m = 0; m <= G; ++m) at(na + m) = at(m);
          continue;
        }
        for (int side = 0; side < 2; ++side) {
          const SideData& b = sides[side];
          if (!b.mine) continue;
          if (normal) {
            const int bf = side == 0 ? 0 : n_local;
            if (b.type == GasBoundaryType::wall) at(bf) = 0.0;
            if (b.type == GasBoundaryType::inlet) {
              at(bf) = b.inlet_normal;
              if (b.superficial) {
                const int inner = side == 0 ? 0 : n_local - 1;
                at(bf) /= face_voidage->v[base + static_cast<std::size_t>(inner * st)];
              }
            }
            for (int m = 1; m <= G; ++m) at(side == 0 ? -m : n_local + m) = at(bf);
          } else {
            for (int m = 0; m < G + (side == 1 ? 1 : 0); ++m) {
              const int ghost = side == 0 ? -1 - m : n_local + m;
              const int mirror = std::clamp(side == 0 ? m : n_local - 1 - m, 0, n_local - 1);
              const double in = at(mirror);
              double val = in;
              if (kind == Kind::velocity) {
                if (b.type == GasBoundaryType::wall) val = -in;
                if (b.type == GasBoundaryType::inlet) val = 2.0 * b.inlet_comp - in;
              } else if (kind == Kind::pressure && b.type == GasBoundaryType::outlet) {
                val = 2.0 * b.pressure - in;
              }
              at(ghost) = val;
            }
          }
        }
      }
  }

  void exchange_z(Padded& f) {
    const int P = grid.num_ranks(), r = grid.rank();
    const int up = (r + 1 < P) ? r + 1 : (periodic[2] ? 0 : MPI_PROC_NULL);
    const int down = (r > 0) ? r - 1 : (periodic[2] ? P - 1 : MPI_PROC_NULL);
    const std::size_t np = f.plane() * G;
    const int count = static_cast<int>(np);
    // Up: my top G planes become the upper neighbour's planes [-G, 0).
    MPI_Sendrecv(&f.v[f.at(-G, -G, nzl - G)], count, MPI_DOUBLE, up, 11, &f.v[f.at(-G, -G, -G)], count,
                 MPI_DOUBLE, down, 11, grid.comm(), MPI_STATUS_IGNORE);
    // Down: my planes [0, G) become the lower neighbour's planes [nzl, nzl+G).
    MPI_Sendrecv(&f.v[f.at(-G, -G, 0)], count, MPI_DOUBLE, down, 12, &f.v[f.at(-G, -G, nzl)], count,
                 MPI_DOUBLE, up, 12, grid.comm(), MPI_STATUS_IGNORE);
  }

  void fill(Padded& f, Kind kind, int comp, double time) {
    const auto t0 = std::chrono::steady_clock::now();
    fill_axis(f, 0, kind, comp, time);
    fill_axis(f, 1, kind, comp, time);
    // Neighbouring slabs (periodic z: rank 0 and the last rank are
    // neighbours; one rank sends to itself), then the z boundary planes of the
    // end ranks.
    exchange_z(f);
    if (!periodic[2]) fill_axis(f, 2, kind, comp, time);
    ghost_fill_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  // Time spent in fill() since construction; sections of step() subtract it.
  double ghost_fill_s = 0.0;
  GasTimers timers;

  // Wall time of a section of step() without the ghost filling inside it.
  struct Lap {
    const Impl* m;
    std::chrono::steady_clock::time_point t;
    double ghosts;
    explicit Lap(const Impl* impl)
        : m(impl), t(std::chrono::steady_clock::now()), ghosts(impl->ghost_fill_s) {}
    // Adds the time since the last call (or construction) to acc, restarts.
    void to(double& acc) {
      const auto now = std::chrono::steady_clock::now();
      acc += std::chrono::duration<double>(now - t).count() - (m->ghost_fill_s - ghosts);
      t = now;
      ghosts = m->ghost_fill_s;
    }
  };
  // Velocity ghosts at `time`; superficial inlets divide by the voidage of
  // that time level (eps_old for the old level, else eps).
  const Padded* face_voidage = nullptr;
  void fill_velocity(double time, const Padded* voidage = nullptr) {
    face_voidage = voidage ? voidage : &eps;
    for (int d = 0; d < 3; ++d) fill(u[d], Kind::velocity, d, time);
  }

  // Face voidage of direction d at face index c (average of the two cells).
  double eps_face(const Padded& e, int d, const Idx& c) const {
    const Idx m = c - kUnit[d];
    if (m.i < -G || m.j < -G || m.k < -G) return get(e, c);
    return 0.5 * (get(e, c) + get(e, m));
  }

  // Mass-flux field E_d = eps_f u_d over the padded range.
  void mass_flux(const Padded& e, const Padded (&vel)[3], Padded (&out)[3]) const {
    for (int d = 0; d < 3; ++d)
      for_range("gas::mass_flux", {-G, -G, -G}, {n[0] + G + 1, n[1] + G + 1, nzl + G + 1},
                [&](const Idx& c) { ref(out[d], c) = eps_face(e, d, c) * get(vel[d], c); });
  }

  // theta-weighted operator L_d(u) = -div(eps rho u_conv u_d) + eps_f div tau_d at
  // face c, with the convecting mass flux Ec; also its (upwind) diagonal.
  double L(int d, const Idx& c, const Padded (&vel)[3], const Padded (&Ec)[3], double& diag) const {
    const double rho = opt.density, mu = opt.viscosity;
    double conv = 0.0, visc = 0.0, dg = 0.0;
    const Idx ed = kUnit[d];
    for (int a = 0; a < 3; ++a) {
      const Idx ea = kUnit[a];
      // Flux through the momentum-CV face between u_d[J] and u_d[J + e_a].
      auto flux = [&](const Idx& J, double& m) {
        m = 0.5 * rho * (get(Ec[a], J + ea) + get(Ec[a], J + ea - ed));
        const double phi =
            m >= 0.0
                ? convected(opt.convection, get(vel[d], J - ea), get(vel[d], J), get(vel[d], J + ea))
                : convected(opt.convection, get(vel[d], J + ea + ea), get(vel[d], J + ea), get(vel[d], J));
        return m * phi;
      };
      double mh, ml;
      const double fh = flux(c, mh), fl = flux(c - ea, ml);
      conv += (fh - fl) / h[a];
      dg += (std::max(mh, 0.0) + std::max(-ml, 0.0)) / h[a];
      auto stress = [&](const Idx& J) {
        return mu * ((get(vel[d], J + ea) - get(vel[d], J)) / h[a] +
                     (get(vel[a], J + ea) - get(vel[a], J + ea - ed)) / h[d]);
      };
      visc += (stress(c) - stress(c - ea)) / h[a];
    }
    const double ef = eps_face(eps, d, c);
    double vdiag = 0.0;
    for (int a = 0; a < 3; ++a) vdiag += 2.0 * mu / (h[a] * h[a]);
    vdiag += 2.0 * mu / (h[d] * h[d]);
    diag = dg + ef * vdiag;
    return -conv + ef * visc;
  }

  // Face pressure gradient of component d at face c (half-cell distance on an outlet face).
  double grad_p(int d, const Idx& c) const {
    const int s = boundary_side(d, c);
    if (s < 0) return (get(p, c) - bc(d, false).pressure) / (0.5 * h[d]);
    if (s > 0) return (bc(d, true).pressure - get(p, c - kUnit[d])) / (0.5 * h[d]);
    return (get(p, c) - get(p, c - kUnit[d])) / h[d];
  }

  double time_step() const {
    double dt = opt.dt;
    if (opt.adaptive_dt) {
      double rate = 0.0;
      for (int d = 0; d < 3; ++d)
        rate = std::max(rate, max_range("gas::cfl", {0, 0, 0}, face_end(d),
                                        [&](const Idx& c) { return std::abs(get(u[d], c)) / h[d]; }));
      MPI_Allreduce(MPI_IN_PLACE, &rate, 1, MPI_DOUBLE, MPI_MAX, grid.comm());
      if (rate > 0.0) dt = std::min(dt, opt.cfl / rate);
      // Land exactly on the next inlet schedule change.
      double next = std::numeric_limits<double>::infinity();
      for (const auto& b : opt.boundaries)
        if (b.type == GasBoundaryType::inlet) next = std::min(next, b.schedule.next_change_after(t));
      if (t + dt > next)
        dt = next - t;
      else if (t + 1.5 * dt > next)
        dt = 0.5 * (next - t);  // avoid a sliver step
    }
    return dt;
  }

  std::vector<double> owned_copy(const Padded& f) const {
    std::vector<double> out(static_cast<std::size_t>(grid.num_owned_cells()));
    for (int k = 0; k < nzl; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) out[static_cast<std::size_t>(i + n[0] * (j + n[1] * k))] = f(i, j, k);
    return out;
  }

  GasStepStats step();
  void divergence(const Padded (&vel)[3], double dt, std::vector<double>& out) const;
};

void GasSolver::Impl::divergence(const Padded (&vel)[3], double dt, std::vector<double>& out) const {
  out.assign(static_cast<std::size_t>(grid.num_owned_cells()), 0.0);
  for_range("gas::divergence", {0, 0, 0}, cell_end(), [&](const Idx& c) {
    double div = 0.0;
    for (int d = 0; d < 3; ++d) {
      const Idx up = c + kUnit[d];
      div += (eps_face(eps, d, up) * get(vel[d], up) - eps_face(eps, d, c) * get(vel[d], c)) / h[d];
    }
    const std::size_t l = static_cast<std::size_t>(c.i + n[0] * (c.j + n[1] * c.k));
    out[l] = div + (get(eps, c) - get(eps_old, c)) / dt;
  });
}

GasStepStats GasSolver::Impl::step() {
  GasStepStats st;
  GasStepTimes& T = st.times;
  const auto step_start = std::chrono::steady_clock::now();
  const double ghosts_at_start = ghost_fill_s;
  Lap lap(this);
  const double dt = time_step();
  const double t_new = t + dt;
  const double rho = opt.density;
  st.dt = dt;

  // Voidage ghosts at both levels; the old level's mass flux and velocities.
  fill(eps, Kind::scalar, 0, t_new);
  fill(eps_old, Kind::scalar, 0, t);
  fill(beta, Kind::scalar, 0, t);
  for (int d = 0; d < 3; ++d) fill(fx[d], Kind::scalar, 0, t);
  fill(p, Kind::pressure, 0, t);
  fill_velocity(t, &eps_old);
  for (int d = 0; d < 3; ++d) u_old[d].v = u[d].v;
  mass_flux(eps_old, u_old, E_old);
  // Convecting mass flux at t + dt/2: extrapolated (second order) for CN.
  Padded Ec[3];
  for (int d = 0; d < 3; ++d) {
    Ec[d] = E_old[d];
    if (theta < 1.0 && have_E_older) {
      const double r = 0.5 * dt / dt_prev;
      for (std::size_t q = 0; q < Ec[d].v.size(); ++q) Ec[d].v[q] += r * (E_old[d].v[q] - E_older[d].v[q]);
    }
  }
  // Explicit part of each face equation: old-time terms and sources.
  Padded rhs[3];
  for (int d = 0; d < 3; ++d) {
    rhs[d] = Padded(n[0], n[1], nzl);
    for_range("gas::explicit", {0, 0, 0}, face_end(d), [&](const Idx& c) {
      if (!is_unknown(d, c)) return;
      double diag;
      const double l_old = (1.0 - theta) > 0.0 ? L(d, c, u_old, Ec, diag) : 0.0;
      const double e_old = eps_face(eps_old, d, c), e_new = eps_face(eps, d, c);
      const double f = 0.5 * (get(fx[d], c) + get(fx[d], c - kUnit[d]));
      ref(rhs[d], c) = rho * e_old * get(u_old[d], c) / dt + (1.0 - theta) * l_old +
                       0.5 * (e_old + e_new) * rho * opt.gravity[d] - f;
      (void)diag;
    });
  }
  // a_P of each face and the residual of everything but the pressure:
  // R0 = rhs - (rho eps/dt + beta) u + theta L(u); H(u) = a_P u + R0.
  auto residual0 = [&](int d, const Idx& c, double& ap) {
    double diag;
    const double l_new = L(d, c, u, Ec, diag);
    const double e_new = eps_face(eps, d, c);
    const double b = 0.5 * (get(beta, c) + get(beta, c - kUnit[d]));
    ap = rho * e_new / dt + b + theta * diag;
    return get(rhs[d], c) - (rho * e_new / dt + b) * get(u[d], c) + theta * l_new;
  };

  // ---- momentum predictor: Jacobi sweeps with the old pressure ----
  lap.to(T.explicit_terms_s);
  fill_velocity(t_new);
  double scale = 0.0;
  for (int d = 0; d < 3; ++d)
    scale = std::max(scale, max_range("gas::umax", {0, 0, 0}, face_end(d),
                                      [&](const Idx& c) { return std::abs(get(u[d], c)); }));
  for (const auto& b : opt.boundaries)
    if (b.type == GasBoundaryType::inlet)
      for (const auto& v : b.schedule.velocities)
        scale = std::max(scale, std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]));
  MPI_Allreduce(MPI_IN_PLACE, &scale, 1, MPI_DOUBLE, MPI_MAX, grid.comm());
  scale = std::max(scale, 1e-30);
  st.momentum_converged = false;
  for (int sweep = 0; sweep < opt.max_momentum_sweeps; ++sweep) {
    double change = 0.0;
    for (int d = 0; d < 3; ++d) {
      uhat[d].v = u[d].v;  // scratch: the next Jacobi iterate
      change = std::max(change, max_range("gas::predictor", {0, 0, 0}, face_end(d), [&](const Idx& c) {
                          if (!is_unknown(d, c)) return 0.0;
                          double ap;
                          const double r = residual0(d, c, ap) - eps_face(eps, d, c) * grad_p(d, c);
                          const double du = r / ap;
                          ref(uhat[d], c) = get(u[d], c) + du;
                          return std::abs(du);
                        }));
    }
    for (int d = 0; d < 3; ++d) u[d].v.swap(uhat[d].v);
    fill_velocity(t_new);
    MPI_Allreduce(MPI_IN_PLACE, &change, 1, MPI_DOUBLE, MPI_MAX, grid.comm());
    st.momentum_sweeps = sweep + 1;
    if (change <= opt.momentum_tolerance * scale) {
      st.momentum_converged = true;
      break;
    }
  }

  lap.to(T.momentum_predictor_s);

  // ---- PISO correctors ----
  const std::size_t nown = static_cast<std::size_t>(grid.num_owned_cells());
  auto lidx = [&](const Idx& c) { return static_cast<std::size_t>(c.i + n[0] * (c.j + n[1] * c.k)); };
  FaceCoefficients fc;
  for (int d = 0; d < 3; ++d) fc.lower[d].assign(nown, 1.0), fc.upper[d].assign(nown, 1.0);
  std::vector<double> prhs(nown), psol(nown);
  for (int corr = 0; corr < opt.n_correctors; ++corr) {
    // u_hat = H(u)/a_P on unknown faces; fixed faces keep their value.
    for (int d = 0; d < 3; ++d) {
      uhat[d].v = u[d].v;
      for_range("gas::uhat", {0, 0, 0}, face_end(d), [&](const Idx& c) {
        if (!is_unknown(d, c)) {
          ref(aP[d], c) = 1.0;
          return;
        }
        double ap;
        const double r0 = residual0(d, c, ap);
        ref(aP[d], c) = ap;
        ref(uhat[d], c) = get(u[d], c) + r0 / ap;
      });
      fill(uhat[d], Kind::velocity, d, t_new);  // the slab-top faces come from the rank above
    }
    // Face coefficients eps_f^2 / a_P and the right-hand side.
    for_range("gas::coefficients", {0, 0, 0}, cell_end(), [&](const Idx& c) {
      const std::size_t l = lidx(c);
      double div = 0.0;
      for (int d = 0; d < 3; ++d) {
        const Idx up = c + kUnit[d];
        const double el = eps_face(eps, d, c);
        fc.lower[d][l] = is_unknown(d, c) ? el * el / get(aP[d], c) : 1.0;
        if (!periodic[d] && boundary_side(d, up) > 0) {
          const double eu = eps_face(eps, d, up);
          fc.upper[d][l] = is_unknown(d, up) ? eu * eu / get(aP[d], up) : 1.0;
        }
        div += (eps_face(eps, d, up) * get(uhat[d], up) - el * get(uhat[d], c)) / h[d];
      }
      prhs[l] = -(div + (get(eps, c) - get(eps_old, c)) / dt);
      psol[l] = get(p, c);
    });
    lap.to(T.corrector_update_s);
    // The top face of the last rank's upper neighbour is read by the solver's import.
    psolver->set_face_coefficients(fc);
    lap.to(T.pressure_assembly_s);
    const SolveStats ps = psolver->solve(prhs, psol);
    double solve_s = 0.0;
    lap.to(solve_s);
    T.pressure_setup_s += ps.setup_seconds;
    T.pressure_iterate_s += solve_s - ps.setup_seconds;
    st.pressure_solves += 1;
    st.pressure_iterations += ps.iterations;
    st.max_pressure_residual = std::max(st.max_pressure_residual, ps.relative_residual);
    st.hierarchy_rebuilt |= ps.hierarchy_rebuilt;
    st.pressure_seconds += ps.setup_seconds + ps.solve_seconds;
    st.removed_rhs_mean = ps.removed_rhs_mean;
    double nrm = 0.0;
    for (double b : prhs) nrm += b * b;
    MPI_Allreduce(MPI_IN_PLACE, &nrm, 1, MPI_DOUBLE, MPI_SUM, grid.comm());
    st.mass_rhs_norm2 = std::sqrt(nrm);
    PressureSolveRecord rec;
    rec.iterations = ps.iterations;
    rec.setup_s = ps.setup_seconds;
    rec.iterate_s = solve_s - ps.setup_seconds;
    rec.relative_residual = ps.relative_residual;
    rec.rhs_norm2 = st.mass_rhs_norm2;
    rec.hierarchy_rebuilt = ps.hierarchy_rebuilt;
    st.solves.push_back(rec);
    for_range("gas::pressure_copy", {0, 0, 0}, cell_end(), [&](const Idx& c) { ref(p, c) = psol[lidx(c)]; });
    fill(p, Kind::pressure, 0, t_new);
    // Corrected velocity.
    for (int d = 0; d < 3; ++d) {
      for_range("gas::correct", {0, 0, 0}, face_end(d), [&](const Idx& c) {
        if (!is_unknown(d, c)) return;
        ref(u[d], c) = get(uhat[d], c) - eps_face(eps, d, c) / get(aP[d], c) * grad_p(d, c);
      });
    }
    fill_velocity(t_new);
    lap.to(T.corrector_update_s);
  }

  // ---- bookkeeping ----
  divergence(u, dt, mass_res);
  double mr = 0.0, mr2 = 0.0;
  for (double r : mass_res) mr = std::max(mr, std::abs(r)), mr2 += r * r;
  MPI_Allreduce(MPI_IN_PLACE, &mr, 1, MPI_DOUBLE, MPI_MAX, grid.comm());
  MPI_Allreduce(MPI_IN_PLACE, &mr2, 1, MPI_DOUBLE, MPI_SUM, grid.comm());
  st.mass_residual = mr;
  st.mass_residual_norm2 = std::sqrt(mr2);
  for (int d = 0; d < 3; ++d) E_older[d].v.swap(E_old[d].v);
  have_E_older = true;
  dt_prev = dt;
  eps_old.v = eps.v;
  t = t_new;
  ++steps;
  double rate = 0.0;
  for (int d = 0; d < 3; ++d)
    rate = std::max(rate, max_range("gas::cfl", {0, 0, 0}, face_end(d),
                                    [&](const Idx& c) { return std::abs(get(u[d], c)) / h[d]; }));
  MPI_Allreduce(MPI_IN_PLACE, &rate, 1, MPI_DOUBLE, MPI_MAX, grid.comm());
  st.cfl = rate * dt;
  st.time = t;
  lap.to(T.bookkeeping_s);
  T.ghost_fill_s = ghost_fill_s - ghosts_at_start;
  T.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count();
  timers.add(T, st.momentum_sweeps, st.solves);
  return st;
}

// ------------------------------------------------------------- public API --

GasSolver::GasSolver(const StructuredGrid& grid, const GasOptions& options) {
  const auto problems = options.validate();
  if (!problems.empty()) {
    std::string m = "GasSolver:";
    for (const auto& s : problems) m += " " + s + ";";
    throw std::invalid_argument(m);
  }
  impl_ = std::make_unique<Impl>(grid, options);
  impl_->fill_velocity(0.0);
}
GasSolver::~GasSolver() = default;

const StructuredGrid& GasSolver::grid() const { return impl_->grid; }
const GasOptions& GasSolver::options() const { return impl_->opt; }

namespace {
void check_size(const StructuredGrid& g, std::size_t n, const char* what) {
  if (n != static_cast<std::size_t>(g.num_owned_cells()))
    throw std::invalid_argument(std::string("GasSolver::") + what + ": expected one value per owned cell");
}
}  // namespace

void GasSolver::set_voidage(const std::vector<double>& e) {
  Impl& m = *impl_;
  check_size(m.grid, e.size(), "set_voidage");
  std::size_t bad = 0;
  for_range("gas::set_voidage", {0, 0, 0}, m.cell_end(), [&](const Idx& c) {
    const double v = e[static_cast<std::size_t>(c.i + m.n[0] * (c.j + m.n[1] * c.k))];
    ref(m.eps, c) = v;
  });
  for (double v : e)
    if (!(v > 0.0 && v <= 1.0)) ++bad;
  if (bad) throw std::invalid_argument("GasSolver::set_voidage: voidage must lie in (0, 1]");
}
void GasSolver::reset_voidage(const std::vector<double>& e) {
  set_voidage(e);
  impl_->eps_old.v = impl_->eps.v;
  // A superficial inlet's face velocity is U / eps: refill the ghosts with the
  // new voidage, so the state before the first step (what observers see at
  // t = 0, e.g. the inlet flux) already carries the inlet's superficial velocity.
  Impl& m = *impl_;
  m.fill(m.eps, Kind::scalar, 0, m.t);
  m.fill(m.eps_old, Kind::scalar, 0, m.t);
  m.fill_velocity(m.t);
}
void GasSolver::set_momentum_source(const std::vector<Vec3>& f) {
  Impl& m = *impl_;
  check_size(m.grid, f.size(), "set_momentum_source");
  for_range("gas::set_source", {0, 0, 0}, m.cell_end(), [&](const Idx& c) {
    const Vec3& v = f[static_cast<std::size_t>(c.i + m.n[0] * (c.j + m.n[1] * c.k))];
    for (int d = 0; d < 3; ++d) ref(m.fx[d], c) = v[d];
  });
}
void GasSolver::set_drag_coefficient(const std::vector<double>& b) {
  Impl& m = *impl_;
  check_size(m.grid, b.size(), "set_drag_coefficient");
  for (double v : b)
    if (!(v >= 0.0) || !std::isfinite(v))
      throw std::invalid_argument("GasSolver: drag coefficient must be >= 0");
  for_range("gas::set_beta", {0, 0, 0}, m.cell_end(), [&](const Idx& c) {
    ref(m.beta, c) = b[static_cast<std::size_t>(c.i + m.n[0] * (c.j + m.n[1] * c.k))];
  });
}

namespace {
Vec3 face_position(const StructuredGrid& g, int d, int i, int j, int k) {
  Vec3 x = g.origin();
  const double idx[3] = {static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)};
  for (int a = 0; a < 3; ++a) x[a] += (idx[a] + (a == d ? 0.0 : 0.5)) * g.spacing(a);
  return x;
}
}  // namespace

void GasSolver::set_velocity(const std::function<Vec3(const Vec3&)>& f) {
  Impl& m = *impl_;
  for (int d = 0; d < 3; ++d) {
    const auto e = m.face_end(d);
    for (int k = 0; k < e[2]; ++k)
      for (int j = 0; j < e[1]; ++j)
        for (int i = 0; i < e[0]; ++i) m.u[d](i, j, k) = f(face_position(m.grid, d, i, j, k + m.kb))[d];
  }
  m.fill_velocity(m.t);
}
void GasSolver::set_pressure(const std::function<double(const Vec3&)>& f) {
  Impl& m = *impl_;
  for (int k = 0; k < m.nzl; ++k)
    for (int j = 0; j < m.n[1]; ++j)
      for (int i = 0; i < m.n[0]; ++i) m.p(i, j, k) = f(m.grid.cell_centre({i, j, k + m.kb}));
}
void GasSolver::set_time(double t) { impl_->t = t; }

GasStepStats GasSolver::step() { return impl_->step(); }
double GasSolver::next_dt() const { return impl_->time_step(); }
double GasSolver::time() const { return impl_->t; }
const GasTimers& GasSolver::timers() const { return impl_->timers; }
void GasSolver::reset_timers() { impl_->timers = GasTimers{}; }

void GasTimers::add(const GasStepTimes& t, int sweeps, const std::vector<PressureSolveRecord>& solves) {
  ++steps;
  momentum_sweeps += sweeps;
  sum.explicit_terms_s += t.explicit_terms_s;
  sum.momentum_predictor_s += t.momentum_predictor_s;
  sum.corrector_update_s += t.corrector_update_s;
  sum.pressure_assembly_s += t.pressure_assembly_s;
  sum.pressure_setup_s += t.pressure_setup_s;
  sum.pressure_iterate_s += t.pressure_iterate_s;
  sum.ghost_fill_s += t.ghost_fill_s;
  sum.bookkeeping_s += t.bookkeeping_s;
  sum.total_s += t.total_s;
  if (per_corrector.size() < solves.size()) per_corrector.resize(solves.size());
  for (std::size_t c = 0; c < solves.size(); ++c) {
    Solves& s = per_corrector[c];
    ++s.solves;
    s.iterations += solves[c].iterations;
    s.rebuilds += solves[c].hierarchy_rebuilt ? 1 : 0;
    s.setup_s += solves[c].setup_s;
    s.iterate_s += solves[c].iterate_s;
  }
}
long GasSolver::step_count() const { return impl_->steps; }

std::vector<Vec3> GasSolver::cell_velocity() const {
  const Impl& m = *impl_;
  std::vector<Vec3> out(static_cast<std::size_t>(m.grid.num_owned_cells()));
  for_range("gas::cell_velocity", {0, 0, 0}, m.cell_end(), [&](const Idx& c) {
    Vec3 v;
    for (int d = 0; d < 3; ++d) v[d] = 0.5 * (get(m.u[d], c) + get(m.u[d], c + kUnit[d]));
    out[static_cast<std::size_t>(c.i + m.n[0] * (c.j + m.n[1] * c.k))] = v;
  });
  return out;
}
std::vector<double> GasSolver::pressure() const { return impl_->owned_copy(impl_->p); }
std::vector<double> GasSolver::voidage() const { return impl_->owned_copy(impl_->eps); }
std::vector<double> GasSolver::mass_residual() const { return impl_->mass_res; }

std::vector<io::ExtraArray> GasSolver::checkpoint_state() const {
  const Impl& m = *impl_;
  std::vector<io::ExtraArray> out;
  // Each field as the planes of the global padded array (nz + 1 + 2G
  // planes of sx x sy, k = -G first) this rank writes: its own planes, the
  // first rank also the ghosts below, the last the top face and the ghosts
  // above; together the ranks tile it in global order.
  const int lo = m.first_rank ? -G : 0, hi = m.last_rank ? m.nzl + 1 + G : m.nzl;
  const std::size_t planes = static_cast<std::size_t>(hi - lo);
  auto add = [&](const std::string& name, const Padded& f) {
    const auto begin = f.v.begin() + static_cast<std::ptrdiff_t>(f.plane() * static_cast<std::size_t>(lo + G));
    io::ExtraArray a = io::ExtraArray::doubles(
        "gas_" + name, {planes, static_cast<std::size_t>(f.sy), static_cast<std::size_t>(f.sx)},
        std::vector<double>(begin, begin + static_cast<std::ptrdiff_t>(planes * f.plane())));
    a.spread = io::ExtraArray::Spread::placed;
    a.row_offset = static_cast<std::size_t>(m.kb + lo + G);
    a.global_rows = static_cast<std::size_t>(m.n[2] + 1 + 2 * G);
    out.push_back(std::move(a));
  };
  for (int d = 0; d < 3; ++d) {
    add("u" + std::to_string(d), m.u[d]);
    add("mass_flux_older" + std::to_string(d), m.E_older[d]);
  }
  add("eps", m.eps);
  add("eps_old", m.eps_old);
  add("p", m.p);
  out.push_back(io::ExtraArray::doubles(
      "gas_clock", {4}, {m.t, static_cast<double>(m.steps), m.dt_prev, m.have_E_older ? 1.0 : 0.0}));
  // Each rank's own (its slab's faces): only a restart on this rank count can use it.
  std::vector<double> reuse = m.psolver->reuse_state();
  const std::size_t n = reuse.size();
  out.push_back(io::ExtraArray::doubles("gas_pressure_reuse", {n}, std::move(reuse)));
  out.back().spread = io::ExtraArray::Spread::rows;
  return out;
}

bool GasSolver::restore_state(const io::CheckpointData& c) {
  Impl& m = *impl_;
  auto find = [&](const std::string& name) -> const io::ExtraArray& {
    const io::ExtraArray* a = c.find_extra("gas_" + name);
    if (!a) throw std::runtime_error("checkpoint has no gas state 'gas_" + name + "'");
    return *a;
  };
  // This rank's planes [kb - G, kb + nzl + 1 + G) of the global padded array
  // (a version-1 file of one rank holds that array flat).
  auto restore = [&](const std::string& name, Padded& f) {
    const auto& v = find(name).as_doubles();
    const std::size_t global = f.plane() * static_cast<std::size_t>(m.n[2] + 1 + 2 * G);
    if (v.size() != global)
      throw std::runtime_error("checkpoint gas array 'gas_" + name + "' has " + std::to_string(v.size()) +
                               " values; this grid needs " + std::to_string(global) +
                               (find(name).rank_rows.empty() && c.ranks == 1 && v.size() < global
                                    ? " (a format-1 checkpoint of several ranks holds one rank's slab: restart "
                                      "it on its own rank count with the build that wrote it)"
                                    : ""));
    const auto begin = v.begin() + static_cast<std::ptrdiff_t>(f.plane() * static_cast<std::size_t>(m.kb));
    std::copy(begin, begin + static_cast<std::ptrdiff_t>(f.v.size()), f.v.begin());
  };
  for (int d = 0; d < 3; ++d) {
    restore("u" + std::to_string(d), m.u[d]);
    restore("mass_flux_older" + std::to_string(d), m.E_older[d]);
  }
  restore("eps", m.eps);
  restore("eps_old", m.eps_old);
  restore("p", m.p);
  const auto& clock = find("clock").as_doubles();
  if (clock.size() != 4) throw std::runtime_error("checkpoint gas array 'gas_clock' has not 4 values");
  m.t = clock[0];
  m.steps = static_cast<long>(clock[1]);
  m.dt_prev = clock[2];
  m.have_E_older = clock[3] != 0.0;
  // The multigrid hierarchy the checkpointed run would have used next: this
  // rank's part if the file was written on this rank count; otherwise its
  // faces are another slab's, and the first solve builds a fresh one.
  const io::ExtraArray& reuse = find("pressure_reuse");
  const auto& all = reuse.as_doubles();
  const std::vector<std::size_t> rows =
      reuse.rank_rows.empty() ? std::vector<std::size_t>{all.size()} : reuse.rank_rows;  // format 1: one writer
  const int rank = m.grid.rank();
  if (rows.size() != static_cast<std::size_t>(m.grid.num_ranks()) || rows[0] < 4) {
    // [has hierarchy, rebuild requested, baseline iterations, refreshed] without a hierarchy.
    m.psolver->restore_reuse_state({0.0, all.size() > 1 ? all[1] : 0.0, all.size() > 2 ? all[2] : 0.0, 0.0});
    return false;
  }
  std::size_t begin = 0;
  for (int r = 0; r < rank; ++r) begin += rows[static_cast<std::size_t>(r)];
  const std::size_t count = rows[static_cast<std::size_t>(rank)];
  if (begin + count > all.size())
    throw std::runtime_error("checkpoint gas array 'gas_pressure_reuse' is shorter than its rank_rows say");
  m.psolver->restore_reuse_state(std::vector<double>(all.begin() + static_cast<std::ptrdiff_t>(begin),
                                                     all.begin() + static_cast<std::ptrdiff_t>(begin + count)));
  return true;
}

void GasSolver::request_hierarchy_rebuild() { impl_->psolver->request_rebuild(); }

std::vector<Vec3> GasSolver::pressure_gradient() const {
  Impl& m = *impl_;
  m.fill(m.p, Kind::pressure, 0, m.t);
  std::vector<Vec3> out(static_cast<std::size_t>(m.grid.num_owned_cells()));
  // Mean of the cell's two face gradients. Boundary faces hold no pressure
  // unknown (grad_p there would read the unused bc.pressure):
  //  - wall: the zero normal gradient of a no-slip wall;
  //  - inlet: the gradient of the cell's interior face (linear extrapolation:
  //    the bed's pressure falls steadily down to the distributor, so the
  //    particles in the first cell are carried like those above them; a zero
  //    gradient there would leave them half their pressure support and let
  //    the bottom layer rest on the distributor);
  //  - outlet: the one-sided difference to the outlet pressure.
  auto face_gradient = [&](int d, const Idx& f, const Idx& other) {
    const int side = m.boundary_side(d, f);
    if (side == 0) return m.grad_p(d, f);
    const GasBoundaryType type = m.bc(d, side > 0).type;
    if (type == GasBoundaryType::outlet) return m.grad_p(d, f);
    if (type == GasBoundaryType::inlet && m.boundary_side(d, other) == 0) return m.grad_p(d, other);
    return 0.0;
  };
  for_range("gas::grad_p", {0, 0, 0}, m.cell_end(), [&](const Idx& c) {
    Vec3 g;
    for (int d = 0; d < 3; ++d)
      g[d] = 0.5 * (face_gradient(d, c, c + kUnit[d]) + face_gradient(d, c + kUnit[d], c));
    out[static_cast<std::size_t>(c.i + m.n[0] * (c.j + m.n[1] * c.k))] = g;
  });
  return out;
}

std::vector<FaceSample> GasSolver::face_velocities(int axis) const {
  const Impl& m = *impl_;
  std::vector<FaceSample> out;
  const auto e = m.face_end(axis);
  for (int k = 0; k < e[2]; ++k)
    for (int j = 0; j < e[1]; ++j)
      for (int i = 0; i < e[0]; ++i)
        out.push_back({face_position(m.grid, axis, i, j, k + m.kb), m.u[axis](i, j, k)});
  return out;
}

double GasSolver::boundary_flux(BoxFace face) const {
  const Impl& m = *impl_;
  const int d = axis_of(face);
  const bool up = is_upper(face);
  double sum = 0.0;
  // Face index 0 or n of direction d (periodic: face n is the wrapped face 0).
  if (d < 2 || (up ? m.last_rank : m.first_rank)) {
    std::array<int, 3> b{0, 0, 0}, e = m.cell_end();
    const int bf = up ? (d == 2 ? m.nzl : m.n[d]) : 0;
    b[static_cast<std::size_t>(d)] = bf, e[static_cast<std::size_t>(d)] = bf + 1;
    for (int k = b[2]; k < e[2]; ++k)
      for (int j = b[1]; j < e[1]; ++j)
        for (int i = b[0]; i < e[0]; ++i)
          sum += m.eps_face(m.eps, d, {i, j, k}) * m.u[d](i, j, k) * m.grid.face_area(d) * (up ? 1.0 : -1.0);
  }
  MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_DOUBLE, MPI_SUM, m.grid.comm());
  return sum;
}

}  // namespace sqdem::gas
