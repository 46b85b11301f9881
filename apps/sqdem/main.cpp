// sqdem command-line application: one subcommand per cmd_<name>.cpp.
#include <mpi.h>

#include <Kokkos_Core.hpp>
#include <iostream>
#include <vector>

#include "commands.hpp"
#include "sqdem/version.hpp"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int exit_code = 0;
  {
    Kokkos::ScopeGuard kokkos(argc, argv);
    CLI::App app{"sqdem " SQDEM_VERSION_STRING
                 ": CFD-DEM of super-quadric particles in gas-solid flows"};
    app.set_version_flag("--version", SQDEM_VERSION_STRING);
    app.require_subcommand(1);
    using Adder = sqdem::app::Action (*)(CLI::App&);
    const std::vector<Adder> adders = {
        sqdem::app::add_shape_command,
    };
    std::vector<sqdem::app::Action> actions;
    for (Adder add : adders) actions.push_back(add(app));
    try {
      app.parse(argc, argv);
      const auto chosen = app.get_subcommands();
      for (std::size_t i = 0; i < app.get_subcommands({}).size(); ++i) {
        if (app.get_subcommands({})[i] == chosen.front()) exit_code = actions[i]();
      }
    } catch (const CLI::ParseError& e) {
      exit_code = app.exit(e);
    } catch (const std::exception& e) {
      std::cerr << "sqdem: error: " << e.what() << "\n";
      exit_code = 1;
    }
  }
  MPI_Finalize();
  return exit_code;
}
