#include "sqdem/registry.hpp"

#include <cxxabi.h>
#include <dlfcn.h>
#include <elf.h>
#include <link.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <set>
#include <sstream>

#include "plugin_file.hpp"

namespace sqdem {

namespace fs = std::filesystem;

namespace {

const std::string kPrefix = "sqdem-";
const std::string kSuffix = ".so";
const char* const kPathVariable = "SQDEM_PLUGIN_PATH";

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

// A model or category name as a deck writes it: it becomes part of a file
// name inside a plugin folder, so it must not be a path.
bool is_plain_name(const std::string& name) {
  if (name.empty() || name.find("..") != std::string::npos || name.front() == '.' || name.front() == '-')
    return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_' || c == '.' || c == '+';
  });
}

// dlerror() text with its mangled C++ symbol names demangled.
std::string readable_dlerror() {
  const char* why = dlerror();
  std::string text = why != nullptr ? why : "unknown dlopen error";
  const std::string marker = "undefined symbol: ";
  const auto at = text.find(marker);
  if (at == std::string::npos) return text;
  const auto begin = at + marker.size();
  const auto end = text.find_first_of(" \t,", begin);
  const std::string symbol = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
  int status = 0;
  char* demangled = abi::__cxa_demangle(symbol.c_str(), nullptr, nullptr, &status);
  if (status == 0 && demangled != nullptr)
    text = text.substr(0, begin) + demangled + (end == std::string::npos ? "" : text.substr(end));
  std::free(demangled);
  return text;
}

// True when `symbol` names a function (not a data object), from its ELF symbol entry.
bool is_function_symbol(void* symbol) {
  Dl_info info{};
  void* extra = nullptr;
  if (dladdr1(symbol, &info, &extra, RTLD_DL_SYMENT) == 0 || extra == nullptr) return false;
  const auto* entry = static_cast<const ElfW(Sym)*>(extra);
  return ELF64_ST_TYPE(entry->st_info) == STT_FUNC || ELF64_ST_TYPE(entry->st_info) == STT_GNU_IFUNC;
}

}  // namespace

std::vector<fs::path> Registry::default_search_path() {
  std::vector<std::string> ignored;
  return default_search_path(ignored);
}

std::vector<fs::path> Registry::default_search_path(std::vector<std::string>& warnings) {
  std::vector<fs::path> path;
  if (const char* env = std::getenv(kPathVariable)) {
    std::stringstream ss(env);
    for (std::string dir; std::getline(ss, dir, ':');) {
      if (dir.empty()) continue;
      std::error_code ec;
      const auto status = fs::status(dir, ec);
      if (!fs::exists(status))
        warnings.push_back(std::string(kPathVariable) + " entry '" + dir + "' does not exist");
      else if (!fs::is_directory(status))
        warnings.push_back(std::string(kPathVariable) + " entry '" + dir +
                           "' is not a folder (name the folder that holds the sqdem-*.so files)");
      path.emplace_back(dir);
    }
  }
  const fs::path core_dir = core_library_dir();
  if (!core_dir.empty()) path.push_back(core_dir / "sqdem" / "plugins");
  return path;
}

Registry::Registry(std::vector<fs::path> search_path) : search_path_(std::move(search_path)) {}

