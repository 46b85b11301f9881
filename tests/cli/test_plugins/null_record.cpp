// A plugin whose record function returns NULL: the loader must say so.
#include "sqdem/plugin/registration.hpp"

SQDEM_PLUGIN_ABI_RECORD()

extern "C" __attribute__((visibility("default"))) const sqdem::PluginRecord* sqdem_plugin_record() {
  return nullptr;
}
