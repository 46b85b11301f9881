#include "app_support.hpp"

#include <iostream>

namespace sqdem::app {

int report_deck_error(const DeckError& e) {
  for (const auto& issue : e.issues()) std::cerr << issue.str() << "\n";
  std::cerr << e.issues().size() << (e.issues().size() == 1 ? " error" : " errors") << "; nothing was run\n";
  return 1;
}

}  // namespace sqdem::app
