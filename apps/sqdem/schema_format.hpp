#pragma once
// Text and Markdown renderings of a Schema, shared by `describe` and docs.
#include <string>

#include "sqdem/schema.hpp"

namespace sqdem::app {

// `level` is the Markdown heading level of the title (nested sections go deeper).
std::string format_schema(const Schema& schema, const std::string& title, bool markdown, int level);

}  // namespace sqdem::app
