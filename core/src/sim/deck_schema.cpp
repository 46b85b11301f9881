#include "sqdem/sim/deck_schema.hpp"

#include "sqdem/sim/dem_scene.hpp"
#include "sqdem/sim/drag_study.hpp"

namespace sqdem::sim {

Schema deck_schema() {
  Schema deck("deck", "An sqdem input deck. Every section is optional; a scene builds only what it names.");
  deck.string("name", std::string("unnamed"), "a short name for the case, used in reports");
  deck.string("description", std::string(""), "free text describing the case");
  deck.section("drag_study", drag_study_schema(),
               "evaluate drag laws over Re_p for given shapes and flow directions (no simulation)");
  add_dem_schema(deck);
  return deck;
}

}  // namespace sqdem::sim
