// `sqdem run DECK --out DIR [--set key.path=value]...`
#include <iostream>

#include "app_support.hpp"
#include "commands.hpp"
#include "sqdem/sim/dem_scene.hpp"
#include "sqdem/sim/run.hpp"

namespace sqdem::app {

Action add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Validate a deck and run it into an output directory");
  auto o = std::make_shared<sim::RunOptions>();
  cmd->add_option("deck", o->deck_file, "input deck (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out,-o", o->out_dir, "output directory")->required();
  cmd->add_option("--set", o->overrides, "override a deck value: key.path=value (repeatable)");
  cmd->add_flag("--overwrite", o->overwrite, "allow writing into a non-empty output directory");
  auto latest = std::make_shared<bool>(false);
  cmd->add_flag("--restart", *latest, "continue from the newest checkpoint in the output directory");
  cmd->add_option("--restart-from", o->restart, "continue from this checkpoint file")
      ->check(CLI::ExistingFile);
  return [o, latest]() {
    if (*latest && o->restart.empty()) o->restart = "latest";
    try {
      return sim::run(*o, Registry::global());
    } catch (const DeckError& e) {
      return report_deck_error(e);
    } catch (const sim::RunInterrupted& e) {
      std::cerr << "sqdem run: " << e.what() << "\n";
      return 130;
    }
  };
}

}  // namespace sqdem::app
