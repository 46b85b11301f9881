#pragma once
// Base of every runtime-selected model; the category interfaces
// (DragLaw, ...) derive from it. Their key functions live in the core so
// that dynamic_cast works across plugin libraries.
#include "sqdem/plugin/params.hpp"
#include "sqdem/plugin/schema.hpp"

namespace sqdem {

class Model {
 public:
  virtual ~Model();
  Model() = default;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
};

}  // namespace sqdem
