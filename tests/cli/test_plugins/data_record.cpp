// A plugin whose sqdem_plugin_record is a data object, not a function: the
// loader must refuse it instead of calling into data.
#include "sqdem/plugin/registration.hpp"

SQDEM_PLUGIN_ABI_RECORD()

extern "C" __attribute__((visibility("default"))) const long sqdem_plugin_record[4] = {1, 2, 3, 4};
