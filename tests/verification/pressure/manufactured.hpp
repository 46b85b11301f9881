#pragma once
// Manufactured solutions for -div(k grad p) = f on a box: p and k are sums of
// separable products of 1D functions of the scaled coordinates s = (x - x0) / L
// in [0, 1], so f = -(grad k . grad p + k lap p) follows analytically by the
// product rule (Roache, "Code verification by the method of manufactured
// solutions", J. Fluids Eng. 124, 2002).
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <sqdem/gas/pressure_solver.hpp>
#include <sqdem/gas/structured_grid.hpp>

namespace sqdem::test {

constexpr double kPi = 3.14159265358979323846;

// 1D factor g(s) with g, g', g'' (derivatives with respect to s).
struct Factor {
  enum Kind { constant, sine, linear } kind = constant;
  double a = 1.0, b = 0.0;  // sine: sin(a s + b); linear: a + b s; constant: a
  static Factor one() { return {constant, 1.0, 0.0}; }
  static Factor sin(double w, double phi = 0.0) { return {sine, w, phi}; }
  static Factor cos(double w, double phi = 0.0) { return {sine, w, phi + kPi / 2}; }
  static Factor lin(double c0, double c1) { return {linear, c0, c1}; }
  void eval(double s, double& v, double& d1, double& d2) const {
    switch (kind) {
      case sine:
        v = std::sin(a * s + b), d1 = a * std::cos(a * s + b), d2 = -a * a * v;
        return;
      case linear:
        v = a + b * s, d1 = b, d2 = 0.0;
        return;
      default:
        v = a, d1 = 0.0, d2 = 0.0;
    }
  }
};

struct Term {
  double coefficient;
  Factor fx, fy, fz;
};

// u = sum of terms; value, gradient and Laplacian in physical coordinates.
struct Field {
  std::vector<Term> terms;
  Vec3 origin, lengths;
  void eval(const Vec3& x, double& u, Vec3& grad, double& lap) const {
    u = 0.0, lap = 0.0, grad = {};
    const Vec3 s{(x.x - origin.x) / lengths.x, (x.y - origin.y) / lengths.y, (x.z - origin.z) / lengths.z};
    for (const Term& t : terms) {
      double v[3], d1[3], d2[3];
      t.fx.eval(s.x, v[0], d1[0], d2[0]);
      t.fy.eval(s.y, v[1], d1[1], d2[1]);
      t.fz.eval(s.z, v[2], d1[2], d2[2]);
      const double c = t.coefficient;
      u += c * v[0] * v[1] * v[2];
      grad.x += c * d1[0] * v[1] * v[2] / lengths.x;
      grad.y += c * v[0] * d1[1] * v[2] / lengths.y;
      grad.z += c * v[0] * v[1] * d1[2] / lengths.z;
      lap +=
          c * (d2[0] * v[1] * v[2] / (lengths.x * lengths.x) + v[0] * d2[1] * v[2] / (lengths.y * lengths.y) +
               v[0] * v[1] * d2[2] / (lengths.z * lengths.z));
    }
  }
  double value(const Vec3& x) const {
    double u, lap;
    Vec3 g;
    eval(x, u, g, lap);
    return u;
  }
};

struct ManufacturedCase {
  Field p, k;
  gas::BoundaryConditions bcs;
  double source(const Vec3& x) const {
    double pv, kv, lp, lk;
    Vec3 gp, gk;
    p.eval(x, pv, gp, lp);
    k.eval(x, kv, gk, lk);
    return -(dot(gk, gp) + kv * lp);
  }
};

inline double global_max(double v, MPI_Comm comm) {
  double g = 0.0;
  MPI_Allreduce(&v, &g, 1, MPI_DOUBLE, MPI_MAX, comm);
  return g;
}
inline double global_sum(double v, MPI_Comm comm) {
  double g = 0.0;
  MPI_Allreduce(&v, &g, 1, MPI_DOUBLE, MPI_SUM, comm);
  return g;
}

inline bool is_root() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r == 0;
}

// Owned-cell samples of a function at cell centres.
inline std::vector<double> sample(const gas::StructuredGrid& grid,
                                  const std::function<double(const Vec3&)>& f) {
  std::vector<double> out(static_cast<std::size_t>(grid.num_owned_cells()));
  for (std::size_t l = 0; l < out.size(); ++l)
    out[l] = f(grid.cell_centre(grid.cell_of_local(static_cast<std::int64_t>(l))));
  return out;
}

}  // namespace sqdem::test
