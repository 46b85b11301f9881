#pragma once
// The plugin registry. A model (drag law, contact law, observer) is a
// shared library `sqdem-<category>-<name>.so` found on the plugin search
// path; it is dlopen'ed only when a deck or command names it. The library
// exports one extern "C" function returning a PluginRecord: the ABI it was
// built against and a function that registers its factory.
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqdem/deck.hpp"
#include "sqdem/plugin/registration.hpp"

namespace sqdem {

struct RegistryError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Registry : public ModelResolver, private Registrar {
 public:
  // Search path: SQDEM_PLUGIN_PATH (colon-separated) first, then
  // <directory of libsqdem_core>/sqdem/plugins, which is the build tree's
  // lib/sqdem/plugins or the install prefix's.
  static std::vector<std::filesystem::path> default_search_path();
  // The same; an SQDEM_PLUGIN_PATH entry that does not exist or is not a
  // folder adds a warning (it stays in the path: it may appear later).
  static std::vector<std::filesystem::path> default_search_path(std::vector<std::string>& warnings);
  explicit Registry(std::vector<std::filesystem::path> search_path = default_search_path());
  // The process-wide registry used by the application; the search path's
  // warnings go to standard error when it is made.
  static Registry& global();
  const std::vector<std::string>& search_path_warnings() const { return search_path_warnings_; }

  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }
  // Categories known to the core, whether or not a plugin of it is installed.
  static const std::vector<std::string>& categories();
  // Names of the models of a category found on the search path (not loaded).
  std::vector<std::string> available(const std::string& category) const;
  // Loads (once) and returns a model's entry; throws RegistryError.
  const ModelInfo& get(const std::string& category, const std::string& name);
  // Builds a model and checks it implements the interface of its category.
  template <class Interface>
  std::unique_ptr<Interface> create(const std::string& category, const Params& params);
  // Register a model compiled into the executable (tests).
  void add_builtin(ModelInfo info);

  const Schema* model_schema(const std::string& category, const std::string& name,
                             std::string& problem) override;

 private:
  void add(ModelInfo info) override;
  std::filesystem::path find_library(const std::string& category, const std::string& name) const;
  const ModelInfo& load(const std::string& category, const std::string& name,
                        const std::filesystem::path& library);
  std::vector<std::string> search_path_warnings_;
  std::vector<std::filesystem::path> search_path_;
  std::map<std::pair<std::string, std::string>, ModelInfo> models_;
  std::string loading_;  // library being loaded, recorded in ModelInfo::library
};

template <class Interface>
std::unique_ptr<Interface> Registry::create(const std::string& category, const Params& params) {
  const std::string name = params.string("model");
  const ModelInfo& info = get(category, name);
  std::unique_ptr<Model> model;
  try {
    model = info.create(params);
  } catch (const ParamError&) {
    throw;  // located by the model itself
  } catch (const std::exception& e) {
    // A constructor that rejects its parameters without saying where.
    throw ParamError(params.where() + ": " + category + " model '" + name + "': " + e.what());
  }
  auto* typed = dynamic_cast<Interface*>(model.get());
  if (typed == nullptr)
    throw RegistryError("model '" + name + "' from " + info.library + " does not implement the " + category +
                        " interface");
  model.release();
  return std::unique_ptr<Interface>(typed);
}

}  // namespace sqdem
