#pragma once
// The ABI record a plugin is checked against before it may register
// anything. PluginAbi::current() is evaluated where it is compiled: in the
// plugin it states what the plugin was built against, in the core what the
// core was built against; the registry requires them to agree.
//
// A plugin carries its record twice: in the ELF section
// SQDEM_PLUGIN_ABI_SECTION, which the core reads from the file before the
// library is loaded (so that a plugin built for another libstdc++ ABI is
// refused with a message, not with an undefined mangled symbol or a crash),
// and in the PluginRecord its sqdem_plugin_record() returns.
#include <Kokkos_Core.hpp>
#include <cstdint>
#include <string>

#include "sqdem/version.hpp"

namespace sqdem {

class Registrar;

// Bump whenever an interface or struct layout in sqdem/plugin/ changes (a
// CTest check, plugin_api_hash, fails until it is bumped and recorded).
// 2: CsvWriter append mode; 3: GasFrame, Observer::needs_gas;
// 4: ContactLaw::compute_fused (new virtual: vtable layout) and FusedContactBatch;
// 5: PluginAbi records the libstdc++ debug mode and assertions, and is also
//    stored in the ELF section SQDEM_PLUGIN_ABI_SECTION (read before loading);
// 6: Observer::check_scene and ObserverScene (new virtual: vtable layout);
// 7: io::is_plain_name beside RunDirectory, CsvWriter rows flushed as written;
// 8: Observer::resume (new virtual: vtable layout) and io::read_monitor_rows;
// 9: the orifice rim in sphere_wall_frame (an inline function's meaning),
//    Wall::in_open_orifice and Wall::nearest_rim;
// 10: FusedContactBatch::counted (the wall impulse of a rank's own particles);
// 11: ObserverComm (observer_comm.hpp) and Observer::start(run, comm): on N
//     ranks a ParticleFrame holds the rank's own particles.
inline constexpr std::uint32_t kPluginAbiVersion = 11;

using Scalar = double;
using Ordinal = std::int64_t;

enum KokkosBackend : std::uint32_t { kSerial = 1u, kOpenMP = 2u, kThreads = 4u, kCuda = 8u, kHip = 16u };

struct PluginAbi {
  // First field in every version, so that any core can read it from any plugin.
  std::uint32_t abi_version;
  std::uint32_t sqdem_major, sqdem_minor;
  std::uint32_t sizeof_scalar, sizeof_ordinal;
  std::uint32_t kokkos_version;
  std::uint32_t kokkos_backends;
  std::uint32_t cxx11_abi;         // _GLIBCXX_USE_CXX11_ABI: std::string and std::list layouts
  std::uint32_t libstdcxx_debug;   // 1 with _GLIBCXX_DEBUG: every std container has another layout
  std::uint32_t libstdcxx_checks;  // 1 with _GLIBCXX_ASSERTIONS: recorded only (same layouts)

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
#ifdef _GLIBCXX_DEBUG
    constexpr std::uint32_t debug = 1;
#else
    constexpr std::uint32_t debug = 0;
#endif
#ifdef _GLIBCXX_ASSERTIONS
    constexpr std::uint32_t checks = 1;
#else
    constexpr std::uint32_t checks = 0;
#endif
    return PluginAbi{kPluginAbiVersion,
                     SQDEM_VERSION_MAJOR,
                     SQDEM_VERSION_MINOR,
                     sizeof(Scalar),
                     sizeof(Ordinal),
                     KOKKOS_VERSION,
                     backends,
                     _GLIBCXX_USE_CXX11_ABI,
                     debug,
                     checks};
  }
  // Empty if a plugin built with `plugin` (this is the core's record) may be
  // loaded, else each difference that forbids it, with what to rebuild.
  std::string mismatch(const PluginAbi& plugin) const;
};

struct PluginRecord {
  PluginAbi abi;
  const char* category;
  const char* name;
  void (*register_models)(Registrar&);
};

}  // namespace sqdem

// The ELF section holding a plugin's PluginAbi (SQDEM_PLUGIN writes it).
#define SQDEM_PLUGIN_ABI_SECTION ".sqdem_plugin_abi"