Registry& Registry::global() {
  static std::vector<std::string> warnings;
  static Registry registry(default_search_path(warnings));
  static const bool reported = [] {
    for (const auto& w : warnings) std::cerr << "sqdem: warning: " << w << "\n";
    registry.search_path_warnings_ = warnings;
    return true;
  }();
  (void)reported;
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
  // Plain names only (get() checks), so the candidate lies in the folder.
  for (const auto& dir : search_path_) {
    const fs::path candidate = dir / library_file_name(category, name);
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  return {};
}

const ModelInfo& Registry::get(const std::string& category, const std::string& name) {
  const auto key = std::make_pair(category, name);
  if (auto it = models_.find(key); it != models_.end()) return it->second;

  const auto& cats = categories();
  if (std::find(cats.begin(), cats.end(), category) == cats.end())
    throw RegistryError("unknown model category '" + category + "' (categories: " + list(cats) + ")");
  if (!is_plain_name(name))
    throw RegistryError(category + " model name '" + name +
                        "' is not a plain name (letters, digits, '-', '_', '.', '+'; no '/' or '..'): "
                        "a deck names a model, not a file; put the folder holding sqdem-" +
                        category + "-<name>.so on " + kPathVariable);

  const fs::path library = find_library(category, name);
  if (library.empty()) {
    const auto known = available(category);
    std::string message = "unknown " + category + " model '" + name + "' (known: " + list(known) + ")";
    const std::string near = nearest_match(name, known);
    if (!near.empty()) message += "; did you mean '" + near + "'?";
    std::string dirs;
    for (const auto& d : search_path_) dirs += (dirs.empty() ? "" : ":") + d.string();
    const char* env = std::getenv(kPathVariable);
    message += "; no file " + library_file_name(category, name) +
               " in the plugin search path: " + (dirs.empty() ? std::string("<empty>") : dirs) + " (" +
               kPathVariable + (env != nullptr ? "='" + std::string(env) + "'" : std::string(" is not set")) +
               ", then the installed plugins); add the folder of a plugin built elsewhere to " +
               kPathVariable;
    throw RegistryError(message);
  }
  return load(category, name, library);
}

const ModelInfo& Registry::load(const std::string& category, const std::string& name,
                                const fs::path& library) {
  const std::string where = category + " model '" + name + "' (" + library.string() + ")";
  // The ABI record first, from the file: nothing of the plugin runs and no
  // symbol is resolved before it matches.
  const registry::PluginFileAbi file_abi = registry::read_plugin_file_abi(library);
  if (file_abi.status == registry::PluginFileAbi::Status::NotElf)
    throw RegistryError("cannot load " + where + ": the file " + file_abi.problem);
  if (file_abi.status == registry::PluginFileAbi::Status::NoSection)
    throw RegistryError("cannot load " + where +
                        ": it has no sqdem ABI record (section " SQDEM_PLUGIN_ABI_SECTION
                        "): it is not an sqdem plugin, or one built against an sqdem older than plugin ABI "
                        "version 5 (this core has " +
                        std::to_string(kPluginAbiVersion) + "); rebuild it against this sqdem");
  const std::string mismatch = PluginAbi::current().mismatch(file_abi.abi);
  if (!mismatch.empty())
    throw RegistryError("cannot load " + where +
                        ": it was built for another sqdem/C++ configuration: " + mismatch);

  // RTLD_NOW: an unresolved symbol is reported here, not as a crash later.
  // RTLD_LOCAL keeps plugins' symbols apart; the library is never closed
  // because Kokkos kernels and static objects in it may outlive any scope.
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr)
    throw RegistryError(
        "cannot load " + where + ": " + readable_dlerror() +
        "; its ABI record matches this core, so it needs a library or symbol the core does not "
        "provide: rebuild it against this sqdem and link what it uses (sqdem_add_plugin(... "
        "LIBRARIES ...))");
  dlerror();
  void* symbol = dlsym(handle, "sqdem_plugin_record");
  if (symbol == nullptr)
    throw RegistryError("cannot load " + where + ": no sqdem_plugin_record() (" + readable_dlerror() +
                        "); a plugin source file ends with SQDEM_PLUGIN(category, \"name\", Class)");
  if (!is_function_symbol(symbol))
    throw RegistryError("cannot load " + where +
                        ": its sqdem_plugin_record is not a function; a plugin source file ends with "
                        "SQDEM_PLUGIN(category, \"name\", Class)");
  using RecordFn = const PluginRecord* (*)();
  const PluginRecord* record = reinterpret_cast<RecordFn>(symbol)();
  if (record == nullptr)
    throw RegistryError("cannot load " + where + ": sqdem_plugin_record() returned no record (NULL)");
  const std::string record_mismatch = PluginAbi::current().mismatch(record->abi);
  if (!record_mismatch.empty())
    throw RegistryError("cannot load " + where +
                        ": its sqdem_plugin_record() disagrees with its ABI section: " + record_mismatch);
  if (record->category == nullptr || record->name == nullptr || record->register_models == nullptr)
    throw RegistryError("cannot load " + where +
                        ": its record lacks a category, name or registration function");
  if (category != record->category || name != record->name)
    throw RegistryError(library.string() + " provides " + record->category + "/" + record->name +
                        ", but its file name says " + category + "/" + name);
  loading_ = library.string();
  record->register_models(*this);
  loading_.clear();
  const auto key = std::make_pair(category, name);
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
