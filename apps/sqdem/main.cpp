// sqdem command-line application: one subcommand per cmd_<name>.cpp.
#include <mpi.h>

#include <Kokkos_Core.hpp>
#include <iostream>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "sqdem/version.hpp"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int exit_code = 0;
  {
    Kokkos::ScopeGuard kokkos(argc, argv);
    CLI::App app{"sqdem " SQDEM_VERSION_STRING ": CFD-DEM of super-quadric particles in gas-solid flows"};
    app.set_version_flag("--version", SQDEM_VERSION_STRING);
    app.require_subcommand(1);
    using Adder = sqdem::app::Action (*)(CLI::App&);
    const Adder adders[] = {
        sqdem::app::add_run_command,      sqdem::app::add_check_command, sqdem::app::add_plugins_command,
        sqdem::app::add_describe_command, sqdem::app::add_drag_command,  sqdem::app::add_shape_command, sqdem::app::add_analyze_command,
    };
    std::vector<std::pair<CLI::App*, sqdem::app::Action>> commands;
    for (Adder add : adders) {
      sqdem::app::Action action = add(app);
      commands.emplace_back(app.get_subcommands({}).back(), std::move(action));
    }
    try {
      app.parse(argc, argv);
      for (auto& [command, action] : commands)
        if (command->parsed()) exit_code = action();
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
