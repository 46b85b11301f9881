#include "sqdem/dem/insertion.hpp"

#include <cmath>
#include <sstream>
#include <unordered_map>

namespace sqdem::dem {

Quat random_orientation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2.0 * M_PI * u(rng), u3 = 2.0 * M_PI * u(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return {a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)};
}

namespace {

// Hash grid of sphere centres with cell size >= the largest diameter, so a
// sphere can only touch spheres in its own and the 26 neighbouring cells.
class SphereGrid {
 public:
  explicit SphereGrid(double cell) : cell_(cell) {}
  void add(const Vec3& c, double r) {
    cells_[key(index(c))].push_back(centres_.size());
    centres_.push_back(c);
    radii_.push_back(r);
  }
  bool free(const Vec3& c, double r) const {
    const auto ic = index(c);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key({ic[0] + dx, ic[1] + dy, ic[2] + dz}));
          if (it == cells_.end()) continue;
          for (std::size_t k : it->second) {
            const double reach = r + radii_[k];
            if (norm2(centres_[k] - c) < reach * reach) return false;
          }
        }
    return true;
  }

 private:
  std::array<long, 3> index(const Vec3& c) const {
    return {static_cast<long>(std::floor(c.x / cell_)), static_cast<long>(std::floor(c.y / cell_)),
            static_cast<long>(std::floor(c.z / cell_))};
  }
  static std::uint64_t key(const std::array<long, 3>& i) {
    return (static_cast<std::uint64_t>(i[0] & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(i[1] & 0x1fffff) << 21) | static_cast<std::uint64_t>(i[2] & 0x1fffff);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
  std::vector<Vec3> centres_;
  std::vector<double> radii_;
};

}  // namespace

std::vector<InsertedParticle> insert_random(const InsertionRequest& req,
                                            const std::vector<Vec3>& occupied_centres,
                                            const std::vector<double>& occupied_radii, std::mt19937_64& rng,
                                            bool require_all, int max_attempts_per_particle) {
  const double r = req.bounding_radius;
  const Vec3 lo = req.lower + Vec3{r, r, r}, hi = req.upper - Vec3{r, r, r};
  if (!(r > 0.0)) throw std::invalid_argument("insertion needs a positive bounding radius");
  if (hi.x < lo.x || hi.y < lo.y || hi.z < lo.z) {
    std::ostringstream s;
    s << "the insertion region is smaller than one particle's bounding sphere (diameter " << 2 * r << " m)";
    throw InsertionError(s.str(), 0);
  }
  double largest = r;
  for (double o : occupied_radii) largest = std::max(largest, o);
  SphereGrid grid(2.0 * largest);
  for (std::size_t k = 0; k < occupied_centres.size(); ++k) grid.add(occupied_centres[k], occupied_radii[k]);
  std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  std::vector<InsertedParticle> out;
  out.reserve(req.count);
  while (out.size() < req.count) {
    bool placed = false;
    for (int attempt = 0; attempt < max_attempts_per_particle && !placed; ++attempt) {
      const Vec3 c{ux(rng), uy(rng), uz(rng)};
      if (!grid.free(c, r)) continue;
      grid.add(c, r);
      out.push_back({c, req.random_orientation ? random_orientation(rng) : req.orientation});
      placed = true;
    }
    if (!placed) break;
  }
  if (require_all && out.size() < req.count) {
    const Vec3 size = req.upper - req.lower;
    std::ostringstream s;
    s << "the region " << size.x << " x " << size.y << " x " << size.z << " m holds only " << out.size()
      << " of the " << req.count
      << " requested particles at random sequential packing of their bounding spheres (radius " << r
      << " m); enlarge the region or pour the particles in layers (insertion: pour)";
    throw InsertionError(s.str(), out.size());
  }
  return out;
}

void add_periodic_images(const Box& box, double largest_new_radius, std::vector<Vec3>& centres,
                         std::vector<double>& radii) {
  for (int d = 0; d < 3; ++d) {
    if (!box.periodic[static_cast<std::size_t>(d)]) continue;
    const double length = box.upper[d] - box.lower[d];
    const std::size_t n = centres.size();  // the images of earlier directions too: corners
    for (std::size_t i = 0; i < n; ++i) {
      const double reach = radii[i] + largest_new_radius;
      Vec3 image = centres[i];
      if (centres[i][d] - box.lower[d] < reach)
        image[d] += length;
      else if (box.upper[d] - centres[i][d] < reach)
        image[d] -= length;
      else
        continue;
      centres.push_back(image);
      radii.push_back(radii[i]);
    }
  }
}

}  // namespace sqdem::dem
