#pragma once
// Moved to the plugin API (sqdem/plugin/); this path stays for in-tree code.
#include "sqdem/plugin/vec3.hpp"
