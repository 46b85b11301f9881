// Test plugins: one registers like a real one but states a different ABI
// version in its ABI section, which the registry must refuse before
// loading it; built with SQDEM_NO_ABI_SECTION it is a plugin of an sqdem
// older than ABI 5, whose record is only returned by its function.
#include "sqdem/drag/drag_law.hpp"
#include "sqdem/registry.hpp"

namespace {
void register_nothing(sqdem::Registrar&) {}

constexpr sqdem::PluginAbi other_abi() {
  sqdem::PluginAbi abi = sqdem::PluginAbi::current();
  abi.abi_version += 1;
  return abi;
}
}  // namespace

#ifndef SQDEM_NO_ABI_SECTION
__attribute__((used, section(SQDEM_PLUGIN_ABI_SECTION))) static constexpr sqdem::PluginAbi abi_section =
    other_abi();
#endif

extern "C" __attribute__((visibility("default"))) const sqdem::PluginRecord* sqdem_plugin_record() {
  static const sqdem::PluginRecord record{other_abi(), "drag", PLUGIN_NAME, &register_nothing};
  return &record;
}
