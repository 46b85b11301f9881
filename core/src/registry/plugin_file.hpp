#pragma once
// Reading a plugin file before it is loaded: the PluginAbi that SQDEM_PLUGIN
// stores in the ELF section SQDEM_PLUGIN_ABI_SECTION. Nothing of the file
// runs and no symbol is resolved, so a plugin built for another libstdc++
// ABI or debug mode is refused with words instead of failing in dlopen.
#include <filesystem>
#include <string>

#include "sqdem/plugin/abi.hpp"

namespace sqdem::registry {

struct PluginFileAbi {
  enum class Status {
    Found,      // abi holds the record (fields a shorter, older record lacks are 0)
    NoSection,  // an ELF shared library without the section (not built by SQDEM_PLUGIN of ABI >= 5)
    NotElf,     // not a 64-bit little-endian ELF shared library; `problem` says why
  };
  Status status = Status::NotElf;
  PluginAbi abi{};
  std::string problem;
};

PluginFileAbi read_plugin_file_abi(const std::filesystem::path& file);

}  // namespace sqdem::registry
