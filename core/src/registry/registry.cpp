#include "sqdem/registry.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <set>
#include <sstream>

namespace sqdem {

namespace fs = std::filesystem;

namespace {

const std::string kPrefix = "sqdem-";
const std::string kSuffix = ".so";

std::string library_file_name(const std::string& category, const std::string& name) {
  return kPrefix + category + "-" + name + kSuffix;
}

// Directory holding libsqdem_core itself, found through a symbol of ours.
fs::path core_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&library_file_name), &info) != 0 && info.dli_fname != nullptr)
    return fs::absolute(fs::path(info.dli_fname)).parent_path();
  return {};
}

std::string list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? std::string("none installed") : out;
}

}  // namespace

std::vector<fs::path> Registry::default_search_path() {
  std::vector<fs::path> path;
  if (const char* env = std::getenv("SQDEM_PLUGIN_PATH")) {
    std::stringstream ss(env);
    for (std::string dir; std::getline(ss, dir, ':');)
      if (!dir.empty()) path.emplace_back(dir);
  }
  const fs::path core_dir = core_library_dir();
  if (!core_dir.empty()) path.push_back(core_dir / "sqdem" / "plugins");
  return path;
}

Registry::Registry(std::vector<fs::path> search_path) : search_path_(std::move(search_path)) {}

Registry& Registry::global() {
  static Registry registry;
  return registry;
}

const std::vector<std::string>& Registry::categories() {
  static const std::vector<std::string> all = {"drag", "contact", "observer"};
  return all;
}

std::vector<std::string> Registry::available(const std::string& category) const {
  std::set<std::string> names;
  for (const auto& [key, info] : models_)
    if (key.first == category) names.insert(key.second);
  const std::string prefix = kPrefix + category + "-";
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string file = entry.path().filename().string();
      if (file.size() > prefix.size() + kSuffix.size() && file.rfind(prefix, 0) == 0 &&
          file.compare(file.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0)
        names.insert(file.substr(prefix.size(), file.size() - prefix.size() - kSuffix.size()));
    }
  }
  return {names.begin(), names.end()};
}

fs::path Registry::find_library(const std::string& category, const std::string& name) const {
  for (const auto& dir : search_path_) {
    const fs::path candidate = dir / library_file_name(category, name);
    std::error_code ec;
    if (fs::exists(candidate, ec)) return candidate;
  }
  return {};
}

const ModelInfo& Registry::get(const std::string& category, const std::string& name) {
  const auto key = std::make_pair(category, name);
  if (auto it = models_.find(key); it != models_.end()) return it->second;

  const auto& cats = categories();
  if (std::find(cats.begin(), cats.end(), category) == cats.end())
    throw RegistryError("unknown model category '" + category + "' (categories: " + list(cats) + ")");

  const fs::path library = find_library(category, name);
  if (library.empty()) {
    const auto known = available(category);
    std::string message = "unknown " + category + " model '" + name + "' (known: " + list(known) + ")";
    const std::string near = nearest_match(name, known);
    if (!near.empty()) message += "; did you mean '" + near + "'?";
    std::string dirs;
    for (const auto& d : search_path_) dirs += (dirs.empty() ? "" : ":") + d.string();
    message += "; plugin search path: " + (dirs.empty() ? std::string("<empty>") : dirs);
    throw RegistryError(message);
  }

  // RTLD_LOCAL keeps plugins' symbols apart; the library is never closed
  // because Kokkos kernels and static objects in it may outlive any scope.
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw RegistryError("cannot load " + category + " model '" + name + "' from " + library.string() + ": " +
                        (why ? why : "unknown dlopen error"));
  }
  dlerror();
  void* symbol = dlsym(handle, "sqdem_plugin_record");
  if (symbol == nullptr) {
    const char* why = dlerror();
    throw RegistryError(library.string() + " is not an sqdem plugin: no sqdem_plugin_record() (" +
                        (why ? why : "") + ")");
  }
  using RecordFn = const PluginRecord* (*)();
  const PluginRecord* record = reinterpret_cast<RecordFn>(symbol)();
  const std::string mismatch = PluginAbi::current().mismatch(record->abi);
  if (!mismatch.empty())
    throw RegistryError(library.string() + " was built against a different sqdem/Kokkos configuration: " +
                        mismatch + "; rebuild the plugin against this sqdem");
  if (category != record->category || name != record->name)
    throw RegistryError(library.string() + " provides " + record->category + "/" + record->name +
                        ", but its file name says " + category + "/" + name);
  loading_ = library.string();
  record->register_models(*this);
  loading_.clear();
  if (auto it = models_.find(key); it != models_.end()) return it->second;
  throw RegistryError(library.string() + " did not register " + category + "/" + name);
}

void Registry::add(ModelInfo info) {
  info.library = loading_;
  auto key = std::make_pair(info.category, info.name);
  models_[key] = std::move(info);
}

void Registry::add_builtin(ModelInfo info) {
  loading_.clear();
  add(std::move(info));
}

const Schema* Registry::model_schema(const std::string& category, const std::string& name,
                                     std::string& problem) {
  try {
    return &get(category, name).schema;
  } catch (const RegistryError& e) {
    problem = e.what();
    return nullptr;
  }
}

}  // namespace sqdem
