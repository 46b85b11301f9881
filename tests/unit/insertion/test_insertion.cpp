// Random insertion next to periodic faces (dem/insertion.hpp). Reference:
// geometry. Bounding spheres that do not overlap under the minimum image
// convention cannot make bodies overlap; a pour must keep that for the
// particles already in the scene, whose spheres may straddle a periodic face.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sqdem/dem/insertion.hpp"

namespace sqdem {
namespace {

double minimum_image_distance(Vec3 a, Vec3 b, const Box& box) {
  Vec3 d = a - b;
  for (int k = 0; k < 3; ++k)
    if (box.periodic[static_cast<std::size_t>(k)]) {
      const double length = box.upper[k] - box.lower[k];
      d[k] -= length * std::round(d[k] / length);
    }
  return norm(d);
}

TEST(PeriodicImages, OnlySpheresThatReachAFaceGetAnImageOnTheOtherSide) {
  Box box{{0, 0, 0}, {1, 1, 1}, {true, true, false}};
  std::vector<Vec3> centres{{0.5, 0.05, 0.5}, {0.5, 0.5, 0.5}, {0.95, 0.97, 0.5}, {0.5, 0.5, 0.02}};
  std::vector<double> radii{0.1, 0.1, 0.1, 0.1};
  dem::add_periodic_images(box, 0.1, centres, radii);
  // First: near y = 0 -> one image at y + 1. Second: far from every face.
  // Third: near x = 1 and y = 1 -> images in x, in y and the corner.
  // Fourth: near z = 0, which is not periodic -> none.
  ASSERT_EQ(centres.size(), 8u);
  auto has = [&](Vec3 x) {
    for (const Vec3& c : centres)
      if (norm(c - x) < 1e-12) return true;
    return false;
  };
  EXPECT_TRUE(has({0.5, 1.05, 0.5}));
  EXPECT_TRUE(has({-0.05, 0.97, 0.5}));
  EXPECT_TRUE(has({0.95, -0.03, 0.5}));
  EXPECT_TRUE(has({-0.05, -0.03, 0.5}));
  EXPECT_EQ(radii.size(), centres.size());
}

TEST(PeriodicImages, APourNeverOverlapsTheImageOfASphereAcrossTheFace) {
  // The paper bed's case: periodic in y, a sphere straddling y = L, new
  // particles poured over the whole depth.
  const Box box{{0, 0, 0}, {0.02, 0.012, 0.05}, {false, true, false}};
  const double r = 0.002;
  for (int seed = 0; seed < 20; ++seed) {
    std::vector<Vec3> centres{{0.01, 0.012 - 0.3 * r, 0.01}};
    std::vector<double> radii{r};
    dem::add_periodic_images(box, r, centres, radii);
    dem::InsertionRequest request{{0, 0, 0}, {0.02, 0.012, 0.02}, 40, r, true, {}, {}};
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const auto placed = dem::insert_random(request, centres, radii, rng, false);
    ASSERT_FALSE(placed.empty());
    for (std::size_t i = 0; i < placed.size(); ++i) {
      EXPECT_GE(minimum_image_distance(placed[i].position, Vec3{0.01, 0.012 - 0.3 * r, 0.01}, box), 2 * r);
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GE(minimum_image_distance(placed[i].position, placed[j].position, box), 2 * r * (1 - 1e-12));
    }
  }
}

}  // namespace
}  // namespace sqdem
