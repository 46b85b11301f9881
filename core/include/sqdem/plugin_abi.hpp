#pragma once
// The ABI record a plugin is checked against before it may register
// anything. PluginAbi::current() is evaluated where it is compiled: in the
// plugin it states what the plugin was built against, in the core what the
// core was built against; the registry requires them to be equal.
#include <Kokkos_Core.hpp>
#include <cstdint>
#include <string>

#include "sqdem/version.hpp"

namespace sqdem {

class Registrar;

// Bump whenever a plugin-visible interface or struct layout changes.
// 2: CsvWriter append mode; 3: GasFrame, Observer::needs_gas;
// 4: ContactLaw::compute_fused (new virtual: vtable layout) and FusedContactBatch.
inline constexpr std::uint32_t kPluginAbiVersion = 4;

using Scalar = double;
using Ordinal = std::int64_t;

enum KokkosBackend : std::uint32_t { kSerial = 1u, kOpenMP = 2u, kThreads = 4u, kCuda = 8u, kHip = 16u };

struct PluginAbi {
  std::uint32_t abi_version;
  std::uint32_t sqdem_major, sqdem_minor;
  std::uint32_t sizeof_scalar, sizeof_ordinal;
  std::uint32_t kokkos_version;
  std::uint32_t kokkos_backends;
  std::uint32_t cxx11_abi;

  static constexpr PluginAbi current() {
    std::uint32_t backends = 0;
#ifdef KOKKOS_ENABLE_SERIAL
    backends |= kSerial;
#endif
#ifdef KOKKOS_ENABLE_OPENMP
    backends |= kOpenMP;
#endif
#ifdef KOKKOS_ENABLE_THREADS
    backends |= kThreads;
#endif
#ifdef KOKKOS_ENABLE_CUDA
    backends |= kCuda;
#endif
#ifdef KOKKOS_ENABLE_HIP
    backends |= kHip;
#endif
    return PluginAbi{kPluginAbiVersion, SQDEM_VERSION_MAJOR,   SQDEM_VERSION_MINOR,
                     sizeof(Scalar),    sizeof(Ordinal),       KOKKOS_VERSION,
                     backends,          _GLIBCXX_USE_CXX11_ABI};
  }
  // Empty if equal, else the fields that differ in words.
  std::string mismatch(const PluginAbi& other) const;
};

struct PluginRecord {
  PluginAbi abi;
  const char* category;
  const char* name;
  void (*register_models)(Registrar&);
};

}  // namespace sqdem
