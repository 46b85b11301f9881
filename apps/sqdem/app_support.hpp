#pragma once
// Small pieces shared by several commands.
#include <memory>
#include <string>
#include <vector>

#include "sqdem/deck.hpp"
#include "sqdem/registry.hpp"

namespace sqdem::app {

// Validates `key=value` parameters of one model against its schema (as a
// deck would) and builds it through the registry. Throws DeckError or
// RegistryError with the offending key.
template <class Interface>
std::unique_ptr<Interface> make_model(const std::string& category, const std::string& name,
                                      const std::vector<std::string>& params) {
  Schema wrapper("command line", "model given on the command line");
  wrapper.model(category, category, std::nullopt, "the model").is_required();
  std::vector<std::string> overrides{category + ".model=" + name};
  for (const auto& p : params) overrides.push_back(category + "." + p);
  const Deck deck = Deck::load_string("{}", "--param", wrapper, Registry::global(), overrides);
  return Registry::global().create<Interface>(category, deck.root().section(category));
}

// Prints a DeckError one located issue per line; returns exit code 1.
int report_deck_error(const DeckError& e);

}  // namespace sqdem::app
