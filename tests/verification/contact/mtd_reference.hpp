#pragma once
// Independent reference for the penetration depth of two convex
// super-quadrics, written without the library's support function, gauge or
// Newton code. Minimum translation distance (penetration depth)
//   delta* = min_{|n|=1} w(n),  w(n) = h_A(n) + h_B(-n) - n . (x_B - x_A),
// with each support value h(n) = max over the parametric surface (Barr 1981,
// own implementation below) of n . x, found by a shrinking pattern search
// in the two surface angles. The outer minimisation over n is a shrinking
// pattern search on the sphere started from a given direction (a local
// minimum: the test compares against the method's own basin).
#include <sqdem/geometry/superquadric.hpp>
#include <sqdem/math/vec3.hpp>

#include <cmath>

namespace sqdem::contact::reference {

inline double spow(double v, double e) { return std::copysign(std::pow(std::fabs(v), e), v); }

// Barr's parametric super-quadric, eta latitude (z), omega longitude (xy).
inline Vec3 barr_point(const geometry::SuperQuadric& q, double eta, double omega) {
  const double ce = spow(std::cos(eta), 2.0 / q.n1);
  return {q.a * ce * spow(std::cos(omega), 2.0 / q.n2), q.b * ce * spow(std::sin(omega), 2.0 / q.n2),
          q.c * spow(std::sin(eta), 2.0 / q.n1)};
}

struct SupportSearch {
  double eta = 0.0, omega = 0.0;  // last maximiser, reused as the next start
  bool started = false;
  bool started_warm = false;
};

// max over the surface of n . x (n in the body frame).
inline double support_value(const geometry::SuperQuadric& q, const Vec3& n, SupportSearch& s) {
  constexpr double kPi = 3.14159265358979323846;
  double best = -1e300;
  if (!s.started) {  // coarse global scan
    for (int i = 0; i <= 32; ++i)
      for (int j = 0; j < 64; ++j) {
        const double eta = -0.5 * kPi + kPi * i / 32.0, omega = -kPi + 2.0 * kPi * j / 64.0;
        const double v = dot(n, barr_point(q, eta, omega));
        if (v > best) best = v, s.eta = eta, s.omega = omega;
      }
    s.started = true;
  } else {
    best = dot(n, barr_point(q, s.eta, s.omega));
  }
  // Shrinking pattern search: try the 8 neighbours, move or shrink. A warm
  // start (the caller's direction moved a little) begins with small steps.
  double step = s.started_warm ? 1e-3 : 0.1;
  s.started_warm = true;
  // The move cap bounds the cost on flat faces, where the maximum is
  // nearly flat in the angles and the value is already exact to round-off.
  for (int moves = 0; step > 1e-11 && moves < 600; ++moves) {
    bool moved = false;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj) {
        if (di == 0 && dj == 0) continue;
        // No clamping at the poles: beyond |eta| = pi/2 the signed powers
        // continue the surface smoothly over the pole (omega + pi side).
        const double eta = s.eta + di * step, omega = s.omega + dj * step;
        const double v = dot(n, barr_point(q, eta, omega));
        if (v > best) best = v, s.eta = eta, s.omega = omega, moved = true;
      }
    if (!moved) step *= 0.5;
  }
  return best;
}

struct Pose {
  geometry::SuperQuadric q;
  Vec3 x;
  Mat3 R;
};

struct MtdResult {
  double depth = 0.0;  // local minimum of w
  Vec3 normal;         // its direction, from A to B
};

inline double width(const Pose& A, const Pose& B, const Vec3& n, SupportSearch& sa, SupportSearch& sb) {
  return support_value(A.q, transpose_times(A.R, n), sa) + support_value(B.q, transpose_times(B.R, -n), sb) -
         dot(n, B.x - A.x);
}

// Local minimum of w near n0 by a pattern search in a tangent frame.
inline MtdResult local_mtd(const Pose& A, const Pose& B, Vec3 n) {
  SupportSearch sa, sb;
  n = normalized(n);
  double best = width(A, B, n, sa, sb);
  double step = 0.05;
  for (int moves = 0; step > 1e-10 && moves < 400; ++moves) {
    const Vec3 helper = std::fabs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 t1 = normalized(cross(n, helper)), t2 = cross(n, t1);
    bool moved = false;
    for (int k = 0; k < 8 && !moved; ++k) {
      const double ang = 0.25 * 3.14159265358979323846 * k;
      const Vec3 trial = normalized(n + step * (std::cos(ang) * t1 + std::sin(ang) * t2));
      SupportSearch ta = sa, tb = sb;
      const double v = width(A, B, trial, ta, tb);
      if (v < best) best = v, n = trial, sa = ta, sb = tb, moved = true;
    }
    if (!moved) step *= 0.5;
  }
  return {best, n};
}

}  // namespace sqdem::contact::reference
