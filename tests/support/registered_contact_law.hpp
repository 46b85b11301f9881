#pragma once
// A contact law built through the registry, as a deck's `contact:` section
// would build it (the plugins load by name). `extra` is appended inside the
// section's braces, e.g. ", rolling_resistance: true".
#include <memory>
#include <optional>
#include <string>

#include "sqdem/contact_law.hpp"
#include "sqdem/deck.hpp"
#include "sqdem/registry.hpp"

namespace sqdem::test {

inline std::unique_ptr<ContactLaw> make_contact_law(const std::string& name, const std::string& extra = "") {
  Schema wrapper("test", "test");
  wrapper.model("contact", "contact", std::nullopt, "law").is_required();
  const auto deck =
      Deck::load_string("contact: {model: " + name + extra + "}", "test.yaml", wrapper, Registry::global());
  return Registry::global().create<ContactLaw>("contact", deck.root().section("contact"));
}

}  // namespace sqdem::test
