#pragma once
// A plane wall as contact kernels see it (FusedContactBatch::walls): an
// infinite plane or a finite rectangle, optionally with a rectangular
// orifice that opens at a given time. The contact of a shape with a wall
// is in dem/walls.hpp (core).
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
};

}  // namespace sqdem::dem
