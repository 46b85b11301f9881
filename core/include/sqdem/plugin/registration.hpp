#pragma once
// How a plugin registers its model: the class has `static Schema schema()`
// and a constructor from `const Params&`, and its source file ends with one
//   SQDEM_PLUGIN(category, "name", Class)
// line. The library is found as sqdem-<category>-<name>.so on the plugin
// search path and exports one extern "C" function returning a PluginRecord:
// the ABI it was built against and a function that registers its factory.
#include <functional>
#include <memory>
#include <string>

#include "sqdem/plugin/abi.hpp"
#include "sqdem/plugin/model.hpp"

namespace sqdem {

struct ModelInfo {
  std::string category;
  std::string name;
  Schema schema;
  std::function<std::unique_ptr<Model>(const Params&)> create;
  std::string library;  // path of the library that provided it ("" if built in)
};

// What a plugin's registration function receives.
class Registrar {
 public:
  virtual ~Registrar() = default;
  virtual void add(ModelInfo info) = 0;
};

// Builds the ModelInfo of a class with `static Schema schema()` and a
// constructor taking `const Params&`.
template <class T>
ModelInfo make_model_info(const char* category, const char* name) {
  ModelInfo info;
  info.category = category;
  info.name = name;
  info.schema = T::schema();
  info.create = [](const Params& p) -> std::unique_ptr<Model> { return std::make_unique<T>(p); };
  return info;
}

}  // namespace sqdem

// The plugin's PluginAbi in the ELF section the core reads before loading
// the library (part of SQDEM_PLUGIN; a plugin never writes it itself).
#define SQDEM_PLUGIN_ABI_RECORD()                                                                          \
  __attribute__((used,                                                                                     \
                 section(SQDEM_PLUGIN_ABI_SECTION))) static constexpr sqdem::PluginAbi sqdem_plugin_abi_ = \
      sqdem::PluginAbi::current();

// One registration line per plugin source file:
//   SQDEM_PLUGIN(drag, "holzer-sommerfeld", HolzerSommerfeldDrag)
// The category is a bare word (drag, contact, observer).
#define SQDEM_PLUGIN(CATEGORY, NAME, CLASS)                                                            \
  static void sqdem_register_models_(sqdem::Registrar& registrar) {                                    \
    registrar.add(sqdem::make_model_info<CLASS>(#CATEGORY, NAME));                                     \
  }                                                                                                    \
  SQDEM_PLUGIN_ABI_RECORD()                                                                            \
  extern "C" __attribute__((visibility("default"))) const sqdem::PluginRecord* sqdem_plugin_record() { \
    static const sqdem::PluginRecord record{sqdem::PluginAbi::current(), #CATEGORY, NAME,              \
                                            &sqdem_register_models_};                                  \
    return &record;                                                                                    \
  }
