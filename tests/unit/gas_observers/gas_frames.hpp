#pragma once
// Synthetic gas frames for the gas-observer tests, on top of the mixing
// tests' particle frames, registry helper and CSV reader.
#include <functional>
#include <string>

#include "../mixing/synthetic_frames.hpp"

namespace gas_test {

using mixing_test::make_observer;
using mixing_test::OwnedFrame;
using mixing_test::read_csv;
using mixing_test::temporary_run;
using sqdem::Vec3;

// A grid with every field sized and set to still air at 1 atm.
inline sqdem::GasFrame grid(const Vec3& origin, const Vec3& spacing, std::array<int, 3> cells) {
  sqdem::GasFrame g;
  g.origin = origin;
  g.spacing = spacing;
  g.cells = cells;
  const std::size_t n = static_cast<std::size_t>(cells[0]) * cells[1] * cells[2];
  g.voidage.assign(n, 1.0);
  g.pressure.assign(n, 101325.0);
  g.velocity.assign(n, Vec3{});
  return g;
}

// Sets field[cell] = f(cell centre) over the whole grid.
inline void fill(sqdem::GasFrame& g, std::vector<double>& field,
                 const std::function<double(const Vec3&)>& f) {
  for (int k = 0; k < g.cells[2]; ++k)
    for (int j = 0; j < g.cells[1]; ++j)
      for (int i = 0; i < g.cells[0]; ++i) field[g.index(i, j, k)] = f(g.centre(i, j, k));
}

// The message of the ParamError that building (or `then` using) the observer raises.
inline std::string param_error(const std::string& body,
                               const std::function<void(sqdem::Observer&)>& then = nullptr) {
  try {
    auto observer = make_observer(body);
    if (then) then(*observer);
  } catch (const sqdem::ParamError& e) {
    return e.what();
  }
  return "";
}

// A frame at time t over `particles` with the gas fields `gas`.
inline sqdem::ParticleFrame with_gas(const OwnedFrame& particles, const sqdem::GasFrame& gas, double t) {
  sqdem::ParticleFrame f = particles.frame(t);
  f.gas = &gas;
  return f;
}

}  // namespace gas_test
