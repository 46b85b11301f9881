#pragma once
// Particle insertion: random positions in a box region with bounding
// spheres that overlap neither each other nor already present particles, at
// random (uniform on SO(3)) or given orientations. Bounding spheres make
// the check exact but conservative: a region holds at most ~38% of its
// volume in bounding spheres at random sequential packing, so tall beds are
// poured in layers (InsertionPlan::pour) rather than filled at once.
#include <array>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "sqdem/math/vec3.hpp"
#include "sqdem/observer.hpp"

namespace sqdem::dem {

struct InsertionRequest {
  Vec3 lower, upper;             // region for the particle centres' bounding spheres [m]
  std::size_t count = 0;         // how many to place now
  double bounding_radius = 0.0;  // of the shape [m]
  bool random_orientation = true;
  Quat orientation;  // used when !random_orientation
  Vec3 velocity;     // initial velocity [m/s]
};

struct InsertedParticle {
  Vec3 position;
  Quat orientation;
};

// Thrown when the region cannot take the requested count; says how many fit.
struct InsertionError : std::runtime_error {
  InsertionError(const std::string& what, std::size_t placed_) : std::runtime_error(what), placed(placed_) {}
  std::size_t placed;
};

// Places up to request.count particles, avoiding `occupied` spheres (centre
// and radius of particles already in the scene). Throws InsertionError if
// fewer fit after `max_attempts_per_particle` failed tries in a row when
// `require_all`; otherwise returns what fitted.
std::vector<InsertedParticle> insert_random(const InsertionRequest& request,
                                            const std::vector<Vec3>& occupied_centres,
                                            const std::vector<double>& occupied_radii, std::mt19937_64& rng,
                                            bool require_all, int max_attempts_per_particle = 2000);

// Adds to the occupied spheres the periodic images of those within their
// radius plus `largest_new_radius` of a periodic face of `box` (corners of
// two or three periodic directions included): across the face such a sphere
// is near the other side too, where insert_random would not see it.
void add_periodic_images(const Box& box, double largest_new_radius, std::vector<Vec3>& occupied_centres,
                         std::vector<double>& occupied_radii);

// Uniform random rotation (Shoemake 1992).
Quat random_orientation(std::mt19937_64& rng);

}  // namespace sqdem::dem
