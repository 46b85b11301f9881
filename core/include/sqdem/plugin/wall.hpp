#pragma once
// A plane wall as contact kernels see it (FusedContactBatch::walls): an
// infinite plane or a finite rectangle, optionally with a rectangular
// orifice that opens at a given time. The contact of a shape with a wall
// is in dem/walls.hpp (core); a body over an open orifice touches its rim
// (sphere_rim_frame, dem::rim_contact).
#include <Kokkos_Core.hpp>
#include <cmath>

#include "sqdem/plugin/vec3.hpp"

namespace sqdem::dem {

struct Wall {
  Vec3 point;                // a point on the plane [m]
  Vec3 normal;               // unit, into the free side
  Vec3 u, v;                 // unit in-plane axes (u x v = normal)
  double half_u = INFINITY;  // rectangle half extents along u, v [m]; infinite plane by default
  double half_v = INFINITY;
  bool has_orifice = false;
  double orifice_u = 0.0, orifice_v = 0.0;            // orifice centre in (u, v) from `point` [m]
  double orifice_half_u = 0.0, orifice_half_v = 0.0;  // orifice half extents [m]
  double orifice_open_time = INFINITY;                // the orifice is a hole from this time on [s]
  int material = 0;

  // Is the in-plane location of `p` part of the wall's solid surface at `time`?
  KOKKOS_INLINE_FUNCTION bool covers(const Vec3& p, double time) const {
    const Vec3 d = p - point;
    const double s = dot(d, u), t = dot(d, v);
    if (std::fabs(s) > half_u || std::fabs(t) > half_v) return false;
    if (has_orifice && time >= orifice_open_time && std::fabs(s - orifice_u) < orifice_half_u &&
        std::fabs(t - orifice_v) < orifice_half_v)
      return false;
    return true;
  }

  // Is the in-plane location of `p` inside the orifice, opened by `time`?
  KOKKOS_INLINE_FUNCTION bool in_open_orifice(const Vec3& p, double time) const {
    if (!has_orifice || time < orifice_open_time) return false;
    const Vec3 d = p - point;
    return std::fabs(dot(d, u) - orifice_u) < orifice_half_u && std::fabs(dot(d, v) - orifice_v) < orifice_half_v;
  }

  // The orifice's rim seen from `p`: the in-plane distance from p to the
  // nearest side of the orifice with solid wall beyond it (negative when p
  // lies beyond that side, over the wall) and the unit in-plane direction
  // towards the wall beyond it. False when no side has wall beyond it (the
  // opening spans the wall).
  KOKKOS_INLINE_FUNCTION bool nearest_rim(const Vec3& p, Vec3& towards, double& distance) const {
    const Vec3 d = p - point;
    const double s = dot(d, u) - orifice_u, t = dot(d, v) - orifice_v;
    // A side at offset c (from the wall's centre) has wall beyond it if it
    // lies strictly inside the rectangle.
    const double su = s >= 0.0 ? 1.0 : -1.0, sv = t >= 0.0 ? 1.0 : -1.0;
    bool found = false;
    if (std::fabs(orifice_u + su * orifice_half_u) < half_u) {
      distance = orifice_half_u - std::fabs(s);
      towards = su * u;
      found = true;
    }
    if (std::fabs(orifice_v + sv * orifice_half_v) < half_v && (!found || orifice_half_v - std::fabs(t) < distance)) {
      distance = orifice_half_v - std::fabs(t);
      towards = sv * v;
      found = true;
    }
    return found;
  }
};

}  // namespace sqdem::dem
