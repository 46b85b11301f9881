#pragma once
// The schema of a whole input deck: the sections a scene may have. Each
// section is optional; what a deck leaves out is not built (no `gas:` means
// no gas solver). `sqdem describe deck` prints it.
#include "sqdem/schema.hpp"

namespace sqdem::sim {

Schema deck_schema();

}  // namespace sqdem::sim
