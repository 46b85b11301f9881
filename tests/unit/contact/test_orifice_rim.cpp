// A particle over an open orifice touches the orifice's rim (dem/walls.hpp,
// plugin/contact_kinematics.hpp): the wall is the half-space behind the
// plate less the orifice's prism. References, independent of the code:
//  - a sphere: the distance from its centre to the rim edge (centre above
//    the plate) or to the side face (centre in the hole), closed form;
//  - an ellipsoid: the penetration depth of two convex sets is the least
//    over directions d of h_A(d) + h_B(-d) (support functions), and for the
//    plate's wedge only its normal cone has finite support, so a dense scan
//    of that cone with the ellipsoid's closed-form support
//    h(d) = |diag(a, b, c) R^T d| is the reference for the golden section;
//  - a body sliding from the plate over the rim: its overlap changes
//    continuously (it had jumped from 0 to the plate depth before).
#include <gtest/gtest.h>

#include <cmath>

#include "sqdem/dem/walls.hpp"

namespace {

using sqdem::Vec3;
using sqdem::dem::Wall;

// The hopper's bottom plate: 290 x 55 mm, a 54 mm orifice across its depth
// (cases/hopper-liu), open.
Wall hopper_plate() {
  Wall w;
  w.point = {0, 0, 0};
  w.normal = {0, 0, 1};
  w.u = {1, 0, 0};
  w.v = {0, 1, 0};
  w.half_u = 0.145;
  w.half_v = 0.0275;
  w.has_orifice = true;
  w.orifice_half_u = 0.027;
  w.orifice_half_v = 0.0275;
  w.orifice_open_time = 0.0;
  return w;
}

constexpr double kEdge = 0.027, kR = 0.0055;

sqdem::contact::ContactGeometry sphere_contact(const Vec3& x) {
  const auto body = sqdem::contact::make_posed({kR, kR, kR, 2.0, 2.0}, x, sqdem::Mat3::identity());
  return sqdem::dem::wall_contact(body, true, hopper_plate(), 1.0);
}

TEST(OrificeRim, SphereOverTheEdgeTouchesIt) {
  const Vec3 x{kEdge - 0.3 * kR, 0.01, 0.5 * kR};  // centre over the hole, 0.3 r from the edge
  const auto g = sphere_contact(x);
  ASSERT_TRUE(g.in_contact);
  const double distance = std::hypot(0.3 * kR, 0.5 * kR);
  EXPECT_NEAR(g.overlap, kR - distance, 1e-12 * kR);
  EXPECT_NEAR(g.normal.x, 0.3 * kR / distance, 1e-12);  // towards the edge: +x and down
  EXPECT_NEAR(g.normal.z, -0.5 * kR / distance, 1e-12);
  EXPECT_NEAR(g.normal.y, 0.0, 1e-12);
}

TEST(OrificeRim, SphereInTheHoleTouchesTheSideFace) {
  const auto g = sphere_contact({-kEdge + 0.6 * kR, 0.0, -2.0 * kR});  // below the plate, near x = -edge
  ASSERT_TRUE(g.in_contact);
  EXPECT_NEAR(g.overlap, 0.4 * kR, 1e-12 * kR);
  EXPECT_NEAR(g.normal.x, -1.0, 1e-12);
}

TEST(OrificeRim, SphereInTheMiddleOfTheHoleTouchesNothing) {
  EXPECT_FALSE(sphere_contact({0.0, 0.0, 0.2 * kR}).in_contact);
  EXPECT_FALSE(sphere_contact({kEdge - 1.01 * kR, 0.0, 0.0}).in_contact);
}

TEST(OrificeRim, SphereAsSuperQuadricMatchesTheClosedForm) {
  const Vec3 x{kEdge - 0.3 * kR, 0.01, 0.5 * kR};
  const auto body = sqdem::contact::make_posed({kR, kR, kR, 2.0, 2.0}, x, sqdem::Mat3::identity());
  const auto g = sqdem::dem::wall_contact(body, false, hopper_plate(), 1.0);
  ASSERT_TRUE(g.in_contact);
  EXPECT_NEAR(g.overlap, kR - std::hypot(0.3 * kR, 0.5 * kR), 1e-9 * kR);
}

// The candy ellipsoid of cases/hopper-liu (oblate, c along body z), tilted.
sqdem::contact::PosedShape candy(const Vec3& x) {
  const sqdem::Mat3 R = sqdem::rotation_matrix(sqdem::Quat::from_axis_angle({0.3, 1.0, 0.2}, 0.7));
  return sqdem::contact::make_posed({0.00678, 0.00678, 0.003595, 2.0, 2.0}, x, R);
}

double scanned_depth(const sqdem::contact::PosedShape& b, double edge_x) {
  const Vec3 edge{edge_x, b.x.y, 0.0};
  double best = INFINITY;
  for (int k = 0; k <= 200000; ++k) {
    const double th = 0.5 * M_PI * k / 200000.0;
    const Vec3 n{-std::sin(th), 0.0, std::cos(th)};  // the wedge beyond x = edge: normals from +z to -x
    const Vec3 d = sqdem::transpose_times(b.R, -1.0 * n);
    const double h = std::sqrt(std::pow(b.shape.a * d.x, 2) + std::pow(b.shape.b * d.y, 2) + std::pow(b.shape.c * d.z, 2));
    best = std::min(best, h - sqdem::dot(b.x - edge, n));
  }
  return best;
}

TEST(OrificeRim, EllipsoidOverTheEdgeMatchesTheScannedDepth) {
  int contacts = 0;
  for (const double dx : {-0.002, -0.001, -0.0003}) {
    for (const double z : {0.001, 0.003, 0.0045}) {
      const auto b = candy({kEdge + dx, 0.0, z});
      const auto g = sqdem::dem::wall_contact(b, false, hopper_plate(), 1.0);
      const double reference = scanned_depth(b, kEdge);
      if (reference <= 0.0) {
        EXPECT_FALSE(g.in_contact) << "dx " << dx << " z " << z;
        continue;
      }
      ASSERT_TRUE(g.in_contact) << "dx " << dx << " z " << z << ": scanned depth " << reference;
      ++contacts;
      // The scan's step (7.9e-6 rad) bounds its own error by ~1e-10 of the size.
      EXPECT_NEAR(g.overlap, reference, 1e-8) << "dx " << dx << " z " << z;
    }
  }
  EXPECT_GE(contacts, 4);  // the grid's lower rows touch the rim
}

TEST(OrificeRim, OverlapIsContinuousAcrossTheRim) {
  // The deepest point of the tilted candy crosses the rim as its centre
  // moves along x at a fixed height: no jump in the overlap.
  double last = -1.0, largest_jump = 0.0, deepest = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    const auto b = candy({kEdge - 0.01 + 0.02 * k / 4000.0, 0.0, 0.003});
    const auto g = sqdem::dem::wall_contact(b, false, hopper_plate(), 1.0);
    const double overlap = g.in_contact ? g.overlap : 0.0;
    deepest = std::max(deepest, overlap);
    if (last >= 0.0) largest_jump = std::max(largest_jump, std::fabs(overlap - last));
    last = overlap;
  }
  // A step moves the centre 5 um: the overlap may change by about that.
  EXPECT_LT(largest_jump, 1e-5);
  EXPECT_GT(deepest, 1e-4);  // it does sink into the plate and the rim
}

}  // namespace
