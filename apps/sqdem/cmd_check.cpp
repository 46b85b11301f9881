// `sqdem check DECK`: validate, build the model as `run` would (every plugin
// constructed, every start-up check), print the resolved deck; runs nothing.
#include <iostream>

#include "app_support.hpp"
#include "commands.hpp"
#include "sqdem/sim/deck_schema.hpp"
#include "sqdem/sim/run.hpp"

namespace sqdem::app {

Action add_check_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "check",
      "Validate a deck, build its model without running it, and print it with every default filled in");
  struct Options {
    std::string deck;
    std::vector<std::string> overrides;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("deck", o->deck, "input deck (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", o->overrides, "override a deck value: key.path=value (repeatable)");
  return [o]() {
    try {
      const Deck deck = Deck::load_file(o->deck, sim::deck_schema(), Registry::global(), o->overrides);
      // What `run` refuses at start-up (a plugin constructor rejecting a
      // value, a region too small, ...) is refused here, located.
      sim::check_scene(deck.root(), o->deck, Registry::global());
      std::cout << "# " << o->deck << ": valid; resolved with all defaults\n" << deck.resolved_yaml();
      return 0;
    } catch (const DeckError& e) {
      return report_deck_error(e);
    }
  };
}

}  // namespace sqdem::app
