// Test plugin: registers like a real one but states a different ABI
// version, which the registry must refuse before calling into it.
#include "sqdem/drag/drag_law.hpp"
#include "sqdem/registry.hpp"

namespace {
void register_nothing(sqdem::Registrar&) {}
}  // namespace

extern "C" __attribute__((visibility("default"))) const sqdem::PluginRecord* sqdem_plugin_record() {
  static sqdem::PluginRecord record{sqdem::PluginAbi::current(), "drag", "abi-mismatch", &register_nothing};
  record.abi.abi_version += 1;
  return &record;
}
