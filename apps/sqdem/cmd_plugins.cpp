// `sqdem plugins`: the model categories and the models found on the plugin path.
#include <iostream>

#include "commands.hpp"
#include "sqdem/registry.hpp"

namespace sqdem::app {

Action add_plugins_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("plugins", "List model categories and the models on the plugin search path");
  auto verbose = std::make_shared<bool>(false);
  cmd->add_flag("--verbose,-v", *verbose, "Load each model and print its one-line description and library");
  return [verbose]() {
    Registry& registry = Registry::global();
    std::cout << "plugin search path:\n";
    for (const auto& dir : registry.search_path()) std::cout << "  " << dir.string() << "\n";
    int failures = 0;
    for (const auto& category : Registry::categories()) {
      const auto names = registry.available(category);
      std::cout << category << ":" << (names.empty() ? " (none installed)" : "") << "\n";
      for (const auto& name : names) {
        std::cout << "  " << name;
        if (*verbose) {
          try {
            const ModelInfo& info = registry.get(category, name);
            std::cout << " - " << info.schema.doc() << "\n      [" << info.library << "]";
          } catch (const std::exception& e) {
            std::cout << " - FAILED TO LOAD: " << e.what();
            ++failures;
          }
        }
        std::cout << "\n";
      }
    }
    return failures == 0 ? 0 : 1;
  };
}

}  // namespace sqdem::app
