// The gas section of a deck builds a working solver (Darcy case of
// test_gas_channel.cpp, same closed form), bad input is located, and the
// HDF5/XDMF snapshots hold the solver's fields.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gas_cases.hpp"
#include "sqdem/deck.hpp"
#include "sqdem/gas/gas_output.hpp"
#include "sqdem/gas/gas_schema.hpp"
#include "sqdem/registry.hpp"

namespace {

using namespace gas_cases;
using sqdem::Box;
using sqdem::Deck;
using sqdem::Registry;
using sqdem::Schema;

Schema wrapper() {
  Schema s("test", "test deck");
  s.section("gas", gas_schema(), "gas phase");
  return s;
}

const char* const kDarcyDeck = R"(gas:
  density: 1.2
  viscosity: 1.8e-5
  gravity: [0, 0, -9.81]
  cells: [2, 2, 16]
  boundaries:
    x_min: {type: periodic}
    x_max: {type: periodic}
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min: {type: inlet, schedule: [{time: 0, velocity: [0, 0, 0.25]}]}
    z_max: {type: outlet, pressure: 100000}
  time: {dt: 1e-3}
  pressure_solver: {relative_tolerance: 1e-12}
)";

TEST(GasDeck, DarcyFromDeckAndSnapshot) {
  const Deck deck = Deck::load_string(kDarcyDeck, "case.yaml", wrapper(), Registry::global());
  Box box;
  box.lower = {0.0, 0.0, 0.0};
  box.upper = {0.05, 0.05, 0.2};
  box.periodic = {true, true, false};
  auto s = make_gas_solver(deck.root().section("gas"), box, MPI_COMM_WORLD);
  const StructuredGrid& grid = s->grid();
  const std::size_t n = static_cast<std::size_t>(grid.num_owned_cells());
  // The inlet's 0.25 m/s is superficial (the default): gas velocity u = U / eps.
  const double eps = 0.5, beta = 1e4, u = 0.5;
  s->reset_voidage(std::vector<double>(n, eps));
  s->set_drag_coefficient(std::vector<double>(n, beta));
  for (int k = 0; k < 3; ++k) s->step();
  // dp/dz = -(rho g + beta u / eps) (eq. 2 at steady state, u_s = 0).
  const double slope = 1.2 * 9.81 + beta * u / eps;
  const auto p = s->pressure();
  double err = 0.0;
  for (std::size_t l = 0; l < n; ++l) {
    const double z = grid.cell_centre(grid.cell_of_local(static_cast<std::int64_t>(l))).z;
    err = std::max(err, std::abs(p[l] - 1e5 - slope * (0.2 - z)) / (slope * 0.2));
  }
  EXPECT_LT(global_max(err), 1e-9);

  // Snapshot round trip: the file holds the gathered fields in global order.
  const std::string dir = (std::filesystem::temp_directory_path() / "sqdem_gas_deck_test").string();
  GasFieldWriter writer(dir);
  writer.write(*s, s->step_count());
  if (grid.rank() == 0) {
    const std::string file = dir + "/fields/fields_3.h5";
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    std::vector<double> pf(static_cast<std::size_t>(grid.num_global_cells()));
    const hid_t d = H5Dopen2(f, "p", H5P_DEFAULT);
    ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, pf.data()), 0);
    H5Dclose(d);
    H5Fclose(f);
    for (std::size_t g = 0; g < pf.size(); ++g) {
      const double z = grid.cell_centre(grid.cell_of_global(static_cast<std::int64_t>(g))).z;
      EXPECT_NEAR(pf[g], 1e5 + slope * (0.2 - z), 1e-8 * slope * 0.2);
    }
    std::ifstream x(dir + "/fields.xmf");
    std::stringstream text;
    text << x.rdbuf();
    EXPECT_NE(text.str().find("3DCoRectMesh"), std::string::npos);
    EXPECT_NE(text.str().find("fields/fields_3.h5:/u_g"), std::string::npos);
  }
}

TEST(GasDeck, ProblemsAreLocated) {
  const std::string bad =
      std::string(kDarcyDeck)
          .replace(std::string(kDarcyDeck).find("x_max: {type: periodic}"), 23, "x_max: {type: wall}");
  const Deck deck = Deck::load_string(bad, "case.yaml", wrapper(), Registry::global());
  try {
    gas_options(deck.root().section("gas"));
    FAIL() << "accepted periodic on one face only";
  } catch (const sqdem::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("case.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("periodic"), std::string::npos) << e.what();
  }
}

}  // namespace
