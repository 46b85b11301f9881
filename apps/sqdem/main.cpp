// sqdem command-line application: one subcommand per cmd_<name>.cpp.
#include <mpi.h>

#include <Kokkos_Core.hpp>
#include <cstring>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "sqdem/version.hpp"

namespace {

// Kokkos::initialize prints its own 35-line option list when it sees
// --help; sqdem's --help is CLI11's. The argument is hidden from Kokkos
// behind a placeholder and put back afterwards (Kokkos removes the
// arguments it consumes, so positions cannot be used).
char kHelpPlaceholder[] = "--sqdem-help-placeholder";
char kHelp[] = "--help";

void hide_help_from_kokkos(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0) argv[i] = kHelpPlaceholder;
}

void restore_help(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (argv[i] == kHelpPlaceholder) argv[i] = kHelp;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int exit_code = 0;
  {
    hide_help_from_kokkos(argc, argv);
    Kokkos::ScopeGuard kokkos(argc, argv);
    restore_help(argc, argv);
    CLI::App app{"sqdem " SQDEM_VERSION_STRING ": CFD-DEM of super-quadric particles in gas-solid flows"};
    app.set_version_flag("--version", SQDEM_VERSION_STRING);
    app.require_subcommand(1);
    using Adder = sqdem::app::Action (*)(CLI::App&);
    const Adder adders[] = {
        sqdem::app::add_run_command,      sqdem::app::add_check_command, sqdem::app::add_plugins_command,
        sqdem::app::add_describe_command, sqdem::app::add_drag_command,  sqdem::app::add_shape_command,
        sqdem::app::add_analyze_command,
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
      // One write per message, named by rank on several ranks (each rank
      // reports its own error; they usually repeat rank 0's).
      int rank = 0, size = 1;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      MPI_Comm_size(MPI_COMM_WORLD, &size);
      const std::string who = size > 1 ? "sqdem (rank " + std::to_string(rank) + ")" : "sqdem";
      std::cerr << (who + ": error: " + e.what() + "\n") << std::flush;
      exit_code = 1;
    }
  }
  // A rank that fails alone would leave the others waiting in a collective
  // call: on several ranks an error ends all of them (130, an interrupted
  // run's clean checkpoint stop, is reached by every rank together).
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks > 1 && exit_code != 0 && exit_code != 130) MPI_Abort(MPI_COMM_WORLD, exit_code);
  MPI_Finalize();
  return exit_code;
}
