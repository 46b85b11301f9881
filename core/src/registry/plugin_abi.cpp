#include "sqdem/plugin/abi.hpp"

#include "sqdem/plugin/model.hpp"

namespace sqdem {

// Key function of Model: its type information lives in the core, so that
// dynamic_cast from plugins' models to category interfaces works.
Model::~Model() = default;

std::string PluginAbi::mismatch(const PluginAbi& plugin) const {
  std::string out;
  auto add = [&](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  auto field = [&](const char* what, std::uint64_t core, std::uint64_t theirs) {
    if (core != theirs)
      add(std::string(what) + " " + std::to_string(theirs) + " (core has " + std::to_string(core) + ")");
  };
  auto flag = [](std::uint32_t on) { return on != 0 ? "with" : "without"; };
  field("plugin ABI version", abi_version, plugin.abi_version);
  if (plugin.abi_version != abi_version) {
    // The other fields of another record version may mean something else.
    add("rebuild the plugin against this sqdem (find_package(sqdem) of the installation it runs with)");
    return out;
  }
  field("sqdem major version", sqdem_major, plugin.sqdem_major);
  field("sqdem minor version", sqdem_minor, plugin.sqdem_minor);
  field("sizeof(Scalar)", sizeof_scalar, plugin.sizeof_scalar);
  field("sizeof(Ordinal)", sizeof_ordinal, plugin.sizeof_ordinal);
  field("Kokkos version", kokkos_version, plugin.kokkos_version);
  field("Kokkos backends mask", kokkos_backends, plugin.kokkos_backends);
  const bool configuration = !out.empty();
  if (configuration) add("rebuild the plugin against this sqdem and its Kokkos");
  if (cxx11_abi != plugin.cxx11_abi)
    add("libstdc++ dual ABI: the plugin was built with _GLIBCXX_USE_CXX11_ABI=" +
        std::to_string(plugin.cxx11_abi) + ", the core with _GLIBCXX_USE_CXX11_ABI=" +
        std::to_string(cxx11_abi) + " (std::string has another layout); rebuild the plugin " +
        (cxx11_abi != 0 ? "without -D_GLIBCXX_USE_CXX11_ABI=0" : "with -D_GLIBCXX_USE_CXX11_ABI=0"));
  if (libstdcxx_debug != plugin.libstdcxx_debug)
    add(std::string("libstdc++ debug mode: the plugin was built ") + flag(plugin.libstdcxx_debug) +
        " _GLIBCXX_DEBUG, the core " + flag(libstdcxx_debug) +
        " (std::vector and every other container have another layout); rebuild the plugin " +
        flag(libstdcxx_debug) +
        " -D_GLIBCXX_DEBUG (_GLIBCXX_ASSERTIONS gives checked containers of the same "
        "layout)");
  // libstdcxx_checks (_GLIBCXX_ASSERTIONS) changes no layout: recorded, not compared.
  return out;
}

}  // namespace sqdem
