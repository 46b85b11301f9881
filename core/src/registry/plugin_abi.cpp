#include "sqdem/plugin_abi.hpp"

#include "sqdem/model.hpp"

namespace sqdem {

// Key function of Model: its type information lives in the core, so that
// dynamic_cast from plugins' models to category interfaces works.
Model::~Model() = default;

std::string PluginAbi::mismatch(const PluginAbi& other) const {
  std::string out;
  auto field = [&](const char* what, std::uint64_t mine, std::uint64_t theirs) {
    if (mine != theirs)
      out += std::string(out.empty() ? "" : "; ") + what + " " + std::to_string(theirs) + " (core has " +
             std::to_string(mine) + ")";
  };
  field("plugin ABI version", abi_version, other.abi_version);
  field("sqdem major version", sqdem_major, other.sqdem_major);
  field("sqdem minor version", sqdem_minor, other.sqdem_minor);
  field("sizeof(Scalar)", sizeof_scalar, other.sizeof_scalar);
  field("sizeof(Ordinal)", sizeof_ordinal, other.sizeof_ordinal);
  field("Kokkos version", kokkos_version, other.kokkos_version);
  field("Kokkos backends mask", kokkos_backends, other.kokkos_backends);
  field("libstdc++ C++11 ABI", cxx11_abi, other.cxx11_abi);
  return out;
}

}  // namespace sqdem
