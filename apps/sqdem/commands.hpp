#pragma once
// Each `sqdem <command>` lives in its own cmd_<command>.cpp and exposes one
// add_<command>_command() that declares its options on the CLI11 app and
// returns the action main() runs when that command is chosen.
#include <CLI/CLI.hpp>

#include <functional>

namespace sqdem::app {

// Returns the process exit code. Errors the user can fix are printed to
// stderr by the action itself (located, one per line) and give exit code 1.
using Action = std::function<int()>;

Action add_run_command(CLI::App& app);
Action add_check_command(CLI::App& app);
Action add_plugins_command(CLI::App& app);
Action add_describe_command(CLI::App& app);
Action add_drag_command(CLI::App& app);
Action add_shape_command(CLI::App& app);
Action add_analyze_command(CLI::App& app);

}  // namespace sqdem::app
