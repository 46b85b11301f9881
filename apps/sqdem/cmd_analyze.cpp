// `sqdem analyze DECK --from RUN_DIR [--out DIR] [--set key=value]...`
#include "app_support.hpp"
#include "commands.hpp"
#include "sqdem/sim/analyze.hpp"

namespace sqdem::app {

Action add_analyze_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("analyze", "Run a deck's observers on the particle snapshots of an earlier run");
  auto o = std::make_shared<sim::AnalyzeOptions>();
  cmd->add_option("deck", o->deck_file, "deck whose observers to run (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--from", o->from, "run directory holding particles/snapshot_*.h5")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out,-o", o->out_dir, "output directory (default: RUN_DIR/analysis)");
  cmd->add_option("--set", o->overrides, "override a deck value: key.path=value (repeatable)");
  cmd->add_flag("--overwrite", o->overwrite, "allow writing into a non-empty output directory");
  cmd->add_flag(
      "--resample", o->resample,
      "accept an observer interval that is not a multiple of the snapshot interval (it then samples "
      "the first snapshot at or after each due time; a warning lists them)");
  return [o]() {
    try {
      return sim::analyze(*o, Registry::global());
    } catch (const DeckError& e) {
      return report_deck_error(e);
    }
  };
}

}  // namespace sqdem::app
