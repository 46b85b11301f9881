// Key functions of the plugin interfaces of the DEM and post-processing
// categories: their type information lives in the core so that
// dynamic_cast from a plugin's model works.
#include "sqdem/contact_law.hpp"
#include "sqdem/observer.hpp"

namespace sqdem {

ContactLaw::~ContactLaw() = default;
Observer::~Observer() = default;

}  // namespace sqdem
