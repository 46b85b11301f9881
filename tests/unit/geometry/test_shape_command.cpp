// `sqdem shape` (apps/sqdem/cmd_shape.cpp) driven in-process: its JSON must
// carry the closed-form values, and bad input must name the option and give
// exit code 1.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

struct CommandResult {
  int code = -1;
  std::string out, err;
};

CommandResult run_shape(std::vector<std::string> args) {
  CLI::App app{"test"};
  auto action = sqdem::app::add_shape_command(app);
  args.insert(args.begin(), "shape");
  std::vector<const char*> argv{"sqdem"};
  for (const auto& a : args) argv.push_back(a.c_str());
  CommandResult r;
  std::ostringstream out, err;
  auto* old_out = std::cout.rdbuf(out.rdbuf());
  auto* old_err = std::cerr.rdbuf(err.rdbuf());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
    r.code = action();
  } catch (const CLI::ParseError& e) {
    r.code = e.get_exit_code();
  }
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

TEST(ShapeCommand, JsonForAnEllipsoidCarriesTheClosedForms) {
  const CommandResult r =
      run_shape({"--semi-axes", "1", "2", "3", "--direction", "0", "0", "1", "--density", "2", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double V = 4.0 / 3.0 * kPi * 6.0, m = 2.0 * V;
  EXPECT_NEAR(j.at("volume").get<double>(), V, 1e-13 * V);
  EXPECT_NEAR(j.at("mass").get<double>(), m, 1e-13 * m);
  EXPECT_NEAR(j.at("dv").get<double>(), 2.0 * std::cbrt(6.0), 1e-13);
  EXPECT_NEAR(j.at("bounding_radius").get<double>(), 3.0, 1e-15);
  // I_xx = m (b^2 + c^2)/5 etc.
  EXPECT_NEAR(j.at("inertia")[0].get<double>(), m * 13.0 / 5.0, 1e-12 * m);
  EXPECT_NEAR(j.at("inertia")[2].get<double>(), m * 5.0 / 5.0, 1e-12 * m);
  // Eq. 17 along z: pi a b; phi_perp = (pi dv^2/4) / (pi a b) = (abc)^(2/3) / (ab).
  EXPECT_NEAR(j.at("projected_area").get<double>(), 2.0 * kPi, 1e-13);
  EXPECT_NEAR(j.at("crosswise_sphericity").get<double>(), std::cbrt(36.0) / 2.0, 1e-13);
  EXPECT_NEAR(j.at("support")[2].get<double>(), 3.0, 1e-15);
  const double phi = j.at("sphericity").get<double>();
  EXPECT_NEAR(phi, kPi * std::pow(j.at("dv").get<double>(), 2) / j.at("surface_area").get<double>(), 1e-14);
  EXPECT_LT(phi, 1.0);
}

TEST(ShapeCommand, DefaultDensityIsOneAndTableIsPrinted) {
  const CommandResult r = run_shape({"--semi-axes", "1", "1", "1", "--blockiness", "4", "4", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j.at("mass").get<double>(), j.at("volume").get<double>());
  EXPECT_FALSE(j.contains("projected_area"));
  const CommandResult t = run_shape({"--semi-axes", "1", "1", "1"});
  ASSERT_EQ(t.code, 0);
  EXPECT_NE(t.out.find("volume"), std::string::npos);
  EXPECT_NE(t.out.find("m^3"), std::string::npos);
}

TEST(ShapeCommand, InvalidInputNamesTheOptionAndExitsWithOne) {
  const CommandResult a = run_shape({"--semi-axes", "1", "0", "1"});
  EXPECT_EQ(a.code, 1);
  EXPECT_NE(a.err.find("--semi-axes"), std::string::npos) << a.err;
  const CommandResult n = run_shape({"--semi-axes", "1", "1", "1", "--blockiness", "1.5", "2"});
  EXPECT_EQ(n.code, 1);
  EXPECT_NE(n.err.find("--blockiness"), std::string::npos) << n.err;
  const CommandResult d = run_shape({"--semi-axes", "1", "1", "1", "--direction", "0", "0", "0"});
  EXPECT_EQ(d.code, 1);
  EXPECT_NE(d.err.find("--direction"), std::string::npos) << d.err;
  const CommandResult rho = run_shape({"--semi-axes", "1", "1", "1", "--density", "-3"});
  EXPECT_EQ(rho.code, 1);
  EXPECT_NE(rho.err.find("--density"), std::string::npos) << rho.err;
}

}  // namespace
