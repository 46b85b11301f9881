#pragma once
// Shared helpers of the CFD-DEM coupling verification tests: run a deck in
// a temporary directory and read its summary and monitor CSVs; build the
// gas solver, DEM solver and drag law directly for the single-particle and
// conservation cases; closed-form references that do not use the library.
#include <gtest/gtest.h>

#include <mpi.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "monitor_csv.hpp"
#include "sqdem/contact_law.hpp"
#include "sqdem/deck.hpp"
#include "sqdem/drag/drag_law.hpp"
#include "sqdem/registry.hpp"
#include "sqdem/sim/run.hpp"

namespace coupling_cases {

namespace fs = std::filesystem;

inline int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

// A fresh run directory per case and test process (ctest may run cases in
// parallel), shared by the ranks of an MPI test: named by rank 0's pid.
inline fs::path case_dir(const std::string& name) {
  long pid = static_cast<long>(::getpid());
  MPI_Bcast(&pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  const fs::path d = fs::temp_directory_path() / ("sqdem_coupling_" + name + "_" + std::to_string(pid));
  if (rank() == 0) {
    fs::remove_all(d);
    fs::create_directories(d);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return d;
}

struct DeckRun {
  fs::path dir;  // run directory
  nlohmann::json summary;
};

// Writes the deck, runs it in-process (on every rank of the test) and loads
// summary.json.
inline DeckRun run_deck(const std::string& name, const std::string& yaml) {
  const fs::path base = case_dir(name);
  if (rank() == 0) {
    std::ofstream out(base / "deck.yaml");
    out << yaml;
  }
  MPI_Barrier(MPI_COMM_WORLD);
  sqdem::sim::RunOptions o;
  o.deck_file = (base / "deck.yaml").string();
  o.out_dir = (base / "run").string();
  o.overwrite = true;
  const int rc = sqdem::sim::run(o, sqdem::Registry::global());
  EXPECT_EQ(rc, 0) << "sqdem run of " << o.deck_file;
  MPI_Barrier(MPI_COMM_WORLD);  // rank 0 has written the run directory
  DeckRun r;
  r.dir = base / "run";
  std::ifstream in(r.dir / "summary.json");
  r.summary = nlohmann::json::parse(in);
  return r;
}

// A monitor CSV (header line, '#'-units line, rows) as columns by name.
inline std::map<std::string, std::vector<double>> read_csv(const fs::path& file) {
  EXPECT_TRUE(std::ifstream(file).good()) << "cannot read " << file;
  return sqdem_test::read_monitor_csv(file);
}

// A case's override file (cases/paper-bed/slice.set): one key=value per
// line, '#' comments; each becomes a --set of the run.
inline std::vector<std::string> read_set_file(const fs::path& file) {
  std::vector<std::string> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') out.push_back(line);
  EXPECT_FALSE(out.empty()) << "cannot read " << file;
  return out;
}

// Mean of y over the rows with t in [t0, t1).
inline double window_mean(const std::vector<double>& t, const std::vector<double>& y, double t0, double t1) {
  double s = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < t.size() && k < y.size(); ++k)
    if (t[k] >= t0 && t[k] < t1) s += y[k], ++n;
  EXPECT_GT(n, 0) << "no samples in [" << t0 << ", " << t1 << ")";
  return n > 0 ? s / n : std::nan("");
}

// A model of `category` from a one-line YAML mapping, e.g. "{model: holzer-sommerfeld}".
template <class T>
std::shared_ptr<T> make_model(const std::string& category, const std::string& yaml) {
  sqdem::Schema wrapper("test", "test");
  wrapper.model("m", category, std::nullopt, "the model").is_required();
  const sqdem::Deck deck =
      sqdem::Deck::load_string("m: " + yaml, "test.yaml", wrapper, sqdem::Registry::global());
  return sqdem::Registry::global().create<T>(category, deck.root().section("m"));
}

// ---- independent references (no library code) ----

// Hoelzer & Sommerfeld (2008) eq. 16 as written in the paper with the
// DESIGN.md erratum on the last term, referred to pi d_v^2 / 4.
inline double holzer_sommerfeld_cd0(double re, double phi, double phi_perp) {
  const double newton = phi >= 1.0 ? 0.42 : 0.42 * std::pow(10.0, 0.4 * std::pow(-std::log10(phi), 0.2));
  return 8.0 / (re * std::sqrt(phi_perp)) + 16.0 / (re * std::sqrt(phi)) +
         3.0 / (std::sqrt(re) * std::pow(phi, 0.75)) + newton / phi_perp;
}

// Prolate spheroid, semi-axes a > b = c: surface area (closed form) and
// volume-equivalent diameter.
inline double spheroid_surface(double a, double b) {
  const double e = std::sqrt(1.0 - b * b / (a * a));
  return 2.0 * M_PI * b * b * (1.0 + a / (b * e) * std::asin(e));
}
inline double spheroid_dv(double a, double b) { return 2.0 * std::cbrt(a * b * b); }
inline double spheroid_sphericity(double a, double b) {
  const double dv = spheroid_dv(a, b);
  return M_PI * dv * dv / spheroid_surface(a, b);
}

// Ergun (1952): dp/L [Pa/m] at superficial velocity U.
inline double ergun_gradient(double U, double eps, double dv, double phi, double rho, double mu) {
  const double d = phi * dv;
  return 150.0 * mu * U * (1.0 - eps) * (1.0 - eps) / (eps * eps * eps * d * d) +
         1.75 * rho * U * U * (1.0 - eps) / (eps * eps * eps * d);
}

}  // namespace coupling_cases
